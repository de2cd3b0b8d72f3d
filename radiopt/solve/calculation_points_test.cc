// Calculation points near surfaces: the near field's second gather
// (calculation_points.h, "Near field") against closed forms.
#include "radiopt/solve/calculation_points.h"

#include <gtest/gtest.h>

#include <cmath>

#include "radiopt/solve/internal/test_box.h"

namespace radiopt {
namespace {

constexpr double kLightFluxLm = 1000.0;
const Vec3 kLight(0.0, 1.0, 0.0);
constexpr double kFloorReflectance = 0.5;

// A grey 4 × 4 m floor under a point light 1 m up: the only surface, so its
// radiosity is ρ E_direct(y) exactly, and a point looking down at it
// receives ∫ ρ E_direct(y) cos θ_x cos θ_y / (π r²) dA.
Scene LightOverGreyFloor() {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(kFloorReflectance));
  b.AddQuad("Floor", grey, Vec3(-2, 0, -2), Vec3(0, 0, 4), Vec3(4, 0, 0));
  b.AddPointLight("Bulb", kLight, kLightFluxLm);
  return *std::move(b).Build();
}

// The integral above for a point at (x, h, z) facing down, by the midpoint
// rule on cells of 2.5 mm (the integrand's peak is h wide; h >= 0.1 m here).
double ReflectedByFloorLux(const Vec3& point) {
  constexpr int kCells = 1600;
  const double cell = 4.0 / kCells, h = point.y();
  const double intensity_cd = kLightFluxLm / (4 * kPi);
  double sum = 0.0;
  for (int i = 0; i < kCells; ++i) {
    for (int k = 0; k < kCells; ++k) {
      const Vec3 y(-2 + (i + 0.5) * cell, 0, -2 + (k + 0.5) * cell);
      const double light_r2 = (kLight - y).squaredNorm();
      const double direct_lux = intensity_cd * kLight.y() / (light_r2 * std::sqrt(light_r2));
      const double r2 = (point - y).squaredNorm();
      sum += kFloorReflectance * direct_lux * h * h / (kPi * r2 * r2);
    }
  }
  return sum * cell * cell;
}

// Coarse leaves (the floor is not split below 1 m²), so that a leaf's mean
// radiosity differs from its radiosity under the point.
RadiosityOptions CoarseOptions() {
  RadiosityOptions options;
  options.refinement.min_element_area_m2 = 1.0;
  options.refinement.min_light_element_area_m2 = 1.0;
  return options;
}

TEST(CalculationPointsNearField, PointOverALitFloorSeesTheRadiosityBelowIt) {
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(LightOverGreyFloor(), CoarseOptions(), nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const std::vector<CalculationPoint> points = {{"low", Vec3(0.3, 0.25, 0.2), Vec3(0, -1, 0)},
                                                {"edge", Vec3(1.8, 0.25, -1.7), Vec3(0, -1, 0)}};
  CalculationPointOptions off;
  off.near_field_ratio = 0.0;
  StatusOr<std::vector<PointIlluminance>> gathered =
      ComputePointIlluminance(*solution, points, CalculationPointOptions());
  StatusOr<std::vector<PointIlluminance>> means = ComputePointIlluminance(*solution, points, off);
  ASSERT_TRUE(gathered.ok() && means.ok());
  double worst_means = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double expected = ReflectedByFloorLux(points[i].position_m);
    // The light never reaches a point facing down: all of it is indirect.
    EXPECT_EQ(Luminance((*gathered)[i].direct_lux), 0.0);
    const double error = (*gathered)[i].illuminance_lux() / expected - 1.0;
    EXPECT_LT(std::abs(error), 0.01)
        << points[i].name << ": " << (*gathered)[i].illuminance_lux() << " lx against " << expected;
    worst_means = std::max(worst_means, std::abs((*means)[i].illuminance_lux() / expected - 1.0));
  }
  // The leaves' means alone are far off here: the case tests the near field.
  EXPECT_GT(worst_means, 0.03);
}

// In a furnace (E = 1, ρ = 0.5, B = 2 everywhere) a piece's gathered
// radiosity E + ρ H is 2 as well: a point in a corner, where every
// neighbouring element is near, still sees exactly B.
TEST(CalculationPointsNearField, CornerPointInAFurnaceSeesTheUniformRadiosity) {
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(0.5), Rgb::Constant(1.0 / kPi));
  b.AddBox("box", m, Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/true);
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(*std::move(b).Build(), RadiosityOptions(), nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const std::vector<CalculationPoint> points = {
      {"corner", Vec3(0.03, 0.97, 0.03), Vec3(1, -1, 1).normalized()},
      {"on wall by the floor", Vec3(0.0, 0.05, 0.5), Vec3(1, 0, 0)},
      {"by the edge", Vec3(0.5, 0.02, 0.02), Vec3(0, 0, 1)}};
  StatusOr<std::vector<PointIlluminance>> result =
      ComputePointIlluminance(*solution, points, CalculationPointOptions());
  ASSERT_TRUE(result.ok()) << result.status();
  for (const PointIlluminance& p : *result) EXPECT_NEAR(p.illuminance_lux(), 2.0, 2e-3) << p.name;
}

TEST(CalculationPointsNearField, RejectsBadOptions) {
  CalculationPointOptions options;
  options.near_field_ratio = -1.0;
  EXPECT_NE(options.Validate().message().find("near_field_ratio"), std::string::npos);
  options = CalculationPointOptions();
  options.near_field_levels = 9;
  EXPECT_NE(options.Validate().message().find("near_field_levels"), std::string::npos);
}

}  // namespace
}  // namespace radiopt
