// A lighting design problem assembled from a scene and its goals
// (optimize/): the radiosity solution whose hierarchy the optimiser reuses,
// the lighting model over the free variables, and the weighted sum of the
// objective terms, design-goal penalties and the bound barrier that Ceres
// minimises.
//
//   StatusOr<Goals> goals = ReadGoalsFile("goals.json", scene);
//   StatusOr<std::unique_ptr<DesignProblem>> problem =
//       BuildDesignProblem(scene, *goals, DesignProblemOptions());
//   Optimize((*problem)->objective.get(), (*problem)->model->space(), x0, ...);
//
// Perceptual terms with "adaptation": "fixed" keep the eye adapted to the
// initial design (value and gradient then agree exactly); "varying" lets the
// adaptation follow the design (docs/design.md, Perception).
//
// Thread safety: a problem is used from one thread.
#ifndef RADIOPT_OPTIMIZE_DESIGN_PROBLEM_H_
#define RADIOPT_OPTIMIZE_DESIGN_PROBLEM_H_

#include <memory>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/objective/terms.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct DesignProblemOptions {
  RadiosityOptions radiosity;
  LightingModelOptions model;
};

struct DesignProblem {
  Goals goals;
  RadiositySummary initial_solve;
  std::unique_ptr<LightingModel> model;
  std::unique_ptr<SumFunction> objective;
  // Parallel to goals.constraints.
  std::vector<std::shared_ptr<ConstraintTerm>> constraints;
  // Parallel to goals.grid_goals; the model's receivers are the points of
  // goals.grids in order, grid g's first at grid_first_receiver[g].
  std::vector<std::shared_ptr<GridGoalTerm>> grid_goals;
  std::vector<int> grid_first_receiver;
  std::shared_ptr<PowerDensityTerm> power_density;  // Null without the goal.

  // Worst normalised violation over the design goals at x (0 if all hold
  // or there are none); the evaluation's error if the lighting at x could
  // not be computed (never 0, which would read as "all goals hold").
  [[nodiscard]] StatusOr<double> WorstViolation(const double* x);
  // The term input at x (evaluating the lighting without gradient).
  StatusOr<TermInput> InputAt(const double* x);
};

// Solves the scene, builds the model over goals.variables and the sum of
// every term with a non-zero weight. Errors name the goal that failed.
StatusOr<std::unique_ptr<DesignProblem>> BuildDesignProblem(const Scene& scene, Goals goals,
                                                            const DesignProblemOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_DESIGN_PROBLEM_H_
