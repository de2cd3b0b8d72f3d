// Minimising the design objective with Ceres' line-search BFGS (optimize/).
//
// The design vector (objective/design_space.h) lives on a product manifold:
// each scaled scalar u ∈ [0, 1] steps in a chart that is logarithmic towards
// both bounds (so no trial point leaves them), each spot direction on the
// unit sphere (ceres::SphereManifold<3>, composed at run time for any
// number of lights). ceres::GradientProblemSolver with
// line_search_direction_type = BFGS minimises SumFunction, scaled per stage
// so that its gradient in the manifold's tangent coordinates (the steps
// Ceres takes) has max norm 1 at the stage's start: its first
// steepest-descent step is O(1) in every chart.
//
// Barrier continuation (an interior-point method): a log barrier of fixed
// weight w biases the answer — a variable whose optimum is on a bound stops
// at u ≈ w/|∂f/∂u| from it and the barrier pulls interior ones towards the
// middle — while a small w from the start leaves the far-from-optimal
// first steps with an ill-scaled barrier. So when the
// objective has a bound barrier (ObjectiveTerm::IsBoundBarrier) of weight
// w_0 > barrier_final_weight, BFGS runs in stages with weights
//     w_k = max(w_0 · barrier_reduction^k, barrier_final_weight),
// each started from the previous stage's answer, with the entries the
// barrier holds off a bound moved along the central path (u ≈ w/g, so
// u ← u · w_k/w_(k−1)). The
// stages before the last stop at stage_function_tolerance; the last at the
// caller's tolerances. The caller's objective is not changed: the stages
// reweight a copy, and the summary's term values are evaluated with the
// last stage's weight (what was minimised).
//
// Restarts: Ceres' Wolfe line search, when its zoom runs out of trials,
// returns the best point it has found as a success, and a point a hair from
// the start then meets the function tolerance: Ceres reports convergence
// wherever the gradient is. So a last-stage run that converges on a step
// whose search used all its trials is started again from its answer (a
// fresh BFGS, rescaled as at a stage's start), unless that run's only step
// was the failed one (summary.restarts counts them). On the default goals
// with near occluders on, a bad direction after a penalty switched on had
// stopped the run at 0.0187 where it now goes on to 0.0054 (README "The
// optimiser's restarts").
//
// Two entry points, in the manner of ceres::Solve: one for a whole design
// problem (optimize/design_problem.h; the summary then also carries every
// goal's initial and final value and whether it is met), one for a bare
// objective over a design space (tests of the optimiser itself).
//
//   OptimizerSummary summary;
//   Status s = Optimize(*problem, problem->goals.optimizer, &summary);
//   Eigen::VectorXd x = summary.final_x;
//
// Thread safety: one optimisation per LightingModel at a time (the model's
// memo and counters are the only state an optimisation changes).
#ifndef RADIOPT_OPTIMIZE_OPTIMIZER_H_
#define RADIOPT_OPTIMIZE_OPTIMIZER_H_

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/objective/terms.h"

namespace radiopt {

struct DesignProblem;  // optimize/design_problem.h

// A design goal holds when its worst normalised violation is at most 1 % of
// its target: the one definition report.json, the progress line and the
// studio use. NaN (the lighting could not be evaluated) does not hold.
inline constexpr double kGoalSatisfiedViolation = 0.01;
inline bool GoalSatisfied(double violation) { return violation <= kGoalSatisfiedViolation; }

// What the iteration callback sees after each BFGS iteration.
struct IterationReport {
  int iteration = 0;            // Counted across barrier stages.
  int stage = 0;                // Barrier stage, from 0.
  double barrier_weight = 0.0;  // Of this stage (0 without a barrier).
  double objective = 0.0;
  std::vector<std::string> term_names;
  std::vector<double> term_values;  // Weighted.
  double gradient_max_norm = 0.0;
  double step_norm = 0.0;
  double time_s = 0.0;        // Since the start.
  const double* x = nullptr;  // The current design vector.
};

struct OptimizerOptions {
  // BFGS iterations over all stages, >= 0.
  int max_iterations = 200;
  // Wall-clock limit over all stages, > 0.
  double max_time_s = 600.0;
  // Barrier continuation (see above): the last stage's barrier weight,
  // >= 0, and the factor between stages, in (0, 1).
  double barrier_final_weight = 1e-8;
  double barrier_reduction = 0.01;
  // Relative cost change that ends a stage before the last, > 0: the
  // central path need not be followed closely.
  double stage_function_tolerance = 1e-3;
  // Ceres' convergence tolerances (see ceres::GradientProblemSolver::Options).
  // 1e-6: on the default scene 1e-8 takes 70 % more iterations for 0.2 %
  // less energy, chasing variables that barely change the lighting.
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-8;
  double parameter_tolerance = 1e-10;
  // Called after every iteration; returning false stops the solve (the
  // best point so far is returned). May be empty.
  std::function<bool(const IterationReport&)> callback;
  // Set from another thread (e.g. a Ctrl-C handler) to stop after the
  // current iteration. May be null.
  const std::atomic<bool>* cancel = nullptr;

  Status Validate() const;
};

enum class OptimizerOutcome { kConverged, kNoConvergence, kCancelled, kFailed };
const char* ToString(OptimizerOutcome outcome);

// One weighted objective term at the start and the end (both with the last
// barrier stage's weights).
struct TermOutcome {
  std::string name;
  double initial_value = 0.0;
  double final_value = 0.0;
};

// One design goal in the optimiser's model at the start and the end: the
// aggregate of a surface goal (ConstraintTerm::Achieved) or the true value
// of a grid goal (MF Ē or U0; GridGoalTerm::TrueValue).
struct GoalOutcome {
  std::string label;  // goals.json's label (or the term's name).
  bool grid = false;  // A grid goal (index into goals.grid_goals) or a surface goal.
  int index = -1;     // Into goals.constraints or goals.grid_goals.
  double initial_value = 0.0;
  double final_value = 0.0;
  double final_violation = 0.0;  // Worst normalised violation at the end.
  bool satisfied = false;        // GoalSatisfied(final_violation).
};

struct OptimizerSummary {
  OptimizerOutcome outcome = OptimizerOutcome::kFailed;
  std::string termination;  // Ceres' message.
  int iterations = -1;      // Over all stages.
  int stages = -1;          // Barrier stages run (1 without barrier continuation).
  // BFGS runs of the last stage started again from its answer, after a run
  // that converged on a line search out of trials (see above).
  int restarts = -1;
  double final_barrier_weight = 0.0;
  double initial_objective = -1.0;
  double final_objective = -1.0;
  int cost_evaluations = -1;
  int gradient_evaluations = -1;
  double time_s = -1.0;
  // The caller's start (projected onto the bounds; the search itself starts
  // at least 1 % inside them) and the best design vector found; the initial
  // values below are at initial_x.
  Eigen::VectorXd initial_x;
  Eigen::VectorXd final_x;
  std::vector<TermOutcome> terms;
  // With a DesignProblem: surface goals, then grid goals.
  std::vector<GoalOutcome> goals;
  // With a DesignProblem: the model's counters of this optimisation only,
  // and the model's totals at its end (its set-up included: report.json's).
  LightingCounters counters;
  LightingCounters model_counters;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Minimises `objective` from x0 (size space.size()); returns the best
// design vector (also summary->final_x), projected onto the bounds.
// initial_objective, final_objective and the terms are evaluated with the
// last stage's barrier weight. Scalar entries start at least 1 % of their
// range inside their bounds. `objective` is not modified.
StatusOr<Eigen::VectorXd> Optimize(const SumFunction& objective, const DesignSpace& space,
                                   const Eigen::VectorXd& x0, const OptimizerOptions& options,
                                   OptimizerSummary* summary);

// Minimises problem.objective from x0 (the design space's initial point
// when omitted) and fills `summary` (not null) with the design vectors, the
// terms and every goal's values. The problem's goals, terms and weights are
// not modified. An error when x0 does not fit or the lighting cannot be
// evaluated at the start or the end; a stopped or unconverged run is not an
// error (summary->outcome says which).
Status Optimize(const DesignProblem& problem, const OptimizerOptions& options,
                OptimizerSummary* summary);
Status Optimize(const DesignProblem& problem, const Eigen::VectorXd& x0,
                const OptimizerOptions& options, OptimizerSummary* summary);

}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_OPTIMIZER_H_
