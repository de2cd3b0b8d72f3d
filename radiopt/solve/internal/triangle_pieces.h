// Triangle pieces for solve/'s adaptive integrations (the calculation
// points' near field, the leaves' direct light from spots): the closest
// point of a triangle, its longest edge, and the children of a midpoint
// split. Not installed.
#ifndef RADIOPT_SOLVE_INTERNAL_TRIANGLE_PIECES_H_
#define RADIOPT_SOLVE_INTERNAL_TRIANGLE_PIECES_H_

#include <algorithm>
#include <cmath>

#include "radiopt/scene/scene.h"

namespace radiopt {
namespace solve_internal {

// Closest point of triangle t to p (Ericson, Real-Time Collision Detection,
// 5.1.5).
inline Vec3 ClosestPointOnTriangle(const Vec3& p, const Triangle& t) {
  const Vec3 ab = t.p1 - t.p0, ac = t.p2 - t.p0, ap = p - t.p0;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return t.p0;
  const Vec3 bp = p - t.p1;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return t.p1;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return t.p0 + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - t.p2;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return t.p2;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return t.p0 + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return t.p1 + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (t.p2 - t.p1);
  const double denom = 1.0 / (va + vb + vc);
  return t.p0 + ab * (vb * denom) + ac * (vc * denom);
}

inline double LongestEdgeM(const Triangle& t) {
  return std::sqrt(std::max(
      {(t.p1 - t.p0).squaredNorm(), (t.p2 - t.p1).squaredNorm(), (t.p0 - t.p2).squaredNorm()}));
}

// Child c of a midpoint split (the corner triangles, then the middle one).
inline Triangle ChildTriangle(const Triangle& t, int c) {
  const Vec3 m01 = 0.5 * (t.p0 + t.p1), m12 = 0.5 * (t.p1 + t.p2), m20 = 0.5 * (t.p2 + t.p0);
  switch (c) {
    case 0:
      return {t.p0, m01, m20};
    case 1:
      return {m01, t.p1, m12};
    case 2:
      return {m20, m12, t.p2};
    default:
      return {m01, m12, m20};
  }
}

}  // namespace solve_internal
}  // namespace radiopt

#endif  // RADIOPT_SOLVE_INTERNAL_TRIANGLE_PIECES_H_
