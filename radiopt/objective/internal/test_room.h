// The small closed room and the model builder the objective and optimize
// stages' tests share (test-only).
//
// 4 × 2.5 × 3 m: floor, ceiling, four walls (warm-tinted by default, so
// colour channels differ), a desk, an emissive 0.6 m ceiling panel
// (300 cd/m² by default), optionally a point lamp, and a spot light (n = 8,
// 800 lm by default): every kind of design variable has something to act on.
#ifndef RADIOPT_OBJECTIVE_INTERNAL_TEST_ROOM_H_
#define RADIOPT_OBJECTIVE_INTERNAL_TEST_ROOM_H_

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiopt/objective/lighting_model.h"
#include "radiopt/scene/scene.h"

namespace radiopt {
namespace testing_internal {

struct TestRoomOptions {
  Rgb wall_reflectance = Rgb(0.6, 0.55, 0.5);
  // WallX0 gets a grey material of its own with this reflectance.
  std::optional<double> wall_x0_reflectance;
  double panel_luminance_cd_per_m2 = 300.0;
  // A point lamp "Lamp" at (2, 2, 1.5) with this flux (before the spot).
  std::optional<double> lamp_lm;
  double spot_lm = 800.0;
  std::optional<double> spot_efficacy_lm_per_w;
  // Each quad cut into k × k cells (2 k² triangles): a room of some hundred
  // input triangles, for the clustered hierarchy's tests.
  int quad_cells = 1;
};

// The area-weighted L2 norm of a per-leaf field, what the objectives
// integrate: the gradient tests compare derivatives in it.
inline double AreaWeightedNorm(const Eigen::VectorXd& area, const Eigen::VectorXd& v) {
  return std::sqrt((area.array() * v.array().square()).sum());
}

// A parallelogram as SceneBuilder::AddQuad's, cut into k × k cells.
inline int AddTestRoomQuad(SceneBuilder& b, const std::string& name, int material,
                           const Vec3& origin, const Vec3& u, const Vec3& v, int k) {
  if (k <= 1) return b.AddQuad(name, material, origin, u, v);
  std::vector<Triangle> triangles;
  const Vec3 du = u / k, dv = v / k;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      const Vec3 a = origin + du * static_cast<double>(i) + dv * static_cast<double>(j);
      triangles.push_back({a, a + du, a + du + dv});
      triangles.push_back({a, a + du + dv, a + dv});
    }
  }
  return b.AddSurface(name, material, std::move(triangles));
}

inline Scene TestRoom(const TestRoomOptions& o) {
  SceneBuilder b;
  const auto quad = [&](const std::string& name, int material, const Vec3& origin, const Vec3& u,
                        const Vec3& v) {
    AddTestRoomQuad(b, name, material, origin, u, v, o.quad_cells);
  };
  const int wall = b.AddMaterial("wall", o.wall_reflectance);
  const int wall_x0 = o.wall_x0_reflectance
                          ? b.AddMaterial("wall_x0", Rgb::Constant(*o.wall_x0_reflectance))
                          : wall;
  const int floor = b.AddMaterial("floor", Rgb::Constant(0.3));
  const int desk = b.AddMaterial("desk", Rgb::Constant(0.4));
  const int panel =
      b.AddMaterial("panel", Rgb::Constant(0.2), Rgb::Constant(o.panel_luminance_cd_per_m2));
  quad("Floor", floor, Vec3(0, 0, 0), Vec3(0, 0, 3), Vec3(4, 0, 0));
  quad("Ceiling", wall, Vec3(0, 2.5, 0), Vec3(4, 0, 0), Vec3(0, 0, 3));
  quad("WallX0", wall_x0, Vec3(0, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 3));
  quad("WallX1", wall, Vec3(4, 0, 0), Vec3(0, 0, 3), Vec3(0, 2.5, 0));
  quad("WallZ0", wall, Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 2.5, 0));
  quad("WallZ1", wall, Vec3(0, 0, 3), Vec3(0, 2.5, 0), Vec3(4, 0, 0));
  quad("Desk", desk, Vec3(1.5, 0.75, 1.0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  quad("Panel", panel, Vec3(1.7, 2.45, 1.2), Vec3(0.6, 0, 0), Vec3(0, 0, 0.6));
  if (o.lamp_lm) b.AddPointLight("Lamp", Vec3(2.0, 2.0, 1.5), *o.lamp_lm);
  const int spot = b.AddSpotLight("Spot", Vec3(3.0, 2.4, 2.0), Vec3(-0.5, -1.0, -0.3).normalized(),
                                  8.0, o.spot_lm);
  b.scene().lights[spot].luminous_efficacy_lm_per_w = o.spot_efficacy_lm_per_w;
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *std::move(scene);
}

inline Scene SmallTestRoom(std::optional<double> spot_efficacy_lm_per_w = std::nullopt) {
  TestRoomOptions options;
  options.spot_efficacy_lm_per_w = spot_efficacy_lm_per_w;
  return TestRoom(options);
}

// One free variable of every kind on the small room: the panel's emission,
// WallX0's reflectance, the spot's flux, aim and exponent.
inline std::vector<VariableSpec> EveryKindOfVariable(const Scene& scene) {
  return {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
          {VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.05, 0.9},
          {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0},
          {VariableKind::kDirection, scene.FindLight("Spot")},
          {VariableKind::kExponent, scene.FindLight("Spot"), 1.0, 50.0}};
}

// A lighting model on a coarsely refined `scene` whose solves are far
// tighter than any finite-difference step the tests take.
// `max_solver_iterations` below the default makes solves stop early (for
// the tests of the unconverged-solve counters).
// `refinement` (default: RefinementOptions' with bf_threshold_relative
// 1e-3) refines the hierarchy, e.g. with clustering.
inline std::unique_ptr<LightingModel> MakeTightTestModel(
    const Scene& scene, std::vector<VariableSpec> specs, int max_solver_iterations = 1000,
    int threads = 1, std::optional<RefinementOptions> refinement = std::nullopt) {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-3;
  if (refinement) options.refinement = *refinement;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, nullptr);
  EXPECT_TRUE(solution.ok()) << solution.status();
  StatusOr<DesignSpace> space = DesignSpace::Create(scene, std::move(specs));
  EXPECT_TRUE(space.ok()) << space.status();
  LightingModelOptions model_options;
  model_options.tolerance_relative = 1e-12;
  model_options.influence_tolerance_relative = 1e-12;
  model_options.max_solver_iterations = max_solver_iterations;
  model_options.threads = threads;
  StatusOr<std::unique_ptr<LightingModel>> model =
      LightingModel::Create(std::move(solution).value(), std::move(space).value(), model_options);
  EXPECT_TRUE(model.ok()) << model.status();
  return std::move(model).value();
}

}  // namespace testing_internal
}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_INTERNAL_TEST_ROOM_H_
