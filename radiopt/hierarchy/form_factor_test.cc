#include "radiopt/hierarchy/form_factor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "radiopt/hierarchy/analytic_form_factors.h"

namespace radiopt {
namespace {

// Closed forms: Howell's catalogue (hierarchy/analytic_form_factors.h).
double HowellB3(double a, double b, double c) {
  return PointToParallelRectangleFormFactor(a, b, c);
}
double HowellC11(double a, double b, double c) { return ParallelRectanglesFormFactor(a, b, c); }
double HowellC14(double w, double h, double l) {
  return PerpendicularRectanglesFormFactor(w, h, l);
}

// ---------------------------------------------------------------------------
// Geometry helpers.

// The parallelogram o, o + e1, o + e1 + e2, o + e2 as two triangles, front
// side along e1 × e2.
std::vector<Triangle> Quad(const Vec3& o, const Vec3& e1, const Vec3& e2) {
  return {Triangle{o, o + e1, o + e1 + e2}, Triangle{o, o + e1 + e2, o + e2}};
}

// The same parallelogram split into an n × n grid of quads.
std::vector<Triangle> GridQuad(const Vec3& o, const Vec3& e1, const Vec3& e2, int n) {
  std::vector<Triangle> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (const Triangle& t : Quad(o + (i * e1 + j * e2) / n, e1 / n, e2 / n)) out.push_back(t);
  return out;
}

// Area-weighted F from a set of receiver triangles to a set of sources.
double SetToSetFormFactor(const std::vector<Triangle>& receivers,
                          const std::vector<Triangle>& sources, int points) {
  double sum = 0.0, area = 0.0;
  for (const Triangle& r : receivers) {
    for (const Triangle& s : sources)
      sum += r.AreaM2() * TriangleToTriangleFormFactor(r, s, points);
    area += r.AreaM2();
  }
  return sum / area;
}

// Regular m-gon of radius r in the plane z = 0 centred on the origin,
// counter-clockwise seen from +z.
std::vector<Vec3> RegularPolygon(int m, double r) {
  std::vector<Vec3> v;
  for (int k = 0; k < m; ++k) {
    const double a = 2.0 * kPi * k / m;
    v.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
  }
  return v;
}

// Brute-force ∫ cos θ_x cos θ_s / (π d²) dA over the parallelogram
// (o, e1, e2) seen from (x, n): midpoint rule on m × m and 2m × 2m cells,
// Richardson-extrapolated (the midpoint rule's error is a series in 1/m²).
// Valid only when the whole source is in front of x and x in front of it.
double BruteForceParallelogram(const Vec3& x, const Vec3& n, const Vec3& o, const Vec3& e1,
                               const Vec3& e2, int m) {
  const Vec3 ns = e1.cross(e2).normalized();
  auto midpoint = [&](int cells) {
    const double cell_area = e1.cross(e2).norm() / (cells * cells);
    double sum = 0.0;
    for (int i = 0; i < cells; ++i) {
      for (int j = 0; j < cells; ++j) {
        const Vec3 y = o + ((i + 0.5) / cells) * e1 + ((j + 0.5) / cells) * e2;
        const Vec3 d = y - x;
        const double d2 = d.squaredNorm();
        sum += d.dot(n) * (-d.dot(ns)) / (kPi * d2 * d2);
      }
    }
    return sum * cell_area;
  };
  return (4.0 * midpoint(2 * m) - midpoint(m)) / 3.0;
}

// ---------------------------------------------------------------------------
// Quadrature.

struct RuleCase {
  int points;
  int degree;
};
constexpr RuleCase kRules[] = {{1, 1}, {3, 2}, {6, 4}, {7, 5}, {12, 6}};

double Factorial(int n) { return n <= 1 ? 1.0 : n * Factorial(n - 1); }

// Error of the rule's mean of x^i y^j over the triangle (0,0), (1,0), (0,1),
// whose exact mean is 2 i! j! / (i + j + 2)!.
double MonomialError(const std::vector<TriangleQuadraturePoint>& rule, int i, int j) {
  double q = 0.0;
  for (const TriangleQuadraturePoint& p : rule)
    q += p.weight * std::pow(p.barycentric[1], i) * std::pow(p.barycentric[2], j);
  return q - 2.0 * Factorial(i) * Factorial(j) / Factorial(i + j + 2);
}

TEST(TriangleQuadrature, RulesHaveTheirSizeAndPositiveWeightsSummingToOne) {
  for (const RuleCase& c : kRules) {
    const std::vector<TriangleQuadraturePoint>& rule = TriangleQuadrature(c.points);
    ASSERT_EQ(static_cast<int>(rule.size()), c.points);
    double total = 0.0;
    for (const TriangleQuadraturePoint& p : rule) {
      EXPECT_GT(p.weight, 0.0) << c.points << "-point rule";
      EXPECT_NEAR(p.barycentric.sum(), 1.0, 1e-15) << c.points << "-point rule";
      for (int k = 0; k < 3; ++k) {
        EXPECT_GT(p.barycentric[k], 0.0) << c.points << "-point rule: point outside";
        EXPECT_LT(p.barycentric[k], 1.0) << c.points << "-point rule: point outside";
      }
      total += p.weight;
    }
    EXPECT_NEAR(total, 1.0, 1e-15) << c.points << "-point rule";
  }
}

TEST(TriangleQuadrature, IntegratesPolynomialsOfItsDegreeExactlyAndNoHigher) {
  for (const RuleCase& c : kRules) {
    const std::vector<TriangleQuadraturePoint>& rule = TriangleQuadrature(c.points);
    for (int total = 0; total <= c.degree; ++total)
      for (int i = 0; i <= total; ++i)
        EXPECT_NEAR(MonomialError(rule, i, total - i), 0.0, 1e-15)
            << c.points << "-point rule on x^" << i << " y^" << total - i;
    // The claimed degree is the rule's real one: some monomial of the next
    // degree is integrated wrongly.
    double worst = 0.0;
    for (int i = 0; i <= c.degree + 1; ++i)
      worst = std::max(worst, std::abs(MonomialError(rule, i, c.degree + 1 - i)));
    EXPECT_GT(worst, 1e-6) << c.points << "-point rule is exact beyond degree " << c.degree;
  }
}

TEST(TriangleQuadrature, OtherCountsRoundUpToTheNextRule) {
  EXPECT_EQ(TriangleQuadrature(0).size(), 1u);
  EXPECT_EQ(TriangleQuadrature(2).size(), 3u);
  EXPECT_EQ(TriangleQuadrature(4).size(), 6u);
  EXPECT_EQ(TriangleQuadrature(5).size(), 6u);
  EXPECT_EQ(TriangleQuadrature(8).size(), 12u);
  EXPECT_EQ(TriangleQuadrature(13).size(), 12u);
  EXPECT_EQ(TriangleQuadrature(1000).size(), 12u);
  EXPECT_EQ(&TriangleQuadrature(7), &TriangleQuadrature(7)) << "rules must be shared statics";
}

// ---------------------------------------------------------------------------
// Point to polygon.

TEST(TriangleSolidAngle, OctantTriangleIsAnEighthOfTheSphere) {
  const Triangle t{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  EXPECT_NEAR(TriangleSolidAngle(Vec3::Zero(), t), 4.0 * kPi / 8.0, 1e-14);
  // Orientation does not matter; a point in the triangle's plane sees none.
  const Triangle flipped{Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0)};
  EXPECT_NEAR(TriangleSolidAngle(Vec3::Zero(), flipped), kPi / 2.0, 1e-14);
  EXPECT_NEAR(
      TriangleSolidAngle(Vec3(5, 3, 0), Triangle{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}), 0.0,
      1e-15);
}

// The 12 triangles of a closed box subtend the whole sphere from any point
// inside — including points close to a face, where one face takes almost 2π.
TEST(TriangleSolidAngle, ClosedBoxSumsToFourPiFromAnyInsidePoint) {
  const Vec3 lo(0, 0, 0), hi(2, 1, 3);
  std::vector<Triangle> faces;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double side : {lo[axis], hi[axis]}) {
      Vec3 c[4];
      for (int k = 0; k < 4; ++k) {
        c[k][axis] = side;
        c[k][u] = (k == 1 || k == 2) ? hi[u] : lo[u];
        c[k][v] = (k >= 2) ? hi[v] : lo[v];
      }
      faces.push_back({c[0], c[1], c[2]});
      faces.push_back({c[0], c[2], c[3]});
    }
  }
  for (const Vec3& p : {Vec3(1, 0.5, 1.5), Vec3(0.1, 0.9, 2.5), Vec3(1.999, 0.001, 0.002)}) {
    double total = 0.0;
    for (const Triangle& t : faces) total += TriangleSolidAngle(p, t);
    EXPECT_NEAR(total, 4.0 * kPi, 1e-12) << "from (" << p.transpose() << ")";
  }
}

TEST(PointToPolygonFormFactor, CentreBelowSquareMatchesHowellB3) {
  for (double side : {0.5, 1.0, 3.0}) {
    for (double height : {0.1, 1.0, 4.0}) {
      // Square centred above the origin facing down (-z) at `height`;
      // receiver at the origin facing up.
      const double s = 0.5 * side;
      const Vec3 v[4] = {Vec3(-s, -s, height), Vec3(-s, s, height), Vec3(s, s, height),
                         Vec3(s, -s, height)};
      const double expected = 4.0 * HowellB3(s, s, height);
      const double f = PointToPolygonFormFactor(Vec3::Zero(), Vec3::UnitZ(), v, 4);
      EXPECT_NEAR(f, expected, 1e-9) << "side " << side << " height " << height;
      // The two-triangle split gives the same value.
      const double f2 =
          PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), Triangle{v[0], v[1], v[2]}) +
          PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), Triangle{v[0], v[2], v[3]});
      EXPECT_NEAR(f2, expected, 1e-9) << "side " << side << " height " << height;
    }
  }
}

TEST(PointToPolygonFormFactor, OffCentreCornerMatchesHowellB3) {
  // Rectangle 0.7 × 1.9 at height 0.6 with a corner straight above x.
  const Vec3 x(0.3, -0.2, 0.0);
  const Vec3 v[4] = {x + Vec3(0, 0, 0.6), x + Vec3(0, 1.9, 0.6), x + Vec3(0.7, 1.9, 0.6),
                     x + Vec3(0.7, 0, 0.6)};
  EXPECT_NEAR(PointToPolygonFormFactor(x, Vec3::UnitZ(), v, 4), HowellB3(0.7, 1.9, 0.6), 1e-9);
}

TEST(PointToPolygonFormFactor, RegularPolygonsBracketTheDisk) {
  for (double radius : {0.5, 1.0, 2.0}) {
    for (double height : {0.5, 1.0, 2.0}) {
      // Facing down at `height` (reverse the order so the front is -z).
      std::vector<Vec3> inscribed = RegularPolygon(256, radius);
      std::vector<Vec3> circumscribed = RegularPolygon(256, radius / std::cos(kPi / 256));
      for (auto* poly : {&inscribed, &circumscribed}) {
        std::reverse(poly->begin(), poly->end());
        for (Vec3& p : *poly) p.z() = height;
      }
      const double disk = radius * radius / (height * height + radius * radius);
      const double f_in =
          PointToPolygonFormFactor(Vec3::Zero(), Vec3::UnitZ(), inscribed.data(), 256);
      const double f_out =
          PointToPolygonFormFactor(Vec3::Zero(), Vec3::UnitZ(), circumscribed.data(), 256);
      EXPECT_NEAR(f_in, disk, 1e-4) << "r " << radius << " h " << height;
      EXPECT_NEAR(f_out, disk, 1e-4) << "r " << radius << " h " << height;
      EXPECT_LT(f_in, disk) << "inscribed polygon must see less than the disk";
      EXPECT_GT(f_out, disk) << "circumscribed polygon must see more than the disk";
    }
  }
}

TEST(PointToPolygonFormFactor, TiltedSourceAndReceiverMatchBruteForce) {
  const Vec3 x(0.1, -0.3, 0.2);
  const Vec3 n = Vec3(0.3, -0.2, 1.0).normalized();
  // A parallelogram tilted ~40° from horizontal, above x and facing it.
  const Vec3 o(-0.4, 0.2, 1.1), e1(1.2, 0.1, 0.3), e2(0.2, 0.9, 0.8);
  const Vec3 ns = e2.cross(e1).normalized();  // Front: towards x.
  ASSERT_GT((x - o).dot(ns), 0.0);
  // Our polygon is counter-clockwise around ns: o, o + e2, o + e1 + e2, o + e1.
  const Vec3 v[4] = {o, o + e2, o + e1 + e2, o + e1};
  const double exact = PointToPolygonFormFactor(x, n, v, 4);
  const double brute = BruteForceParallelogram(x, n, o, e2, e1, 400);
  EXPECT_NEAR(exact, brute, 1e-8);
  EXPECT_GT(exact, 0.02) << "test geometry should see a sizeable source";
}

TEST(PointToPolygonFormFactor, SourceCrossingReceiverPlaneCountsOnlyItsFrontPart) {
  // Receiver at the origin facing +z; source triangle in the plane x = 1
  // facing -x, from z = -1 to z = 2: the plane z = 0 cuts it.
  const Vec3 x = Vec3::Zero(), n = Vec3::UnitZ();
  const Vec3 a(1, -1, -1), b(1, 0, 2), c(1, 1, -1);
  const Triangle source{a, b, c};
  ASSERT_LT(source.Normal().x(), 0.0) << "source must face the receiver";
  // Pre-clipped: the part with z >= 0 is the triangle (p, b, q), with p on
  // a-b and q on b-c at z = 0.
  const Vec3 p = a + (1.0 / 3.0) * (b - a), q = c + (1.0 / 3.0) * (b - c);
  const Vec3 clipped[3] = {p, b, q};
  const double expected = PointToPolygonFormFactor(x, n, clipped, 3);
  EXPECT_NEAR(PointToTriangleFormFactor(x, n, source), expected, 1e-14);
  EXPECT_GT(expected, 0.01);
  // A convex quad with one vertex (the last) behind the plane.
  const Vec3 quad[4] = {Vec3(1, -1, 0.5), Vec3(1, 0, 2), Vec3(1, 1, 0.5), Vec3(1, 0, -1)};
  const Vec3 quad_clipped[5] = {Vec3(1, -1, 0.5), Vec3(1, 0, 2), Vec3(1, 1, 0.5),
                                Vec3(1, 2.0 / 3.0, 0), Vec3(1, -2.0 / 3.0, 0)};
  EXPECT_NEAR(PointToPolygonFormFactor(x, n, quad, 4),
              PointToPolygonFormFactor(x, n, quad_clipped, 5), 1e-14);
}

TEST(PointToPolygonFormFactor, SourceBehindReceiverGivesZero) {
  // Source below the receiver's plane, facing up towards it.
  const Triangle source{Vec3(-1, -1, -1), Vec3(1, -1, -1), Vec3(0, 1, -1)};
  ASSERT_GT(source.Normal().z(), 0.0);
  EXPECT_EQ(PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), source), 0.0);
}

TEST(PointToPolygonFormFactor, ReceiverBehindSourceGivesZero) {
  // Source above the receiver but facing up, away from it (one-sided).
  const Triangle source{Vec3(-1, -1, 1), Vec3(1, -1, 1), Vec3(0, 1, 1)};
  ASSERT_GT(source.Normal().z(), 0.0);
  EXPECT_EQ(PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), source), 0.0);
  // The same source facing down is seen.
  const Triangle flipped{source.p0, source.p2, source.p1};
  EXPECT_GT(PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), flipped), 0.05);
}

TEST(PointToPolygonFormFactor, DegenerateInputGivesZeroNotNaN) {
  const Triangle sliver{Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(2, 0, 1)};
  const Triangle point{Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1)};
  EXPECT_EQ(PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), sliver), 0.0);
  EXPECT_EQ(PointToTriangleFormFactor(Vec3::Zero(), Vec3::UnitZ(), point), 0.0);
  const Vec3 two[2] = {Vec3(0, 0, 1), Vec3(1, 0, 1)};
  EXPECT_EQ(PointToPolygonFormFactor(Vec3::Zero(), Vec3::UnitZ(), two, 2), 0.0);
  const Triangle good{Vec3(-1, -1, 1), Vec3(0, 1, 1), Vec3(1, -1, 1)};
  EXPECT_EQ(TriangleToTriangleFormFactor(point, good, 7), 0.0);
  EXPECT_EQ(TriangleToTriangleFormFactor(good, point, 7), 0.0);
}

// Perpendicular unit squares sharing the edge y = z = 0, 0 <= x <= 1: the
// source is the floor (z = 0, y in [0, 1], facing +z) and the receiver the
// wall (y = 0, z in [0, 1], facing +y).
std::vector<Triangle> Floor() { return Quad(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()); }
std::vector<Triangle> Wall() { return Quad(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX()); }

double PointToSet(const Vec3& x, const Vec3& n, const std::vector<Triangle>& sources) {
  double f = 0.0;
  for (const Triangle& s : sources) f += PointToTriangleFormFactor(x, n, s);
  return f;
}

TEST(PointToPolygonFormFactor, PointOnSharedEdgeGivesTheLimitFromTheReceiver) {
  const Vec3 n = Vec3::UnitY();
  const Vec3 u = Vec3::UnitZ();  // Into the wall, away from the edge.
  // Mid-edge: the floor looks like a half-plane, F -> 1/2.
  const Vec3 mid(0.5, 0, 0);
  const double f_mid = PointToSet(mid, n, Floor());
  EXPECT_NEAR(f_mid, 0.5, 1e-12);
  EXPECT_NEAR(f_mid, PointToSet(mid + 1e-8 * u, n, Floor()), 1e-6);
  // Shared corner: a quadrant, F -> 1/4; each floor triangle is a wedge at
  // x with F = (cos ψ_out - cos ψ_in) / 4 (ψ measured from the edge).
  const Vec3 corner = Vec3::Zero();
  EXPECT_NEAR(PointToSet(corner, n, Floor()), 0.25, 1e-12);
  const double wedge = (1.0 - std::cos(kPi / 4)) / 4.0;  // Floor()[0]: ψ from 0 to 45°.
  EXPECT_NEAR(PointToTriangleFormFactor(corner, n, Floor()[0]), wedge, 1e-12);
  EXPECT_NEAR(PointToTriangleFormFactor(corner, n, Floor()[0]),
              PointToTriangleFormFactor(corner + 1e-8 * u, n, Floor()[0]), 1e-6);
}

TEST(PointToPolygonFormFactor, PointOnEdgeIsFiniteAndContinuousForAnyDihedralAngle) {
  // Receiver planes through the floor's edge y = z = 0 at dihedral angle
  // phi to the floor; x on the edge (at its middle, at an arbitrary point
  // and at both vertices).
  for (double phi_deg : {10.0, 45.0, 90.0, 120.0, 170.0}) {
    const double phi = phi_deg * kPi / 180.0;
    const Vec3 u(0, std::cos(phi), std::sin(phi));          // Into the receiver.
    const Vec3 n = Vec3(0, std::sin(phi), -std::cos(phi));  // Its normal (faces the floor).
    for (const Vec3& x : {Vec3(0.5, 0, 0), Vec3(0.7310001, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)}) {
      for (const Triangle& t : Floor()) {
        const double f = PointToTriangleFormFactor(x, n, t);
        ASSERT_TRUE(std::isfinite(f)) << "phi " << phi_deg;
        EXPECT_GE(f, 0.0);
        EXPECT_LE(f, 1.0);
      }
      // Continuity from the receiver side, across the in-plane tolerance:
      // moving off the edge by t changes F by O(t) (measured <= 0.95 t).
      const double limit = PointToSet(x, n, Floor());
      for (double t : {1e-15, 1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7}) {
        EXPECT_NEAR(PointToSet(x + t * u, n, Floor()), limit, 2.0 * t + 1e-14)
            << "phi " << phi_deg << " x " << x.transpose() << " offset " << t;
      }
    }
    // Mid-edge, the floor is a half-plane filling the dihedral wedge of
    // directions between itself and -u, whose projected solid angle is
    // (1 + cos phi) / 2.
    EXPECT_NEAR(PointToSet(Vec3(0.5, 0, 0), n, Floor()), 0.5 * (1.0 + std::cos(phi)), 1e-12)
        << "phi " << phi_deg;
  }
}

TEST(PointToPolygonFormFactor, PointInSourcePlaneAwayFromItGivesZero) {
  const Triangle t = Floor()[0];
  // Coplanar receivers see nothing, whether facing up or down.
  EXPECT_EQ(PointToTriangleFormFactor(Vec3(-1, -1, 0), Vec3::UnitZ(), t), 0.0);
  EXPECT_EQ(PointToTriangleFormFactor(Vec3(0.2, 0.1, 0), Vec3::UnitZ(), t), 0.0);
  // A tilted receiver in the plane, away from the triangle, sees it edge-on.
  const Vec3 n = Vec3(1, 1, 1).normalized();
  EXPECT_NEAR(PointToTriangleFormFactor(Vec3(-1, -1, 0), n, t), 0.0, 1e-15);
}

// ---------------------------------------------------------------------------
// Triangle to triangle.

TEST(TriangleToTriangleFormFactor, ParallelUnitSquaresMatchHowellC11) {
  const double expected = HowellC11(1.0, 1.0, 1.0);
  ASSERT_NEAR(expected, 0.19982, 5e-6) << "closed form mis-typed";
  // Receiver at z = 0 facing up, source at z = 1 facing down.
  const std::vector<Triangle> receiver = Quad(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY());
  const std::vector<Triangle> source = Quad(Vec3(0, 0, 1), Vec3::UnitY(), Vec3::UnitX());
  for (const RuleCase& c : kRules) {
    const double f = SetToSetFormFactor(receiver, source, c.points);
    std::printf("parallel squares, %2d points: F = %.6f, relative error %+.2e\n", c.points, f,
                f / expected - 1.0);
    if (c.points >= 7) {
      EXPECT_NEAR(f / expected, 1.0, 5e-3) << c.points << " points";
    }
  }
}

TEST(TriangleToTriangleFormFactor, PerpendicularSquaresSharingAnEdgeMatchHowellC14) {
  const double expected = HowellC14(1.0, 1.0, 1.0);
  ASSERT_NEAR(expected, 0.20004, 5e-6) << "closed form mis-typed";
  double error12 = 0.0;
  for (const RuleCase& c : kRules) {
    const double f = SetToSetFormFactor(Wall(), Floor(), c.points);
    std::printf("perpendicular squares, %2d points: F = %.6f, relative error %+.2e\n", c.points, f,
                f / expected - 1.0);
    if (c.points == 12) error12 = f / expected - 1.0;
  }
  EXPECT_NEAR(error12, 0.0, 5e-3) << "12 points";
  // Reciprocity of the whole squares (equal areas).
  EXPECT_NEAR(SetToSetFormFactor(Floor(), Wall(), 12), SetToSetFormFactor(Wall(), Floor(), 12),
              5e-3 * expected);
}

TEST(TriangleToTriangleFormFactor, RowsOfClosedEnclosuresSumToOne) {
  // A unit cube with 3 x 3 quads per face, a 2 × 3 × 1.5 box with 2
  // triangles per face turned and moved off the axes, all facing inward.
  auto box = [](const Vec3& size, int grid, const Mat3& rotation, const Vec3& offset) {
    const Vec3 X = size.x() * Vec3::UnitX(), Y = size.y() * Vec3::UnitY(),
               Z = size.z() * Vec3::UnitZ();
    std::vector<Triangle> all;
    auto add = [&](const Vec3& o, const Vec3& e1, const Vec3& e2) {
      for (Triangle t : GridQuad(o, e1, e2, grid)) {
        t.p0 = rotation * t.p0 + offset;
        t.p1 = rotation * t.p1 + offset;
        t.p2 = rotation * t.p2 + offset;
        all.push_back(t);
      }
    };
    add(Vec3::Zero(), X, Y);  // Floor, facing +z.
    add(Z, Y, X);             // Ceiling, facing -z.
    add(Vec3::Zero(), Z, X);  // y = 0, facing +y.
    add(Y, X, Z);             // y = Y, facing -y.
    add(Vec3::Zero(), Y, Z);  // x = 0, facing +x.
    add(X, Z, Y);             // x = X, facing -x.
    return all;
  };
  const Mat3 turn = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<std::vector<Triangle>> enclosures = {
      box(Vec3(1, 1, 1), 3, Mat3::Identity(), Vec3::Zero()),
      box(Vec3(2, 3, 1.5), 1, turn, Vec3(10.0, -4.0, 7.0))};
  for (size_t e = 0; e < enclosures.size(); ++e) {
    const std::vector<Triangle>& tris = enclosures[e];
    const Vec3 centre = [&] {
      Vec3 c = Vec3::Zero();
      for (const Triangle& t : tris) c += t.Centroid();
      return Vec3(c / tris.size());
    }();
    for (const Triangle& t : tris) ASSERT_GT(t.Normal().dot(centre - t.Centroid()), 0.0);
    for (const RuleCase& c : kRules) {
      double worst = 0.0;
      for (size_t i = 0; i < tris.size(); ++i) {
        double row = 0.0;
        for (size_t j = 0; j < tris.size(); ++j)
          if (j != i) row += TriangleToTriangleFormFactor(tris[i], tris[j], c.points);
        worst = std::max(worst, std::abs(row - 1.0));
        EXPECT_NEAR(row, 1.0, 1e-9)
            << "enclosure " << e << " receiver " << i << ", " << c.points << " points";
      }
      std::printf("enclosure %zu (%zu triangles), %2d points: max |row sum - 1| = %.1e\n", e,
                  tris.size(), c.points, worst);
    }
  }
}

// A random triangle with vertices in the unit cube around `centre`.
Triangle RandomTriangle(std::mt19937_64& rng, const Vec3& centre) {
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  auto p = [&] { return Vec3(centre + Vec3(d(rng), d(rng), d(rng))); };
  return Triangle{p(), p(), p()};
}

double LongestEdge(const Triangle& t) {
  return std::max({(t.p1 - t.p0).norm(), (t.p2 - t.p1).norm(), (t.p0 - t.p2).norm()});
}

double SmallestAngle(const Triangle& t) {
  double smallest = kPi;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = (t.vertex((k + 1) % 3) - t.vertex(k)).normalized();
    const Vec3 b = (t.vertex((k + 2) % 3) - t.vertex(k)).normalized();
    smallest = std::min(smallest, std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
  }
  return smallest;
}

// Orients a and b to face each other and returns the separation of the
// pair: the smallest height of a vertex of either above the other's plane,
// over the longest edge of the two (negative when one crosses or lies
// behind the other's plane).
double OrientFacing(Triangle* a, Triangle* b) {
  if ((b->Centroid() - a->p0).dot(a->Normal()) < 0) std::swap(a->p1, a->p2);
  if ((a->Centroid() - b->p0).dot(b->Normal()) < 0) std::swap(b->p1, b->p2);
  double height = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    height = std::min(height, (b->vertex(k) - a->p0).dot(a->Normal()));
    height = std::min(height, (a->vertex(k) - b->p0).dot(b->Normal()));
  }
  return height / std::max(LongestEdge(*a), LongestEdge(*b));
}

// Quadrature error dominates reciprocity: 1 - A_j F_ji / A_i F_ij measures
// how well the 12-point rule integrates the point factor over each side.
// For pairs whose vertices are all at least half the longest edge away from
// the other's plane the integrand is smooth enough for 1e-3; far pairs do
// much better. (Closer pairs are the refinement's job: see the shared-edge
// test below.)
TEST(TriangleToTriangleFormFactor, IsReciprocalForSeparatedPairs) {
  std::mt19937_64 rng(20240607);
  struct Case {
    const char* name;
    double distance;
    double min_separation;
    double tolerance;
  };
  for (const Case& c : {Case{"separated", 1.0, 0.5, 1e-3}, Case{"distant", 6.0, 0.5, 1e-6}}) {
    double worst = 0.0;
    int pairs = 0;
    while (pairs < 300) {
      std::uniform_real_distribution<double> d(-1.0, 1.0);
      const Vec3 direction = Vec3(d(rng), d(rng), d(rng)).normalized();
      Triangle a = RandomTriangle(rng, Vec3::Zero());
      Triangle b = RandomTriangle(rng, c.distance * direction);
      if (a.AreaM2() < 0.02 || b.AreaM2() < 0.02) continue;  // No slivers.
      if (OrientFacing(&a, &b) < c.min_separation) continue;
      ++pairs;
      const double ab = a.AreaM2() * TriangleToTriangleFormFactor(a, b, 12);
      const double ba = b.AreaM2() * TriangleToTriangleFormFactor(b, a, 12);
      ASSERT_GT(ab, 0.0);
      const double rel = std::abs(ab / ba - 1.0);
      worst = std::max(worst, rel);
      EXPECT_LT(rel, c.tolerance) << c.name << " pair " << pairs << ": A_i F_ij = " << ab
                                  << ", A_j F_ji = " << ba;
    }
    std::printf("reciprocity, %s pairs (%d), 12 points: max relative error %.1e\n", c.name, pairs,
                worst);
  }
}

// The four children of t at its edge midpoints, as ElementForest splits.
std::vector<Triangle> Split(const std::vector<Triangle>& parents) {
  std::vector<Triangle> out;
  for (const Triangle& t : parents) {
    const Vec3 a = 0.5 * (t.p0 + t.p1), b = 0.5 * (t.p1 + t.p2), c = 0.5 * (t.p2 + t.p0);
    out.insert(out.end(), {Triangle{t.p0, a, c}, Triangle{a, t.p1, b}, Triangle{c, b, t.p2},
                           Triangle{a, b, c}});
  }
  return out;
}

// At a shared edge the point factor has a t log t profile across the
// receiver, which a single 12-point rule integrates only to a few percent
// for random pairs (measured worst 3e-2 over 300 well-shaped pairs). The
// error falls ~4x per 4-way split of the receiver, so the refinement
// restores reciprocity: after four levels (256 sub-triangles) it is 1e-3.
TEST(TriangleToTriangleFormFactor, ReciprocityAtSharedEdgesConvergesUnderSubdivision) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  auto p = [&] { return Vec3(d(rng), d(rng), d(rng)); };
  double worst_single = 0.0, worst_split = 0.0;
  int pairs = 0;
  while (pairs < 60) {
    const Vec3 s0 = p(), s1 = p();
    const Triangle a{s0, s1, p()}, b{s1, s0, p()};
    if (SmallestAngle(a) < kPi / 6 || SmallestAngle(b) < kPi / 6) continue;
    if ((b.p2 - a.p0).dot(a.Normal()) <= 0.0 || (a.p2 - b.p0).dot(b.Normal()) <= 0.0) continue;
    const double dihedral = std::acos(std::clamp(a.Normal().dot(b.Normal()), -1.0, 1.0));
    if (dihedral < kPi / 6 || dihedral > 5 * kPi / 6) continue;
    ++pairs;
    const double single = std::abs(a.AreaM2() * TriangleToTriangleFormFactor(a, b, 12) /
                                       (b.AreaM2() * TriangleToTriangleFormFactor(b, a, 12)) -
                                   1.0);
    std::vector<Triangle> as{a}, bs{b};
    for (int level = 0; level < 4; ++level) {
      as = Split(as);
      bs = Split(bs);
    }
    auto area_times_f = [](const std::vector<Triangle>& receivers, const Triangle& source) {
      double sum = 0.0;
      for (const Triangle& r : receivers)
        sum += r.AreaM2() * TriangleToTriangleFormFactor(r, source, 12);
      return sum;
    };
    const double split = std::abs(area_times_f(as, b) / area_times_f(bs, a) - 1.0);
    worst_single = std::max(worst_single, single);
    worst_split = std::max(worst_split, split);
    EXPECT_LT(split, 1e-3) << "pair " << pairs;
  }
  std::printf(
      "reciprocity at shared edges (%d pairs), 12 points: max relative error %.1e "
      "unsplit, %.1e with receivers split 4 levels\n",
      pairs, worst_single, worst_split);
}

TEST(TriangleToTriangleFormFactor, PrecomputedNormalsGiveTheSameValue) {
  std::mt19937_64 rng(7);
  int pairs = 0;
  while (pairs < 50) {
    Triangle a = RandomTriangle(rng, Vec3::Zero());
    Triangle b = RandomTriangle(rng, Vec3(0.3, 0.8, 0.5));
    if (OrientFacing(&a, &b) <= 0.0) continue;
    ++pairs;
    for (const RuleCase& c : kRules) {
      EXPECT_EQ(TriangleToTriangleFormFactor(a, b, c.points),
                TriangleToTriangleFormFactor(a, a.Normal(), b, b.Normal(), c.points));
    }
    const Vec3 x = PointOnTriangle(a, Vec3(0.2, 0.3, 0.5));
    EXPECT_EQ(PointToTriangleFormFactor(x, a.Normal(), b),
              PointToTriangleFormFactor(x, a.Normal(), b, b.Normal()));
  }
}

TEST(TriangleToTriangleFormFactor, PairsNotFacingGiveZero) {
  const Triangle up{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const Triangle above_up{Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)};
  const Triangle coplanar{Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  EXPECT_EQ(TriangleToTriangleFormFactor(up, above_up, 12), 0.0) << "source faces away";
  EXPECT_EQ(TriangleToTriangleFormFactor(above_up, up, 12), 0.0) << "receiver faces away";
  EXPECT_EQ(TriangleToTriangleFormFactor(up, coplanar, 12), 0.0) << "coplanar";
}

// ---------------------------------------------------------------------------
// Facing test.

TEST(TrianglesFaceEachOther, ClassifiesPlaneSides) {
  const Mat3 turn = Eigen::AngleAxisd(1.1, Vec3(3, -1, 2).normalized()).toRotationMatrix();
  const Vec3 far(1234.5, -678.9, 42.0);
  auto place = [&](Triangle t) {
    t.p0 = turn * t.p0 + far;
    t.p1 = turn * t.p1 + far;
    t.p2 = turn * t.p2 + far;
    return t;
  };
  const std::vector<Triangle> floor = Floor(), wall = Wall();
  // Coplanar neighbours (rounding in a far-off, turned frame must not make
  // them face each other).
  EXPECT_FALSE(TrianglesFaceEachOther(place(floor[0]), place(floor[1])));
  EXPECT_FALSE(TrianglesFaceEachOther(place(floor[1]), place(floor[0])));
  // Perpendicular, sharing an edge, facing each other.
  EXPECT_TRUE(TrianglesFaceEachOther(place(wall[0]), place(floor[0])));
  EXPECT_TRUE(TrianglesFaceEachOther(place(floor[0]), place(wall[1])));
  // Back to back: the wall flipped to face -y.
  const Triangle wall_back{wall[0].p0, wall[0].p2, wall[0].p1};
  EXPECT_FALSE(TrianglesFaceEachOther(place(wall_back), place(floor[0])));
  EXPECT_FALSE(TrianglesFaceEachOther(place(floor[0]), place(wall_back)));
  // One sees the other's back: floor facing down under a ceiling facing up.
  const Triangle ceiling_up{Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)};
  const Triangle floor_up{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_FALSE(TrianglesFaceEachOther(place(floor_up), place(ceiling_up)));
  EXPECT_FALSE(TrianglesFaceEachOther(place(ceiling_up), place(floor_up)));
  const Triangle ceiling_down{ceiling_up.p0, ceiling_up.p2, ceiling_up.p1};
  EXPECT_TRUE(TrianglesFaceEachOther(place(floor_up), place(ceiling_down)));
}

}  // namespace
}  // namespace radiopt
