// A lighting design problem assembled from a scene and its goals
// (optimize/): the radiosity solution whose hierarchy the optimiser reuses,
// the lighting model over the free variables, and the weighted sum of the
// objective terms, design-goal penalties and the bound barrier that Ceres
// minimises.
//
//   StatusOr<Goals> goals = ReadGoalsFile("goals.json", scene);
//   StatusOr<std::unique_ptr<DesignProblem>> problem =
//       BuildDesignProblem(scene, *goals, DesignProblemOptions());
//   OptimizerSummary summary;
//   Optimize(**problem, (*problem)->goals.optimizer, &summary);  // optimizer.h
//
// Perceptual terms with "adaptation": "fixed" keep the eye adapted to the
// initial design (value and gradient then agree exactly); "varying" lets the
// adaptation follow the design (docs/design.md, Perception).
//
// Thread safety: a problem is used from one thread (its const members
// evaluate the model, whose memo is the only state they change).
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
#include "radiopt/optimize/optimizer.h"
#include "radiopt/reference/light_tracer.h"
#include "radiopt/solve/grids.h"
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
  [[nodiscard]] StatusOr<double> WorstViolation(const double* x) const;
  // Every goal at x in the model (surface goals, then grid goals): its
  // value as final_value, its violation and whether it holds
  // (GoalSatisfied); initial_value is left 0.
  [[nodiscard]] StatusOr<std::vector<GoalOutcome>> GoalsAt(const double* x) const;
  // The term input at x (evaluating the lighting without gradient).
  StatusOr<TermInput> InputAt(const double* x) const;
  // One progress line for an iteration of Optimize on this problem:
  // "objective 1.23  energy=0.9 ...  worst_violation 0.01  2.50 s", plus
  // "unconverged solves R+I" when the model has counted any.
  std::string ProgressLine(const IterationReport& it) const;
};

// The design at x solved afresh on a hierarchy refined for it (not the
// optimiser's model, whose hierarchy was refined for the start), and every
// goal judged on that solve: the numbers a designer's tool would show.
struct FinalDesignCheck {
  Scene design;  // The scene with x written back.
  RadiositySolution solution;
  RadiositySummary solve_summary;
  std::vector<GridResult> grids;  // goals.grids, in order; empty without grids.
  // Parallel to DesignProblem::GoalsAt (surface goals, then grid goals): the
  // value, its violation and whether it holds, on the fresh solve.
  std::vector<GoalOutcome> goals;
};

// Solves the design at x with `options` (threads also for the grids).
// Errors name the step that failed ("final solve", "final grids").
StatusOr<FinalDesignCheck> CheckFinalDesign(const DesignProblem& problem, const Eigen::VectorXd& x,
                                            const RadiosityOptions& options);

// Every goal judged on an unbiased reference of a design
// (reference/light_tracer.h), parallel to DesignProblem::GoalsAt and
// FinalDesignCheck::goals: the optimiser's numbers set beside the truth's.
// A surface goal on the mean illuminance of its surfaces takes the
// area-weighted mean of the reference's per-surface means, which is the
// goal's value exactly; a grid goal takes its true value (Ē, MF Ē or U0)
// from the reference's points, the points of problem.goals.grids in order
// from reference.points[first_grid_point] on. The standard error is
// propagated from the reference's own (surfaces and points as independent;
// for U0 to first order through Emin and Ē). Goals on radiosity or on a
// per-element aggregate (each / min / max) are not available: the
// reference tallies whole surfaces' illuminance.
struct ReferenceGoal {
  std::string label;
  bool available = false;
  std::string unavailable_reason;  // When !available.
  double value = 0.0;
  double standard_error = 0.0;
  double violation = 0.0;
  bool satisfied = false;  // GoalSatisfied(violation).
};
// InvalidArgument if the reference does not have the problem's scene's
// surfaces or the grids' points from first_grid_point on.
StatusOr<std::vector<ReferenceGoal>> GoalsOnReference(const DesignProblem& problem,
                                                      const ReferenceResult& reference,
                                                      size_t first_grid_point);

// Whether the final design deserves another optimisation on a hierarchy
// refined for it: some goal holds in the optimiser's model (`model`, the
// summary's goals) but not on the fresh solve (`fresh`, FinalDesignCheck's
// goals, in the same order). The model keeps the
// hierarchy refined for the start, and a design that moves the light far
// from there (narrow beams on coarse elements) can look better to it than it
// is; a new problem built from fresh.design resolves that light.
bool NeedsRefinementRound(const std::vector<GoalOutcome>& model,
                          const std::vector<GoalOutcome>& fresh);

// Free variable v at x in physical units: one number (lm, lm/m², 1, cos^n
// exponent), or x, y, z for a spot direction.
std::vector<double> VariableValue(const DesignSpace& space, const double* x, int v);
// The surface or light that free variable v changes.
const std::string& VariableTargetName(const DesignSpace& space, int v);

// Solves the scene, builds the model over goals.variables and the sum of
// every term with a non-zero weight. Errors name the goal that failed.
StatusOr<std::unique_ptr<DesignProblem>> BuildDesignProblem(const Scene& scene, Goals goals,
                                                            const DesignProblemOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_DESIGN_PROBLEM_H_
