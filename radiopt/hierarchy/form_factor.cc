#include "radiopt/hierarchy/form_factor.h"

#include <algorithm>
#include <cmath>

namespace radiopt {
namespace {

// x counts as lying in the source's plane when its height above it is below
// this fraction of (its distance to the source's first vertex plus the
// length of the first edge): an elevation of ~1e-10 rad. Coordinates round
// at ~1e-16 relative, so coplanar points land well inside; points above the
// tolerance are far enough from the plane that the cross products of the
// contour integral keep ~6 significant digits even right next to an edge,
// and F is continuous across the threshold (tested to O(offset)).
constexpr double kPlaneTolerance = 1e-10;

// In the in-plane limit, a vertex closer to x than this fraction of the
// polygon's extent is taken to be x itself, and two edge vectors whose sine
// is below it are taken to be parallel (x on the edge's line).
constexpr double kCoincidenceTolerance = 1e-9;

// sin² of the angle between receiver and source planes below which they are
// taken to be parallel (in-plane limit only).
constexpr double kParallelSin2 = 1e-24;

// Angular tolerance of TrianglesFaceEachOther.
constexpr double kFacingTolerance = 1e-9;

constexpr double kInv2Pi = 1.0 / (2.0 * kPi);

// atan2(s, c) for s >= 0 and (s, c) != (0, 0), in [0, π]. The contour
// integral spends most of its time here, and libm's atan2 (~20 ns) handles
// signs, infinities and errno that cannot occur; this is the Cephes atan
// (S. Moshier: reduction to |x| <= 0.66 via tan(π/4 ± ·), a 4/5 rational
// in x², relative error ~1e-16) with the octant folded in using s >= 0, and
// the rounding of π/4, π/2 and π added back. Measured against std::atan2 on
// 2e7 arguments over 60 decades: at most 1 ulp of π off, ~7 ns.
inline double EdgeAngle(double s, double c) {
  constexpr double kMoreBits = 6.123233995736765886130e-17;  // π/2 - double(π/2).
  // Written with selects rather than branches: the octant is data-dependent
  // and mispredicted branches would cost more than the arithmetic.
  const double abs_c = std::abs(c);
  const double hi = std::max(s, abs_c), lo = std::min(s, abs_c);
  const bool big = lo > 0.66 * hi;
  const double x = (big ? lo - hi : lo) / (big ? lo + hi : hi);
  const double z = x * x;
  // Horner forms of P(z) (degree 4) and Q(z) (monic, degree 5).
  constexpr double kP[5] = {-8.750608600031904122785e-1, -1.615753718733365076637e1,
                            -7.500855792314704667340e1, -1.228866684490136173410e2,
                            -6.485021904942025371773e1};
  constexpr double kQ[5] = {2.485846490142306297962e1, 1.650270098316988542046e2,
                            4.328810604912902668951e2, 4.853903996359136964868e2,
                            1.945506571482613964425e2};
  double p = kP[0], q = z + kQ[0];
  for (int i = 1; i < 5; ++i) {
    p = p * z + kP[i];
    q = q * z + kQ[i];
  }
  double a = (x + x * z * p / q) + (big ? 0.25 * kPi + 0.5 * kMoreBits : 0.0);
  a = s > abs_c ? (0.5 * kPi - a) + kMoreBits : a;
  return c < 0.0 ? (kPi - a) + 2.0 * kMoreBits : a;
}

// The term of edge (a -> b) of the contour integral, from r_a = a - x and
// r_b = b - x: angle(r_a, r_b) · unit(r_b × r_a) · n. A zero-length cross
// product means a degenerate (zero-length) edge here, since x is off the
// source's plane; it contributes nothing.
struct EdgeTerm {
  const Vec3& n;
  double operator()(const Vec3& ra, const Vec3& rb) const {
    const Vec3 c = rb.cross(ra);
    const double c_norm = c.norm();
    if (!(c_norm > 0.0)) return 0.0;
    return EdgeAngle(c_norm, ra.dot(rb)) * c.dot(n) / c_norm;
  }
};

// The same term in the limit x -> x + t u, t -> 0+, for x in the source's
// plane (derived by expanding r = v - x - t u to first order in t):
//  * a vertex at x has r = -t u, so its direction is -u;
//  * an edge through x (r_a, r_b antiparallel) has angle π and
//    r_b × r_a -> t u × (b - a).
struct InPlaneLimitEdgeTerm {
  const Vec3& n;
  const Vec3& u;
  double coincident_norm2;  // |r|² below which a vertex is at x.

  double operator()(Vec3 ra, Vec3 rb) const {
    const bool a_at_x = ra.squaredNorm() <= coincident_norm2;
    const bool b_at_x = rb.squaredNorm() <= coincident_norm2;
    if (a_at_x && b_at_x) return 0.0;
    if (a_at_x) ra = -u;
    if (b_at_x) rb = -u;
    const Vec3 c = rb.cross(ra);
    const double c_norm = c.norm();
    const double dot = ra.dot(rb);
    if (c_norm <= kCoincidenceTolerance * ra.norm() * rb.norm()) {
      if (dot >= 0.0) return 0.0;  // x on the edge's line, outside the edge.
      const Vec3 w = u.cross(rb - ra);
      const double w_norm = w.norm();
      return w_norm > 0.0 ? kPi * w.dot(n) / w_norm : 0.0;
    }
    return EdgeAngle(c_norm, dot) * c.dot(n) / c_norm;
  }
};

// Σ of `edge` over the edges of the polygon v clipped to the half-space
// (v - x) · n >= 0, without storing the clipped polygon: every original edge
// contributes its part in front of the plane, and the clipped polygon's one
// new edge runs along the plane from where the boundary leaves the
// half-space to where it re-enters (a convex polygon leaves at most once).
// So any vertex count is handled on the stack, and a triangle inlines to
// straight-line code.
template <typename Edge>
inline double ClippedContourSum(const Vec3& x, const Vec3& n, const Vec3* v, int count,
                                const Edge& edge) {
  double sum = 0.0;
  Vec3 r_prev = v[count - 1] - x;
  double s_prev = r_prev.dot(n);
  Vec3 exit_point = Vec3::Zero(), entry_point = Vec3::Zero();
  bool exited = false, entered = false;
  for (int k = 0; k < count; ++k) {
    const Vec3 r = v[k] - x;
    const double s = r.dot(n);
    const bool prev_front = s_prev >= 0.0;
    const bool front = s >= 0.0;
    if (prev_front && front) {
      sum += edge(r_prev, r);
    } else if (prev_front != front) {
      // Interpolate from the front end so that the crossing point is the
      // same whichever way the edge is walked.
      const Vec3 p = prev_front ? Vec3(r_prev + (s_prev / (s_prev - s)) * (r - r_prev))
                                : Vec3(r + (s / (s - s_prev)) * (r_prev - r));
      if (prev_front) {
        sum += edge(r_prev, p);
        exit_point = p;
        exited = true;
      } else {
        sum += edge(p, r);
        entry_point = p;
        entered = true;
      }
    }
    r_prev = r;
    s_prev = s;
  }
  if (exited && entered) sum += edge(exit_point, entry_point);
  return sum;
}

// The in-plane limit (see the header). Rare: only receiver points on or
// extremely close to the source's plane get here.
inline double InPlaneLimit(const Vec3& x, const Vec3& n, const Vec3* v, int count,
                           const Vec3& source_unit_normal) {
  Vec3 u = source_unit_normal - source_unit_normal.dot(n) * n;
  const double u_norm2 = u.squaredNorm();
  if (!(u_norm2 > kParallelSin2)) return 0.0;
  u /= std::sqrt(u_norm2);
  double extent2 = 0.0;
  for (int k = 0; k < count; ++k) extent2 = std::max(extent2, (v[k] - x).squaredNorm());
  const InPlaneLimitEdgeTerm edge{n, u, kCoincidenceTolerance * kCoincidenceTolerance * extent2};
  return ClippedContourSum(x, n, v, count, edge);
}

inline double ClampUnit(double f) { return std::min(1.0, std::max(0.0, f)); }

// Σ of `edge` over the polygon's edges, for a polygon already clipped to
// the front of x's plane.
template <typename Edge>
inline double ContourSum(const Vec3& x, const Vec3* v, int count, const Edge& edge) {
  double sum = 0.0;
  Vec3 r_prev = v[count - 1] - x;
  for (int k = 0; k < count; ++k) {
    const Vec3 r = v[k] - x;
    sum += edge(r_prev, r);
    r_prev = r;
  }
  return sum;
}

// kCount > 0 fixes the vertex count at compile time (so the loops unroll);
// kPreclipped says v is already clipped to the front of x's plane.
template <int kCount, bool kPreclipped>
inline double PointToConvexPolygon(const Vec3& x, const Vec3& n, const Vec3* v, int count,
                                   const Vec3& source_unit_normal) {
  if (kCount > 0) count = kCount;
  const Vec3 r0 = v[0] - x;
  // Height of x above the source's plane, compared with a length that is
  // never much smaller than x's distance to the polygon's far vertices (so
  // a point next to v[0] is not judged by its tiny distance to v[0] alone).
  const double height = -r0.dot(source_unit_normal);
  const double tolerance2 =
      kPlaneTolerance * kPlaneTolerance * (r0.squaredNorm() + (v[1] - v[0]).squaredNorm());
  double sum;
  if (height > 0.0 && height * height > tolerance2) {
    sum = kPreclipped ? ContourSum(x, v, count, EdgeTerm{n})
                      : ClippedContourSum(x, n, v, count, EdgeTerm{n});
  } else if (height < 0.0 && height * height > tolerance2) {
    return 0.0;  // Behind the one-sided source.
  } else {
    sum = InPlaneLimit(x, n, v, count, source_unit_normal);
  }
  // NaN (from non-finite input) stays NaN rather than clamping to a value.
  return std::isnan(sum) ? sum : ClampUnit(sum * kInv2Pi);
}

inline double PointToTriangle(const Vec3& x, const Vec3& n, const Triangle& source,
                              const Vec3& source_unit_normal) {
  const Vec3 v[3] = {source.p0, source.p1, source.p2};
  return PointToConvexPolygon<3, false>(x, n, v, 3, source_unit_normal);
}

// Sutherland–Hodgman of triangle t against the half-space (y - o) · n >= 0:
// writes the 0, 3 or 4 vertices of the part in front to `out`. Crossing
// points are interpolated from the front end so that two triangles sharing
// an edge produce bit-identical points on it (their contour terms then
// cancel exactly, as the enclosure identity needs).
inline int ClipTriangleToFront(const Triangle& t, const Vec3& o, const Vec3& n, Vec3 out[4]) {
  const Vec3 v[3] = {t.p0, t.p1, t.p2};
  const double s[3] = {(v[0] - o).dot(n), (v[1] - o).dot(n), (v[2] - o).dot(n)};
  int m = 0;
  for (int k = 0, prev = 2; k < 3; prev = k++) {
    const bool prev_front = s[prev] >= 0.0, front = s[k] >= 0.0;
    if (prev_front != front) {
      const int f = front ? k : prev, b = front ? prev : k;
      out[m++] = v[f] + (s[f] / (s[f] - s[b])) * (v[b] - v[f]);
    }
    if (front) out[m++] = v[k];
  }
  return m;
}

// Newell's normal, taken relative to v[0] so that large coordinates do not
// cost precision.
Vec3 PolygonUnitNormal(const Vec3* v, int count) {
  Vec3 sum = Vec3::Zero();
  for (int k = 1; k + 1 < count; ++k) sum += (v[k] - v[0]).cross(v[k + 1] - v[0]);
  const double norm = sum.norm();
  return norm > 0.0 ? Vec3(sum / norm) : Vec3::Zero();
}

inline Vec3 SafeUnitNormal(const Triangle& t) {
  const Vec3 s = t.ScaledNormal();
  const double norm = s.norm();
  return norm > 0.0 ? Vec3(s / norm) : Vec3::Zero();
}

// Some vertex of `other` lies in front of the plane of `t` (scaled normal
// `scaled_normal`) by more than kFacingTolerance rad seen from t.p0.
bool SomeVertexInFront(const Triangle& t, const Vec3& scaled_normal, const Triangle& other) {
  const double tol2 = kFacingTolerance * kFacingTolerance * scaled_normal.squaredNorm();
  for (int k = 0; k < 3; ++k) {
    const Vec3 r = other.vertex(k) - t.p0;
    const double s = r.dot(scaled_normal);
    if (s > 0.0 && s * s > tol2 * r.squaredNorm()) return true;
  }
  return false;
}

// The 3 permutations of (a, b, b) and the 6 of (a, b, c).
void AddOrbit3(std::vector<TriangleQuadraturePoint>* rule, double a, double w) {
  const double b = 0.5 * (1.0 - a);
  rule->push_back({Vec3(a, b, b), w});
  rule->push_back({Vec3(b, a, b), w});
  rule->push_back({Vec3(b, b, a), w});
}
void AddOrbit6(std::vector<TriangleQuadraturePoint>* rule, double a, double b, double w) {
  const double c = 1.0 - a - b;
  rule->push_back({Vec3(a, b, c), w});
  rule->push_back({Vec3(a, c, b), w});
  rule->push_back({Vec3(b, a, c), w});
  rule->push_back({Vec3(b, c, a), w});
  rule->push_back({Vec3(c, a, b), w});
  rule->push_back({Vec3(c, b, a), w});
}

// The literature's tables carry 20 digits; renormalising makes the weights
// sum to 1 and each point's coordinates sum to 1 to the last bit, which is
// what lets closed-enclosure rows sum to 1 to rounding.
std::vector<TriangleQuadraturePoint> Normalised(std::vector<TriangleQuadraturePoint> rule) {
  double total = 0.0;
  for (const TriangleQuadraturePoint& p : rule) total += p.weight;
  for (TriangleQuadraturePoint& p : rule) {
    p.weight /= total;
    p.barycentric[2] = 1.0 - p.barycentric[0] - p.barycentric[1];
  }
  return rule;
}

// Tables: D. A. Dunavant, "High degree efficient symmetrical Gaussian
// quadrature rules for the triangle", IJNME 21 (1985) 1129–1148, with the
// 20-digit values in common FEM use; the degree-5 rule is Radon's (1948) in
// closed form.
std::vector<TriangleQuadraturePoint> BuildRule(int points) {
  std::vector<TriangleQuadraturePoint> rule;
  const double third = 1.0 / 3.0;
  switch (points) {
    case 1:
      rule.push_back({Vec3(third, third, third), 1.0});
      break;
    case 3:
      AddOrbit3(&rule, 2.0 / 3.0, third);
      break;
    case 6:
      AddOrbit3(&rule, 0.10810301816807022736, 0.22338158967801146570);
      AddOrbit3(&rule, 0.81684757298045851308, 0.10995174365532186764);
      break;
    case 7: {
      const double s15 = std::sqrt(15.0);
      rule.push_back({Vec3(third, third, third), 9.0 / 40.0});
      AddOrbit3(&rule, (9.0 - 2.0 * s15) / 21.0, (155.0 + s15) / 1200.0);
      AddOrbit3(&rule, (9.0 + 2.0 * s15) / 21.0, (155.0 - s15) / 1200.0);
      break;
    }
    default:  // 12
      AddOrbit3(&rule, 0.50142650965817915742, 0.116786275726379366030);
      AddOrbit3(&rule, 0.87382197101699554332, 0.050844906370206816921);
      AddOrbit6(&rule, 0.05314504984481694735, 0.31035245103378440542, 0.082851075618373575194);
      break;
  }
  return Normalised(std::move(rule));
}

}  // namespace

const std::vector<TriangleQuadraturePoint>& TriangleQuadrature(int points) {
  static const std::vector<TriangleQuadraturePoint> k1 = BuildRule(1);
  static const std::vector<TriangleQuadraturePoint> k3 = BuildRule(3);
  static const std::vector<TriangleQuadraturePoint> k6 = BuildRule(6);
  static const std::vector<TriangleQuadraturePoint> k7 = BuildRule(7);
  static const std::vector<TriangleQuadraturePoint> k12 = BuildRule(12);
  if (points <= 1) return k1;
  if (points <= 3) return k3;
  if (points <= 6) return k6;
  if (points <= 7) return k7;
  return k12;
}

double PointToPolygonFormFactor(const Vec3& x, const Vec3& n, const Vec3* vertices, int count) {
  if (vertices == nullptr || count < 3) return 0.0;
  const Vec3 normal = PolygonUnitNormal(vertices, count);
  if (normal.isZero(0.0)) return 0.0;
  return PointToConvexPolygon<0, false>(x, n, vertices, count, normal);
}

double TriangleSolidAngle(const Vec3& p, const Triangle& t) {
  const Vec3 a = t.vertex(0) - p, b = t.vertex(1) - p, c = t.vertex(2) - p;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = std::abs(a.dot(b.cross(c)));
  const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  // atan2 keeps the branch right when the denominator is negative (Ω > π).
  return 2.0 * std::atan2(numerator, denominator);
}

double PointToTriangleFormFactor(const Vec3& x, const Vec3& n, const Triangle& source) {
  return PointToTriangle(x, n, source, SafeUnitNormal(source));
}

double PointToTriangleFormFactor(const Vec3& x, const Vec3& n, const Triangle& source,
                                 const Vec3& source_unit_normal) {
  return PointToTriangle(x, n, source, source_unit_normal);
}

double TriangleToTriangleFormFactor(const Triangle& receiver, const Triangle& source,
                                    int quadrature_points) {
  return TriangleToTriangleFormFactor(receiver, SafeUnitNormal(receiver), source,
                                      SafeUnitNormal(source), quadrature_points);
}

double TriangleToTriangleFormFactor(const Triangle& receiver, const Vec3& receiver_unit_normal,
                                    const Triangle& source, const Vec3& source_unit_normal,
                                    int quadrature_points) {
  // Whole-pair rejection, exact by convexity: if no receiver vertex is
  // above the source's plane no quadrature point is. (Borderline pairs fall
  // through; the point factor handles them.)
  const double receiver_height = std::max({(receiver.p0 - source.p0).dot(source_unit_normal),
                                           (receiver.p1 - source.p0).dot(source_unit_normal),
                                           (receiver.p2 - source.p0).dot(source_unit_normal)});
  if (!(receiver_height > 0.0)) return 0.0;
  // Every quadrature point lies in the receiver's plane, so the source is
  // clipped to its front once per pair rather than once per point.
  Vec3 clipped[4];
  const int m = ClipTriangleToFront(source, receiver.p0, receiver_unit_normal, clipped);
  if (m < 3) return 0.0;

  double sum = 0.0;
  const std::vector<TriangleQuadraturePoint>& rule = TriangleQuadrature(quadrature_points);
  if (m == 3) {
    for (const TriangleQuadraturePoint& q : rule) {
      sum += q.weight * PointToConvexPolygon<3, true>(PointOnTriangle(receiver, q.barycentric),
                                                      receiver_unit_normal, clipped, 3,
                                                      source_unit_normal);
    }
  } else {
    for (const TriangleQuadraturePoint& q : rule) {
      sum += q.weight * PointToConvexPolygon<4, true>(PointOnTriangle(receiver, q.barycentric),
                                                      receiver_unit_normal, clipped, 4,
                                                      source_unit_normal);
    }
  }
  return std::min(sum, 1.0);
}

bool TrianglesFaceEachOther(const Triangle& receiver, const Triangle& source) {
  const Vec3 receiver_normal = receiver.ScaledNormal();
  const Vec3 source_normal = source.ScaledNormal();
  return SomeVertexInFront(receiver, receiver_normal, source) &&
         SomeVertexInFront(source, source_normal, receiver);
}

}  // namespace radiopt
