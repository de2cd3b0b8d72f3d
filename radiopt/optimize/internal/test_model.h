// Test kit of the optimiser tests (optimize/internal/): a lighting model on a
// coarsely refined scene (fast, and accurate enough for known answers that
// are computed on the same hierarchy) and a constraint built or failed with
// a test failure.
#ifndef RADIOPT_OPTIMIZE_INTERNAL_TEST_MODEL_H_
#define RADIOPT_OPTIMIZE_INTERNAL_TEST_MODEL_H_

#include <gtest/gtest.h>

#include <memory>
#include <utility>
#include <vector>

#include "radiopt/objective/design_space.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace testing_internal {

inline RadiosityOptions CoarseRadiosityOptions() {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-3;
  options.refinement.min_element_area_m2 = 1e-2;
  return options;
}

// The model over `specs`, or null after a test failure naming the step.
inline std::unique_ptr<LightingModel> MakeCoarseTestModel(
    const Scene& scene, std::vector<VariableSpec> specs,
    const RadiosityOptions& radiosity = CoarseRadiosityOptions()) {
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, radiosity, nullptr);
  EXPECT_TRUE(solution.ok()) << solution.status();
  if (!solution.ok()) return nullptr;
  StatusOr<DesignSpace> space = DesignSpace::Create(scene, std::move(specs));
  EXPECT_TRUE(space.ok()) << space.status();
  if (!space.ok()) return nullptr;
  StatusOr<std::unique_ptr<LightingModel>> model = LightingModel::Create(
      std::move(solution).value(), std::move(space).value(), LightingModelOptions());
  EXPECT_TRUE(model.ok()) << model.status();
  if (!model.ok()) return nullptr;
  return std::move(model).value();
}

}  // namespace testing_internal
}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_INTERNAL_TEST_MODEL_H_
