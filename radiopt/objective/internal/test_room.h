// The small closed room and the model builder the objective stage's tests
// share (test-only).
//
// 4 × 2.5 × 3 m: floor, ceiling, four walls (warm-tinted, so colour
// channels differ), a desk, an emissive 0.6 m ceiling panel (300 cd/m²) and
// an 800 lm spot light (n = 8): every kind of design variable has something
// to act on.
#ifndef RADIOPT_OBJECTIVE_INTERNAL_TEST_ROOM_H_
#define RADIOPT_OBJECTIVE_INTERNAL_TEST_ROOM_H_

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <vector>

#include "radiopt/objective/lighting_model.h"
#include "radiopt/scene/scene.h"

namespace radiopt {
namespace testing_internal {

inline Scene SmallTestRoom(std::optional<double> spot_efficacy_lm_per_w = std::nullopt) {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb(0.6, 0.55, 0.5));
  const int floor = b.AddMaterial("floor", Rgb::Constant(0.3));
  const int desk = b.AddMaterial("desk", Rgb::Constant(0.4));
  const int panel = b.AddMaterial("panel", Rgb::Constant(0.2), Rgb::Constant(300.0));
  b.AddQuad("Floor", floor, Vec3(0, 0, 0), Vec3(0, 0, 3), Vec3(4, 0, 0));
  b.AddQuad("Ceiling", wall, Vec3(0, 2.5, 0), Vec3(4, 0, 0), Vec3(0, 0, 3));
  b.AddQuad("WallX0", wall, Vec3(0, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 3));
  b.AddQuad("WallX1", wall, Vec3(4, 0, 0), Vec3(0, 0, 3), Vec3(0, 2.5, 0));
  b.AddQuad("WallZ0", wall, Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 2.5, 0));
  b.AddQuad("WallZ1", wall, Vec3(0, 0, 3), Vec3(0, 2.5, 0), Vec3(4, 0, 0));
  b.AddQuad("Desk", desk, Vec3(1.5, 0.75, 1.0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  b.AddQuad("Panel", panel, Vec3(1.7, 2.45, 1.2), Vec3(0.6, 0, 0), Vec3(0, 0, 0.6));
  const int spot =
      b.AddSpotLight("Spot", Vec3(3.0, 2.4, 2.0), Vec3(-0.5, -1.0, -0.3).normalized(), 8.0, 800.0);
  b.scene().lights[spot].luminous_efficacy_lm_per_w = spot_efficacy_lm_per_w;
  return *std::move(b).Build();
}

// A lighting model on a coarsely refined `scene` whose solves are far
// tighter than any finite-difference step the tests take.
inline std::unique_ptr<LightingModel> MakeTightTestModel(const Scene& scene,
                                                         std::vector<VariableSpec> specs) {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-3;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, nullptr);
  EXPECT_TRUE(solution.ok()) << solution.status();
  StatusOr<DesignSpace> space = DesignSpace::Create(scene, std::move(specs));
  EXPECT_TRUE(space.ok()) << space.status();
  LightingModelOptions model_options;
  model_options.tolerance_relative = 1e-12;
  model_options.influence_tolerance_relative = 1e-12;
  StatusOr<std::unique_ptr<LightingModel>> model =
      LightingModel::Create(std::move(solution).value(), std::move(space).value(), model_options);
  EXPECT_TRUE(model.ok()) << model.status();
  return std::move(model).value();
}

}  // namespace testing_internal
}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_INTERNAL_TEST_ROOM_H_
