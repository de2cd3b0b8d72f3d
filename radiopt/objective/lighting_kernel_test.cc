// The optimiser's LightingModel and SolveRadiosity share one lighting
// kernel (solve/: SolveChannel and DirectLightQuadrature):
//   * at the initial design the model equals SolveRadiosity on the same
//     hierarchy, every leaf, to 1e-9 relative (point, spot and photometric
//     lights, emitters, calculation points);
//   * at a design far from the start (what an optimisation ends on) the
//     model, still on the hierarchy refined for the start, agrees with a
//     fresh solve of that design (what radiopt_optimize reports) within the
//     refinement's own error, measured as the fresh solve at the default
//     threshold against one 10× finer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "radiopt/objective/internal/test_room.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

// The test room with a point lamp, the spot and an asymmetric IES
// luminaire tilted off the nadir.
Scene RoomWithEveryLight() {
  testing_internal::TestRoomOptions room;
  room.lamp_lm = 600.0;
  StatusOr<PhotometricTable> table =
      ReadPhotometryFile(std::string(RADIOPT_TESTDATA_DIR) + "/photometry/RAB_3.ies");
  EXPECT_TRUE(table.ok()) << table.status();
  SceneBuilder b;
  b.scene() = testing_internal::TestRoom(room);
  b.AddPhotometricLight("Lum", Vec3(1.2, 2.3, 1.1), Vec3(0.3, -1.0, 0.2).normalized(),
                        Vec3(1, 0, 0.4), std::make_shared<const PhotometricTable>(*table), 0.1);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

std::vector<VariableSpec> EveryKindWithLuminaire(const Scene& scene) {
  const int spot = scene.FindLight("Spot");
  const int lum = scene.FindLight("Lum");
  return {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
          {VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.05, 0.9},
          {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 2000.0},
          {VariableKind::kFlux, spot, 0.0, 2000.0},
          {VariableKind::kDirection, spot},
          {VariableKind::kExponent, spot, 1.0, 50.0},
          // Within its bounds (a start on a bound would be moved inside).
          {VariableKind::kFlux, lum, 0.0, 10.0 * scene.lights[lum].rated_flux_lm},
          {VariableKind::kDirection, lum}};
}

// |a - b| <= relative |b| at every entry (plus a floor far below any
// lit value, for entries that are exactly zero in both).
void ExpectRelativelyEqual(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double relative,
                           const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  const double floor = 1e-14 * b.cwiseAbs().maxCoeff();
  int bad = 0;
  double worst = 0.0;
  for (int i = 0; i < a.size(); ++i) {
    const double error = std::abs(a[i] - b[i]);
    worst = std::max(worst, error / std::max(std::abs(b[i]), floor));
    if (error > relative * std::abs(b[i]) + floor) ++bad;
  }
  EXPECT_EQ(bad, 0) << what << ": " << bad << " of " << a.size()
                    << " entries differ, worst relative " << worst;
}

Eigen::VectorXd LuminanceOf(const Eigen::MatrixX3d& rgb) {
  return rgb * LuminanceWeights().matrix();
}

TEST(LightingKernel, ModelAtTheInitialDesignEqualsSolveRadiosityEveryLeaf) {
  const Scene scene = RoomWithEveryLight();
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-3;
  options.tolerance_relative = 1e-12;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_GT(solution->direct_light().samples(scene.FindLight("Lum")).size(), 0u);
  ASSERT_GT(solution->direct_light().samples(scene.FindLight("Lamp")).size(), 0u);
  const RadiositySolution reference = *solution;
  // Points on the desk and in free space, facing up and sideways.
  const std::vector<CalculationPoint> points = {{"desk", Vec3(2.0, 0.75, 1.5), Vec3(0, 1, 0)},
                                                {"air", Vec3(1.0, 1.2, 2.0), Vec3(1, 0, 0)},
                                                {"floor", Vec3(3.2, 0.0, 0.6), Vec3(0, 1, 0)}};
  StatusOr<std::vector<PointIlluminance>> at_points =
      ComputePointIlluminance(reference, points, CalculationPointOptions());
  ASSERT_TRUE(at_points.ok()) << at_points.status();

  StatusOr<DesignSpace> space = DesignSpace::Create(scene, EveryKindWithLuminaire(scene));
  ASSERT_TRUE(space.ok()) << space.status();
  LightingModelOptions model_options;
  model_options.tolerance_relative = 1e-12;
  StatusOr<std::unique_ptr<LightingModel>> model = LightingModel::Create(
      std::move(solution).value(), std::move(space).value(), model_options, points);
  ASSERT_TRUE(model.ok()) << model.status();
  const Eigen::VectorXd x0 = (*model)->space().InitialPoint();
  StatusOr<const LightingState*> state = (*model)->Evaluate(x0.data(), false);
  ASSERT_TRUE(state.ok()) << state.status();

  ExpectRelativelyEqual((*state)->radiosity_lm_per_m2, LuminanceOf(reference.leaf_radiosity()),
                        1e-9, "radiosity");
  ExpectRelativelyEqual((*state)->illuminance_lux, LuminanceOf(reference.leaf_irradiance()), 1e-9,
                        "illuminance");
  ExpectRelativelyEqual((*state)->radiosity_rgb_lm_per_m2.col(1), reference.leaf_radiosity().col(1),
                        1e-9, "green radiosity");
  Eigen::VectorXd point_lux(points.size());
  for (size_t i = 0; i < points.size(); ++i) point_lux[i] = (*at_points)[i].illuminance_lux();
  ExpectRelativelyEqual((*state)->receiver_illuminance_lux, point_lux, 1e-9, "calculation points");
}

// Per-surface mean illuminance (lux) of a solution.
Eigen::VectorXd SurfaceMeans(const std::vector<SurfaceStatistics>& statistics) {
  Eigen::VectorXd means(statistics.size());
  for (size_t s = 0; s < statistics.size(); ++s) means[s] = statistics[s].mean_illuminance_lux;
  return means;
}

// max over surfaces of |a - b| / b.
double WorstRelativeDifference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return ((a - b).cwiseAbs().array() / b.cwiseAbs().array()).maxCoeff();
}

TEST(LightingKernel, ModelAtAFarDesignAgreesWithAFreshSolveWithinTheRefinementError) {
  const Scene scene = RoomWithEveryLight();
  const RadiosityOptions defaults;  // radiopt_optimize's, for the model and its re-solve.
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, defaults, nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  StatusOr<DesignSpace> space = DesignSpace::Create(scene, EveryKindWithLuminaire(scene));
  ASSERT_TRUE(space.ok()) << space.status();
  StatusOr<std::unique_ptr<LightingModel>> model = LightingModel::Create(
      std::move(solution).value(), std::move(space).value(), LightingModelOptions());
  ASSERT_TRUE(model.ok()) << model.status();
  LightingModel& m = **model;

  // Every variable moved well away from its start: the panel and the lamp
  // dimmed, the wall lighter, the spot brighter, wider and turned 25° about
  // the vertical, the luminaire re-aimed.
  Eigen::VectorXd x = m.space().InitialPoint();
  const DesignSpace& ds = m.space();
  auto entry = [&](VariableKind kind, int target) {
    for (size_t v = 0; v < ds.variables().size(); ++v)
      if (ds.variables()[v].kind == kind && ds.variables()[v].target == target)
        return ds.offset(static_cast<int>(v));
    ADD_FAILURE() << "no such variable";
    return 0;
  };
  const int spot = scene.FindLight("Spot"), lum = scene.FindLight("Lum");
  x[entry(VariableKind::kEmission, scene.FindSurface("Panel"))] *= 0.5;
  x[entry(VariableKind::kReflectance, scene.FindSurface("WallX0"))] = 0.85;
  x[entry(VariableKind::kFlux, scene.FindLight("Lamp"))] *= 0.3;
  x[entry(VariableKind::kFlux, spot)] *= 1.8;
  x[entry(VariableKind::kExponent, spot)] *= 0.5;
  const double turn = 25.0 * kPi / 180.0;
  const int d_spot = entry(VariableKind::kDirection, spot);
  const Vec3 v(x[d_spot], x[d_spot + 1], x[d_spot + 2]);
  const Vec3 turned(std::cos(turn) * v.x() + std::sin(turn) * v.z(), v.y(),
                    -std::sin(turn) * v.x() + std::cos(turn) * v.z());
  for (int i = 0; i < 3; ++i) x[d_spot + i] = turned[i];
  const int d_lum = entry(VariableKind::kDirection, lum);
  const Vec3 aimed = Vec3(-0.2, -1.0, -0.3).normalized();
  for (int i = 0; i < 3; ++i) x[d_lum + i] = aimed[i];
  ASSERT_TRUE(ds.IsFeasible(x.data()));

  StatusOr<const LightingState*> state = m.Evaluate(x.data(), false);
  ASSERT_TRUE(state.ok()) << state.status();
  const Eigen::VectorXd model_means = SurfaceMeans(
      SurfaceStatisticsFromLeaves(ds.scene(), m.leaf_surface(), m.leaf_area_m2(),
                                  (*state)->illuminance_lux, (*state)->radiosity_lm_per_m2));

  const Scene final_design = ds.Apply(x.data());
  StatusOr<RadiositySolution> fresh = SolveRadiosity(final_design, defaults, nullptr);
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  RadiosityOptions finer = defaults;
  finer.refinement.bf_threshold_relative = defaults.refinement.bf_threshold_relative / 10.0;
  finer.refinement.light_threshold_relative = defaults.refinement.light_threshold_relative / 10.0;
  StatusOr<RadiositySolution> fine = SolveRadiosity(final_design, finer, nullptr);
  ASSERT_TRUE(fine.ok()) << fine.status();
  const Eigen::VectorXd fresh_means = SurfaceMeans(ComputeSurfaceStatistics(*fresh));
  const Eigen::VectorXd fine_means = SurfaceMeans(ComputeSurfaceStatistics(*fine));

  const double refinement_error = WorstRelativeDifference(fresh_means, fine_means);
  const double model_difference = WorstRelativeDifference(model_means, fresh_means);
  std::printf(
      "far design, worst surface mean illuminance: model vs fresh solve %.3g, "
      "fresh solve vs 10x finer %.3g, model vs 10x finer %.3g\n",
      model_difference, refinement_error, WorstRelativeDifference(model_means, fine_means));
  EXPECT_GT(refinement_error, 0.0);
  EXPECT_LE(model_difference, refinement_error);
}

}  // namespace
}  // namespace radiopt
