// Diffuse form factors between points, triangles and elements (hierarchy/).
//
// The point-to-polygon form factor has an exact contour-integral form
// (Lambert; Nishita & Nakamae 1985): for a receiver point x with unit normal
// n and a convex polygon with vertices v_k seen from x,
//   F(x -> A) = 1/(2π) Σ_k  γ_k · n,
//   γ_k = angle(v_k - x, v_{k+1} - x) × unit((v_k - x) × (v_{k+1} - x)),
// with the polygon first clipped to the half-space in front of the
// receiver's plane (so the formula holds for sources that cross that plane)
// and with F = 0 when x lies behind the (one-sided) source. Integrating it
// over quadrature points on a receiver triangle gives the area-to-area factor
//   F_ij = 1/A_i ∫_{A_i} F(x -> A_j) dA_i,
// which stays accurate at shared edges (the integrand is bounded there) and
// makes each row of a closed, unoccluded enclosure sum to 1 up to rounding,
// because the point factors at every quadrature point sum to exactly 1.
//
// Units: form factors are dimensionless; lengths in metres.
// Thread safety: all functions are pure.
#ifndef RADIOPT_HIERARCHY_FORM_FACTOR_H_
#define RADIOPT_HIERARCHY_FORM_FACTOR_H_

#include <vector>

#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// One point of a quadrature rule on a triangle: barycentric coordinates
// (b0, b1, b2), summing to 1, and a weight; the weights of a rule sum to 1.
struct TriangleQuadraturePoint {
  Vec3 barycentric;
  double weight;
};

// A symmetric rule with `points` points: 1 (centroid), 3, 6, 7 (Dunavant
// degree 5) or 12 (degree 6); other counts round up to the next supported
// rule (13+ gives the 12-point rule). The returned reference lives forever.
const std::vector<TriangleQuadraturePoint>& TriangleQuadrature(int points);

// The point of `t` at barycentric coordinates b.
inline Vec3 PointOnTriangle(const Triangle& t, const Vec3& b) {
  return b[0] * t.p0 + b[1] * t.p1 + b[2] * t.p2;
}

// Exact unoccluded form factor from a differential area at `x` with unit
// normal `n` to the polygon `vertices` (planar, convex, counter-clockwise
// seen from its front side). 0 when x is behind or in the plane of the
// source, or the source lies wholly behind x's plane.
double PointToPolygonFormFactor(const Vec3& x, const Vec3& n, const Vec3* vertices, int count);
double PointToTriangleFormFactor(const Vec3& x, const Vec3& n, const Triangle& source);

// Unoccluded area-to-area form factor F_ij from `receiver` to `source`,
// integrated with the `quadrature_points` rule on the receiver.
double TriangleToTriangleFormFactor(const Triangle& receiver, const Triangle& source,
                                    int quadrature_points);

// True when some part of `source` lies in front of `receiver`'s plane and
// some part of `receiver` in front of `source`'s plane: the cheap test that
// lets refinement skip pairs with F = 0 exactly (e.g. coplanar elements).
bool TrianglesFaceEachOther(const Triangle& receiver, const Triangle& source);

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_FORM_FACTOR_H_
