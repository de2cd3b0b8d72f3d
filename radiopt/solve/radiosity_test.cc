// Analytic answers for the hierarchical radiosity solver.
#include "radiopt/solve/radiosity.h"

#include <gtest/gtest.h>

#include <cmath>

#include "radiopt/hierarchy/analytic_form_factors.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/internal/test_box.h"
#include "radiopt/solve/internal/test_surface_stats.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

RadiosityOptions FineOptions() {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-5;
  options.refinement.min_element_area_m2 = 1e-4;
  options.refinement.form_factor_quadrature_points = 7;
  return options;
}

Scene TwoSquares(bool perpendicular) {
  SceneBuilder b;
  const int emitter = b.AddMaterial("emitter", Rgb::Zero(), Rgb::Constant(100.0 / kPi));
  const int black = b.AddMaterial("black", Rgb::Zero());
  if (perpendicular) {
    // Vertical emitter in the plane x = 0 facing +x; receiver on the floor.
    b.AddQuad("Emitter", emitter, Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));
  } else {
    b.AddQuad("Emitter", emitter, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));
  }
  b.AddQuad("Receiver", black, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

TEST(Radiosity, ParallelSquaresMatchHowell) {
  const double expected = 100.0 * ParallelRectanglesFormFactor(1, 1, 1);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(TwoSquares(false), FineOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const double mean = Stats(ComputeSurfaceStatistics(*solution), "Receiver").mean_illuminance_lux;
  EXPECT_NEAR(mean, expected, 0.005 * expected) << summary.FullReport();
}

TEST(Radiosity, PerpendicularSquaresMatchHowell) {
  const double expected = 100.0 * PerpendicularRectanglesFormFactor(1, 1, 1);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(TwoSquares(true), FineOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const double mean = Stats(ComputeSurfaceStatistics(*solution), "Receiver").mean_illuminance_lux;
  EXPECT_NEAR(mean, expected, 0.005 * expected) << summary.FullReport();
}

Scene FurnaceBox(double rho, double exitance) {
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(rho), Rgb::Constant(exitance / kPi));
  b.AddBox("box", m, Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/true);
  return *std::move(b).Build();
}

class FurnaceTest : public ::testing::TestWithParam<double> {};

TEST_P(FurnaceTest, EverySurfaceReachesEOverOneMinusRho) {
  const double rho = GetParam();
  const double expected = 1.0 / (1.0 - rho);
  RadiosityOptions options;
  options.tolerance_relative = 1e-9;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(FurnaceBox(rho, 1.0), options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  const Eigen::VectorXd b = solution->leaf_radiosity().col(0);
  EXPECT_NEAR(b.minCoeff(), expected, 1e-3 * expected) << "rho " << rho << "\n"
                                                       << summary.FullReport();
  EXPECT_NEAR(b.maxCoeff(), expected, 1e-3 * expected) << "rho " << rho << "\n"
                                                       << summary.FullReport();
  // Bounded work at the stiff end (Jacobi would need ~ln(1e-9)/ln(rho) sweeps).
  EXPECT_LT(summary.sweeps, 200) << summary.FullReport();
}

INSTANTIATE_TEST_SUITE_P(Reflectances, FurnaceTest, ::testing::Values(0.5, 0.9, 0.99, 0.999));

TEST(Radiosity, LampBoxConservesEnergy) {
  // A closed 2 m box with one emitting ceiling tile: the flux absorbed by all
  // surfaces equals the flux emitted, and Σ H A = Φ / (1 - ρ).
  const double rho = 0.5, exitance = 1000.0;
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb::Constant(rho));
  const int lamp = b.AddMaterial("lamp", Rgb::Constant(rho), Rgb::Constant(exitance / kPi));
  AddLampBox(&b, wall, lamp);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const double flux = exitance * 0.25;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  double incident = 0.0;
  for (const SurfaceStatistics& s : ComputeSurfaceStatistics(*solution))
    incident += s.mean_illuminance_lux * s.area_m2;
  EXPECT_NEAR(incident, flux / (1 - rho), 0.005 * flux / (1 - rho)) << summary.FullReport();
  EXPECT_NEAR(solution->AbsorbedFluxLm(), flux, 0.005 * flux);
}

// Flux a cos^n spot (or, with n < 0, an isotropic point light) at height h
// sends onto a centred square floor of half-width w: the polar integral of
// I(θ) over the solid angle the square subtends, with the inner integral in
// closed form: ∫_0^Θ Φ (n+1)/(2π) cos^n θ sin θ dθ = Φ/(2π) (1 - cos^{n+1} Θ).
double FluxOnSquare(double flux, double n, double h, double w) {
  const int steps = 200000;
  double sum = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double phi = (k + 0.5) * 2 * kPi / steps;
    const double d = w / std::max(std::abs(std::cos(phi)), std::abs(std::sin(phi)));
    const double cos_edge = h / std::sqrt(h * h + d * d);
    sum += n < 0 ? 0.5 * (1 - cos_edge) : (1 - std::pow(cos_edge, n + 1));
  }
  return flux / (2 * kPi) * sum * (2 * kPi / steps);
}

Scene LightOverBlackFloor(bool spot, double exponent) {
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-10, 0, -10), Vec3(0, 0, 20), Vec3(20, 0, 0));
  if (spot) {
    b.AddSpotLight("Spot", Vec3(0.3, 2, 0.2), Vec3(0, -1, 0), exponent, 1000.0);
  } else {
    b.AddPointLight("Bulb", Vec3(0.3, 2, 0.2), 1000.0);
  }
  return *std::move(b).Build();
}

double FloorFlux(const RadiositySolution& solution) {
  const SurfaceStatistics s = ComputeSurfaceStatistics(solution)[0];
  return s.mean_illuminance_lux * s.area_m2;
}

class SpotTest : public ::testing::TestWithParam<double> {};

TEST_P(SpotTest, BeamCentreAndFloorFluxMatchClosedForm) {
  const double n = GetParam();
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(LightOverBlackFloor(true, n), RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  // The floor is off-centre by (0.3, 0.2) relative to the spot: integrate the
  // closed form over the four quadrants' rectangles by symmetry-free sampling.
  // For these spots the square's far edges are > 9.7 m away, so the
  // centred-square form with w = 9.7 .. 10.3 brackets the answer.
  const double lo = FluxOnSquare(1000.0, n, 2.0, 9.7), hi = FluxOnSquare(1000.0, n, 2.0, 10.3);
  const double flux = FloorFlux(*solution);
  EXPECT_GE(flux, lo * (1 - 0.005)) << "n " << n << "\n" << summary.FullReport();
  EXPECT_LE(flux, hi * (1 + 0.005)) << "n " << n << "\n" << summary.FullReport();

  StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
      *solution,
      {{"centre", Vec3(0.3, 0, 0.2), Vec3(0, 1, 0)}, {"off", Vec3(0.8, 0, 0.2), Vec3(0, 1, 0)}},
      CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  const double centre = 1000.0 * (n + 1) / (2 * kPi) / 4.0;
  EXPECT_NEAR((*points)[0].illuminance_lux(), centre, 1e-3 * centre);
  // Off axis: I(θ) cos θ / r² with θ = atan(0.5 / 2).
  const double r2 = 0.25 + 4.0, c = 2.0 / std::sqrt(r2);
  const double off = 1000.0 * (n + 1) / (2 * kPi) * std::pow(c, n) * c / r2;
  EXPECT_NEAR((*points)[1].illuminance_lux(), off, 1e-3 * off + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Exponents, SpotTest, ::testing::Values(1.0, 10.0, 100.0, 1000.0));

TEST(Radiosity, PointLightFloorFluxAndPoints) {
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(LightOverBlackFloor(false, 0), RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const double lo = FluxOnSquare(1000.0, -1, 2.0, 9.7), hi = FluxOnSquare(1000.0, -1, 2.0, 10.3);
  const double flux = FloorFlux(*solution);
  EXPECT_GE(flux, lo * (1 - 0.005)) << summary.FullReport();
  EXPECT_LE(flux, hi * (1 + 0.005)) << summary.FullReport();
  StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
      *solution,
      {{"below", Vec3(0.3, 0, 0.2), Vec3(0, 1, 0)}, {"far", Vec3(3.3, 0, 4.2), Vec3(0, 1, 0)}},
      CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  const double i = 1000.0 / (4 * kPi);
  EXPECT_NEAR((*points)[0].illuminance_lux(), i / 4.0, 1e-3 * i / 4.0);
  const double r2 = 9.0 + 16.0 + 4.0;
  const double far = i * (2.0 / std::sqrt(r2)) / r2;
  EXPECT_NEAR((*points)[1].illuminance_lux(), far, 1e-3 * far);
}

TEST(Radiosity, SameAnswerWithOneAndTwoThreads) {
  RadiosityOptions one, two;
  one.threads = 1;
  two.threads = 2;
  StatusOr<RadiositySolution> a = SolveRadiosity(FurnaceBox(0.7, 1.0), one, nullptr);
  StatusOr<RadiositySolution> b = SolveRadiosity(FurnaceBox(0.7, 1.0), two, nullptr);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->leaf_radiosity().rows(), b->leaf_radiosity().rows());
  EXPECT_EQ((a->leaf_radiosity() - b->leaf_radiosity()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Radiosity, RejectsBadOptions) {
  RadiosityOptions options;
  options.refinement.min_element_area_m2 = -1;
  StatusOr<RadiositySolution> s = SolveRadiosity(FurnaceBox(0.5, 1.0), options, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("min_element_area_m2"), std::string::npos);
}

}  // namespace
}  // namespace radiopt

namespace radiopt {
namespace {

TEST(CalculationPoints, FreeSpacePointInAFurnaceSeesTheUniformRadiosity) {
  // Inside a closed box of uniform radiosity B the view sum is 1 from any
  // point and direction, so the illuminance is B.
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(FurnaceBox(0.5, 1.0), RadiosityOptions(), nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  StatusOr<std::vector<PointIlluminance>> points =
      ComputePointIlluminance(*solution,
                              {{"up", Vec3(0.5, 0.5, 0.5), Vec3(0, 1, 0)},
                               {"tilted", Vec3(0.3, 0.6, 0.7), Vec3(1, 1, 1).normalized()},
                               {"on floor", Vec3(0.4, 0.0, 0.3), Vec3(0, 1, 0)}},
                              CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  for (const PointIlluminance& p : *points) {
    EXPECT_NEAR(p.illuminance_lux(), 2.0, 2e-3) << p.name;
    EXPECT_EQ(Luminance(p.direct_lux), 0.0) << p.name;
  }
}

TEST(CalculationPoints, RejectsNonUnitNormalNamingThePoint) {
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(FurnaceBox(0.5, 1.0), RadiosityOptions(), nullptr);
  ASSERT_TRUE(solution.ok());
  StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
      *solution, {{"Bad", Vec3(0.5, 0.5, 0.5), Vec3(0, 2, 0)}}, CalculationPointOptions());
  ASSERT_FALSE(points.ok());
  EXPECT_NE(points.status().message().find("'Bad'"), std::string::npos);
}

}  // namespace
}  // namespace radiopt
