// The reference's calculation points (backward path tracing with next-event
// estimation) against closed forms (the furnace's points are checked with its
// surfaces in light_tracer_test.cc): a point under a luminous
// rectangle (the differential-element form factor), beside and behind an
// occluder from a point light (exact, no noise), and under the light a lit
// floor reflects (quadrature of the one-bounce integral). Each statistical
// check allows 4 standard errors and also bounds the error itself.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "radiopt/reference/light_tracer.h"
#include "radiopt/scene/scene.h"

namespace radiopt {
namespace {

constexpr double kPointSigmas = 4.0;

LightTracerOptions PointOptions(int64_t paths_per_point) {
  LightTracerOptions options;
  options.photons = 1'000;  // The surfaces are not what these tests look at.
  options.batches = 16;
  options.threads = 2;
  options.paths_per_point = paths_per_point;
  return options;
}

ReferencePoint Point(const std::string& name, const Vec3& position, const Vec3& normal) {
  return ReferencePoint{name, position, normal.normalized()};
}

// The form factor from a differential element to a parallel X × Y rectangle
// at height h whose corner lies on the element's normal.
double CornerFormFactor(double x, double y, double h) {
  const double a = x / h, b = y / h;
  return (a / std::sqrt(1 + a * a) * std::atan(b / std::sqrt(1 + a * a)) +
          b / std::sqrt(1 + b * b) * std::atan(a / std::sqrt(1 + b * b))) /
         (2.0 * kPi);
}

void ExpectNearReference(const PointReference& p, double expected, double bound_relative) {
  EXPECT_NEAR(p.illuminance_lux, expected, kPointSigmas * p.standard_error_lux) << p.name;
  EXPECT_NEAR(p.illuminance_lux, expected, bound_relative * expected) << p.name;
  EXPECT_LT(p.standard_error_lux, bound_relative * expected / kPointSigmas) << p.name;
}

// A black-backed luminous 2a × 2b rectangle facing down at height h, nothing
// else: a point under its centre and one under a corner receive π L F with
// the closed-form form factor (four corner pieces, and one); a point facing
// away receives nothing.
TEST(PointReference, LuminousRectangleMatchesTheFormFactor) {
  const double luminance = 50.0, a = 0.6, bb = 0.3, h = 0.8;
  SceneBuilder b;
  const int panel = b.AddMaterial("panel", Rgb::Zero(), Rgb::Constant(luminance));
  // Front faces −y: u × v = (2a,0,0) × (0,0,2bb) ∝ −y.
  b.AddQuad("Panel", panel, Vec3(-a, h, -bb), Vec3(2 * a, 0, 0), Vec3(0, 0, 2 * bb));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_LT(scene->surfaces[0].triangles[0].Normal().y(), -0.99);
  const std::vector<ReferencePoint> points = {Point("centre", Vec3(0, 0, 0), Vec3(0, 1, 0)),
                                              Point("corner", Vec3(a, 0, bb), Vec3(0, 1, 0)),
                                              Point("away", Vec3(0, 0, 0), Vec3(0, -1, 0))};
  StatusOr<ReferenceResult> r = TraceReference(*scene, PointOptions(160'000), points);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectNearReference(r->points[0], kPi * luminance * 4.0 * CornerFormFactor(a, bb, h), 0.01);
  ExpectNearReference(r->points[1], kPi * luminance * CornerFormFactor(2 * a, 2 * bb, h), 0.01);
  EXPECT_EQ(r->points[2].illuminance_lux, 0.0);
}

// A point light over a black floor with a black sheet hanging between it
// and one point: the open point receives I cos θ / r² exactly (no noise),
// the shadowed one nothing.
TEST(PointReference, PointLightIsExactAndShadowed) {
  const double flux = 4.0 * kPi * 100.0;  // 100 cd.
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-2, 0, 2), Vec3(4, 0, 0), Vec3(0, 0, -4));
  b.AddQuad("Sheet", black, Vec3(0.5, 0.5, -0.5), Vec3(0, 0, 1), Vec3(1, 0, 0));
  b.AddPointLight("Lamp", Vec3(0, 2, 0), flux);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const Vec3 open(-1.0, 0.0, 0.5), tilted_normal = Vec3(0.3, 1, 0).normalized();
  const std::vector<ReferencePoint> points = {
      Point("open", open, tilted_normal), Point("shadowed", Vec3(1.0, 0.0, 0.0), Vec3(0, 1, 0))};
  StatusOr<ReferenceResult> r = TraceReference(*scene, PointOptions(1'600), points);
  ASSERT_TRUE(r.ok()) << r.status();
  const Vec3 d = Vec3(0, 2, 0) - open;
  const double expected = 100.0 * tilted_normal.dot(d.normalized()) / d.squaredNorm();
  EXPECT_NEAR(r->points[0].illuminance_lux, expected, 1e-9 * expected);
  EXPECT_NEAR(r->points[0].direct_illuminance_lux, expected, 1e-9 * expected);
  EXPECT_EQ(r->points[0].standard_error_lux, 0.0);
  EXPECT_EQ(r->points[1].illuminance_lux, 0.0);
}

// A point light at height H over a grey floor square; a point at height z
// facing down sees only the floor: E = ∫ ρ/π E_floor(y) cos² / r² dA with
// E_floor = I H / d³ (midpoint rule on a fine grid). Tests the light at a
// path's vertex and one reflection.
TEST(PointReference, LightReflectedByAFloorMatchesQuadrature) {
  const double flux = 1000.0, rho = 0.6, half = 1.0, height = 1.5;
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(rho));
  b.AddQuad("Floor", grey, Vec3(-half, 0, half), Vec3(2 * half, 0, 0), Vec3(0, 0, -2 * half));
  b.AddPointLight("Lamp", Vec3(0, height, 0), flux);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const Vec3 x(0.3, 0.5, -0.2);
  StatusOr<ReferenceResult> r =
      TraceReference(*scene, PointOptions(200'000), {Point("under", x, Vec3(0, -1, 0))});
  ASSERT_TRUE(r.ok()) << r.status();
  const int n = 800;
  const double cell = 2 * half / n, intensity_cd = flux / (4.0 * kPi);
  double expected = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      const Vec3 y(-half + (i + 0.5) * cell, 0.0, -half + (k + 0.5) * cell);
      const double d = (Vec3(0, height, 0) - y).norm();
      const double e_floor = intensity_cd * height / (d * d * d);
      const double r2 = (x - y).squaredNorm();
      expected += rho / kPi * e_floor * (x.y() * x.y() / r2) / r2 * cell * cell;
    }
  }
  EXPECT_EQ(r->points[0].direct_illuminance_lux, 0.0);  // The lamp is behind it.
  ExpectNearReference(r->points[0], expected, 0.01);
}

TEST(PointReference, ComparisonIsRmsAndMaxOfRelativeErrors) {
  ReferenceResult reference;
  reference.points = {{"A", 100.0, 1.0, 0.0}, {"B", 50.0, 1.0, 0.0}, {"dark", 0.0, 0.0, 0.0}};
  // A +10 %, B −2 %, dark skipped.
  StatusOr<PointComparison> c = ComparePointsWithReference(reference, {110.0, 49.0, 3.0});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_NEAR(c->rms_relative, std::sqrt((0.01 + 0.0004) / 2.0), 1e-12);
  EXPECT_NEAR(c->max_abs_relative, 0.1, 1e-12);
  EXPECT_EQ(c->max_point, "A");
  EXPECT_EQ(c->compared, 2);
  EXPECT_NEAR(c->reference_standard_error_rms_relative, std::sqrt((1e-4 + 4e-4) / 2.0), 1e-12);
  EXPECT_FALSE(ComparePointsWithReference(reference, {1.0}).ok());
}

}  // namespace
}  // namespace radiopt
