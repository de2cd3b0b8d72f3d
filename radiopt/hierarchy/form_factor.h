// Diffuse form factors between points, triangles and elements (hierarchy/).
//
// The point-to-polygon form factor has an exact contour-integral form
// (Lambert; Nishita & Nakamae 1985): for a receiver point x with unit normal
// n and a convex polygon with vertices v_0 .. v_{m-1}, counter-clockwise
// seen from its front side,
//   F(x -> A) = 1/(2π) Σ_k  γ_k · n,
//   γ_k = angle(r_k, r_{k+1}) × unit(r_{k+1} × r_k),   r_k = v_k - x,
// with the angle taken as atan2(|r_k × r_{k+1}|, r_k · r_{k+1}) (accurate at
// all angles), with the polygon first clipped to the half-space in front of
// the receiver's plane (Sutherland–Hodgman against that one plane, so the
// formula holds for sources that cross it) and with F = 0 when x lies behind
// the (one-sided) source. Integrating it over quadrature points on a
// receiver triangle gives the area-to-area factor
//   F_ij = 1/A_i ∫_{A_i} F(x -> A_j) dA_i,
// which stays accurate at shared edges (the integrand is bounded there) and
// makes each row of a closed, unoccluded enclosure sum to 1 up to rounding,
// because the point factors at every quadrature point sum to exactly 1.
//
// Points in the source's plane. F(x) is discontinuous there: a source seen
// exactly edge-on subtends nothing, but a receiver that shares an edge with
// the source sees it fill half its hemisphere from points arbitrarily close
// to that edge. For x within ~1e-10 (relative) of the source's plane these
// functions return the limit of F(x + t u) as t -> 0+, where u is the
// direction in the receiver's tangent plane that leaves the source's plane
// towards its front. That limit is 0 for points of the plane away from the
// polygon's boundary (and whenever the receiver is parallel to the source),
// 1/2 on an edge shared with a perpendicular receiver, and finite everywhere:
// a receiver point exactly on a source edge or vertex never yields NaN.
//
// Example:
//   Triangle floor{...}, lamp{...};
//   double f = TriangleToTriangleFormFactor(floor, lamp, 7);  // F_floor,lamp
//   // Hot loops with cached unit normals (Element::unit_normal):
//   double g = TriangleToTriangleFormFactor(a.triangle, a.unit_normal,
//                                           b.triangle, b.unit_normal, 7);
//
// Cost (Release, x86-64 without FMA, 2.1 GHz, CPU time on a shared machine,
// ±30 %; see form_factor_benchmark.cc): ~60 ns per point-to-triangle
// factor, and TriangleToTriangleFormFactor with cached normals ~70 / 170 /
// 370 / 620 ns at 1 / 3 / 7 / 12 points (the source is clipped to the
// receiver's plane once per pair; each point then costs one angle per
// clipped edge). No heap allocation anywhere.
//
// Units: form factors are dimensionless; lengths in metres.
// Thread safety: all functions are pure (TriangleQuadrature's tables are
// immutable statics, initialised thread-safely on first use).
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

// A symmetric rule with `points` points, all inside the triangle and with
// positive weights: 1 (centroid, degree 1), 3 (degree 2), 6 (Dunavant
// degree 4), 7 (Radon/Dunavant degree 5) or 12 (Dunavant degree 6); other
// counts round up to the next supported rule (13+ gives the 12-point rule,
// 0 or less the centroid). The returned reference lives forever.
const std::vector<TriangleQuadraturePoint>& TriangleQuadrature(int points);

// The point of `t` at barycentric coordinates b.
inline Vec3 PointOnTriangle(const Triangle& t, const Vec3& b) {
  return b[0] * t.p0 + b[1] * t.p1 + b[2] * t.p2;
}

// Exact unoccluded form factor from a differential area at `x` with unit
// normal `n` to the polygon `vertices` (planar, convex, counter-clockwise
// seen from its front side; `count` >= 3, any size, no allocation). Result
// in [0, 1]. 0 when x is behind the source, when the source lies wholly
// behind x's plane and for degenerate polygons; for x in the source's plane
// see "Points in the source's plane" above.
double PointToPolygonFormFactor(const Vec3& x, const Vec3& n, const Vec3* vertices, int count);
double PointToTriangleFormFactor(const Vec3& x, const Vec3& n, const Triangle& source);
// Same, with the source's unit front normal precomputed (must equal
// source.Normal() up to rounding).
double PointToTriangleFormFactor(const Vec3& x, const Vec3& n, const Triangle& source,
                                 const Vec3& source_unit_normal);

// Unoccluded area-to-area form factor F_ij from `receiver` to `source`,
// integrated with the `quadrature_points` rule on the receiver. In [0, 1].
double TriangleToTriangleFormFactor(const Triangle& receiver, const Triangle& source,
                                    int quadrature_points);
// Same, with both unit front normals precomputed (the refinement's hot
// path: no square roots besides those of the contour integral).
double TriangleToTriangleFormFactor(const Triangle& receiver, const Vec3& receiver_unit_normal,
                                    const Triangle& source, const Vec3& source_unit_normal,
                                    int quadrature_points);

// Solid angle (sr, in [0, 2π)) that the triangle subtends at the point p
// (Van Oosterom & Strackee 1983): with a, b, c the vectors from p to the
// vertices,
//     tan(Ω/2) = |a·(b×c)| / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|).
// A point light of intensity I sends exactly I·Ω lumens onto the triangle
// (unoccluded), which is what makes the direct light of a closed room add
// up to the light's flux. 0 for p in the triangle's plane.
double TriangleSolidAngle(const Vec3& p, const Triangle& t);

// True when some part of `source` lies in front of `receiver`'s plane and
// some part of `receiver` in front of `source`'s plane: the cheap test that
// lets refinement skip pairs with F = 0 exactly (e.g. coplanar elements).
// "In front" means above the plane by more than 1e-9 rad as seen from the
// plane's first vertex, so rounding never makes coplanar pairs face each
// other; perpendicular pairs sharing an edge do face each other.
bool TrianglesFaceEachOther(const Triangle& receiver, const Triangle& source);

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_FORM_FACTOR_H_
