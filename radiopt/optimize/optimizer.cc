#include "radiopt/optimize/optimizer.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/internal/design_manifold.h"

namespace radiopt {

using optimize_internal::DesignManifold;
using optimize_internal::TangentGradientMaxNorm;

namespace {

// Where an entry that starts on (or within this of) a bound starts instead,
// as a fraction of its range: an interior-point method starts inside, and in
// the chart an entry very close to its bound would barely move at first.
constexpr double kInteriorStart = 1e-2;

// Ceres owns the function it is given; the caller owns the SumFunction.
// The cost is scaled per stage (set_scale) so that the stage's first,
// steepest-descent step — Ceres takes a unit step along −gradient in
// tangent coordinates — moves no entry by more than about 1 in the chart:
// with a penalty weight of 100 the unscaled step was 16 and ran a variable
// into its bound, where the chart is flat and the strong Wolfe conditions
// hold trivially. The relative tolerances are unaffected and the gradient
// tolerance is scaled with it (with a penalty weight of 1e8 an unscaled
// tolerance stopped BFGS as soon as the penalty's gradient had vanished).
class ScaledObjective : public ceres::FirstOrderFunction {
 public:
  explicit ScaledObjective(SumFunction* f) : f_(f) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    if (!f_->Evaluate(x, cost, gradient)) return false;
    *cost *= scale_;
    if (gradient != nullptr) {
      for (int j = 0; j < f_->NumParameters(); ++j) gradient[j] *= scale_;
    }
    return true;
  }
  int NumParameters() const override { return f_->NumParameters(); }
  void set_scale(double scale) { scale_ = scale; }

 private:
  SumFunction* f_;
  double scale_ = 1.0;
};

class StageCallback : public ceres::IterationCallback {
 public:
  StageCallback(SumFunction* objective, const double* x, const OptimizerOptions& options,
                bool* cancelled)
      : objective_(objective), x_(x), options_(options), cancelled_(cancelled) {}

  // Where the stage about to run sits in the whole solve.
  // `resumes`: the run starts at the previous run's last point (a later
  // stage, or a restart).
  void BeginStage(int stage, int first_iteration, double time_offset_s, double barrier_weight,
                  bool resumes) {
    stage_ = stage;
    resumes_ = resumes;
    first_iteration_ = first_iteration;
    time_offset_s_ = time_offset_s;
    barrier_weight_ = barrier_weight;
  }

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    // A later run's iteration 0 is the previous run's last point.
    if (resumes_ && summary.iteration == 0) return ceres::SOLVER_CONTINUE;
    const bool go_on =
        Report(first_iteration_ + summary.iteration, summary.gradient_max_norm, summary.step_norm,
               time_offset_s_ + summary.cumulative_time_in_seconds);
    return go_on ? ceres::SOLVER_CONTINUE : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }

  // Ceres does not call back for the iteration that meets a tolerance; the
  // caller reports it here (a no-op when it was reported).
  void ReportStageEnd(int iteration, double time_s) {
    if (iteration > last_reported_) Report(iteration, 0.0, 0.0, time_s);
  }

 private:
  // Builds the report at x_ (the accepted point) and asks the caller's
  // callback whether to go on; false also marks the run cancelled.
  bool Report(int iteration, double gradient_max_norm, double step_norm, double time_s) {
    last_reported_ = iteration;
    IterationReport report;
    report.iteration = iteration;
    report.stage = stage_;
    report.barrier_weight = barrier_weight_;
    report.gradient_max_norm = gradient_max_norm;
    report.step_norm = step_norm;
    report.time_s = time_s;
    report.x = x_;
    // Evaluated here, in the caller's units (Ceres sees a scaled cost), so
    // the term values belong to this point; the lighting state is memoised,
    // so this costs no solve.
    double cost = 0.0;
    if (objective_->Evaluate(x_, &cost, nullptr)) {
      report.objective = cost;
      for (size_t t = 0; t < objective_->terms().size(); ++t) {
        report.term_names.push_back(objective_->terms()[t].term->name());
        report.term_values.push_back(objective_->last_values()[t]);
      }
    }
    bool go_on = true;
    if (options_.callback) go_on = options_.callback(report);
    if (options_.cancel && options_.cancel->load()) go_on = false;
    if (!go_on) *cancelled_ = true;
    return go_on;
  }

 private:
  SumFunction* objective_;
  const double* x_;
  const OptimizerOptions& options_;
  bool* cancelled_;
  int stage_ = 0;
  bool resumes_ = false;
  int first_iteration_ = 0;
  int last_reported_ = -1;
  double time_offset_s_ = 0.0;
  double barrier_weight_ = 0.0;
};

// Moves x along the central path when the barrier weight drops from w_old
// to w_new. An entry held off its bound by the barrier (objective gradient
// g pushing into the bound, barrier balancing it: w/u ≈ g) sits at
// u ≈ w/g, so its new place is u·w_new/w_old; left where it was, it is far
// from the new stage's central path and that stage's first steepest-descent
// steps (BFGS restarts with each stage) are spent walking it there. Entries
// the barrier does not hold stay where they are.
void FollowCentralPath(SumFunction* objective, const DesignSpace& space, double w_old, double w_new,
                       double* x) {
  std::vector<double> gradient(space.size(), 0.0);
  double cost = 0.0;
  if (!objective->Evaluate(x, &cost, gradient.data())) return;
  const double ratio = w_new / w_old;
  for (int j = 0; j < space.size(); ++j) {
    if (space.variables()[space.variable_of_entry(j)].kind == VariableKind::kDirection) continue;
    const double u = x[j];
    // The objective's own gradient: the total minus the barrier's.
    const double g = gradient[j] - w_old * (-1.0 / u + 1.0 / (1.0 - u));
    if (g > 0.0 && w_old / u >= 0.5 * g && u < 0.5) {
      x[j] = u * ratio;
    } else if (g < 0.0 && w_old / (1.0 - u) >= -0.5 * g && u > 0.5) {
      x[j] = 1.0 - (1.0 - u) * ratio;
    }
  }
}

// The barrier weights of the stages (see optimizer.h): {w} when w is
// already at or below the final weight.
std::vector<double> BarrierSchedule(double initial_weight, const OptimizerOptions& options) {
  std::vector<double> weights = {initial_weight};
  // The relative slack keeps rounding (1e-4 · 0.1⁴ > 1e-8) from adding a
  // stage or missing the final weight.
  while (weights.back() > options.barrier_final_weight * (1.0 + 1e-9)) {
    const double next = weights.back() * options.barrier_reduction;
    weights.push_back(
        next > options.barrier_final_weight * (1.0 + 1e-9) ? next : options.barrier_final_weight);
  }
  return weights;
}

// Trials per line search (Ceres' max_num_line_search_step_size_iterations).
constexpr int kLineSearchTrials = 6;

// Whether a Ceres run that reports convergence stopped on a step whose line
// search used all its trials (optimizer.h, "Restarts"). Ceres 2.1's Wolfe
// search, when its zoom runs out of trials, returns the best point it found
// that meets the Armijo condition as a success; when that point is a hair
// from the start, the relative cost change (or the step) falls below its
// tolerance and Ceres reports convergence wherever the gradient is. It
// follows a bad BFGS direction: after a step that switched a penalty on,
// whose gradient jumped from 0 in entries the step had not moved, the
// update sent the default goals' next direction ~1 000 times too far along
// one spot's flux into the desk goal's wall, and the zoom's cubic kept to
// the bracket's low end. A search may also succeed on its last trial;
// restarting then costs one steepest-descent iteration.
bool StoppedOnAnExhaustedSearch(const ceres::GradientProblemSolver::Summary& summary) {
  if (summary.termination_type != ceres::CONVERGENCE) return false;
  // iterations[0] is the start; a run whose only step exhausted its search
  // is a restart that could not move (a steepest-descent step that finds no
  // better point): restarting again would not help.
  if (summary.iterations.size() < 3) return false;
  return summary.iterations.back().line_search_iterations >= kLineSearchTrials;
}

}  // namespace

Status OptimizerOptions::Validate() const {
  OptionCheck check("OptimizerOptions");
  check.AtLeast("max_iterations", max_iterations, 0);
  check.Greater("max_time_s", max_time_s, 0);
  check.AtLeast("function_tolerance", function_tolerance, 0);
  check.AtLeast("gradient_tolerance", gradient_tolerance, 0);
  check.AtLeast("parameter_tolerance", parameter_tolerance, 0);
  check.AtLeast("barrier_final_weight", barrier_final_weight, 0);
  check.InOpenRange("barrier_reduction", barrier_reduction, 0, 1);
  check.Greater("stage_function_tolerance", stage_function_tolerance, 0);
  return check.ToStatus();
}

const char* ToString(OptimizerOutcome outcome) {
  switch (outcome) {
    case OptimizerOutcome::kConverged:
      return "converged";
    case OptimizerOutcome::kNoConvergence:
      return "no convergence";
    case OptimizerOutcome::kCancelled:
      return "cancelled";
    case OptimizerOutcome::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string OptimizerSummary::BriefReport() const {
  std::ostringstream os;
  os << ToString(outcome) << ": objective " << initial_objective << " -> " << final_objective
     << " in " << iterations << " iterations, " << time_s << " s (" << termination << ")";
  return os.str();
}

std::string OptimizerSummary::FullReport() const {
  std::ostringstream os;
  os << "outcome               " << ToString(outcome) << "\n"
     << "termination           " << termination << "\n"
     << "iterations            " << iterations << "\n"
     << "barrier stages        " << stages << " (final weight " << final_barrier_weight << ")\n"
     << "restarts              " << restarts << "\n"
     << "initial objective     " << initial_objective << "\n"
     << "final objective       " << final_objective << "\n"
     << "cost evaluations      " << cost_evaluations << "\n"
     << "gradient evaluations  " << gradient_evaluations << "\n"
     << "time s                " << time_s << "\n";
  return os.str();
}

StatusOr<Eigen::VectorXd> Optimize(const SumFunction& caller_objective, const DesignSpace& space,
                                   const Eigen::VectorXd& x0, const OptimizerOptions& options,
                                   OptimizerSummary* summary) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  // The stages reweight the barrier of a copy: the caller's objective stays
  // as it was given.
  SumFunction objective_copy = caller_objective;
  SumFunction* objective = &objective_copy;
  if (x0.size() != space.size() || objective->NumParameters() != space.size())
    return InvalidArgumentError("Optimize: the design vector does not match the design space");
  OptimizerSummary local;
  OptimizerSummary& s = summary ? *summary : local;
  s = OptimizerSummary();
  Eigen::VectorXd x = x0;
  space.Project(x.data());
  const Eigen::VectorXd x_start = x;  // The caller's design, for the summary.
  // An interior-point method starts strictly inside, and in the chart an
  // entry exactly on a bound could never move.
  for (int j = 0; j < space.size(); ++j) {
    if (space.variables()[space.variable_of_entry(j)].kind != VariableKind::kDirection)
      x[j] = std::clamp(x[j], kInteriorStart, 1.0 - kInteriorStart);
  }
  const Eigen::VectorXd x0_interior = x;
  double initial = 0.0;
  if (!objective->Evaluate(x.data(), &initial, nullptr))
    return InvalidArgumentError(
        "Optimize: the objective cannot be evaluated at the initial design");

  // Barrier continuation: the stages' weights, and the barrier's index.
  int barrier = -1;
  for (size_t t = 0; t < objective->terms().size(); ++t) {
    if (objective->terms()[t].term->IsBoundBarrier()) barrier = static_cast<int>(t);
  }
  const std::vector<double> schedule =
      barrier >= 0 ? BarrierSchedule(objective->terms()[barrier].weight, options)
                   : std::vector<double>{0.0};

  auto* scaled = new ScaledObjective(objective);  // Owned by `problem`.
  auto* manifold = new DesignManifold(space);     // Owned by `problem`.
  ceres::GradientProblem problem(scaled, manifold);
  bool cancelled = false;
  StageCallback callback(objective, x.data(), options, &cancelled);
  int iterations = 0;
  double time_s = 0.0;
  s.cost_evaluations = 0;
  s.gradient_evaluations = 0;
  s.stages = 0;
  s.restarts = 0;
  ceres::GradientProblemSolver::Summary ceres_summary;
  for (size_t stage = 0; stage < schedule.size(); ++stage) {
    const bool last = stage + 1 == schedule.size();
    if (barrier >= 0 && stage > 0)
      FollowCentralPath(objective, space, schedule[stage - 1], schedule[stage], x.data());
    if (barrier >= 0) objective->set_weight(barrier, schedule[stage]);
    // One BFGS run, or more when the last stage is restarted (see
    // StoppedOnAnExhaustedSearch).
    for (bool restart = false;; restart = true) {
      const double scale = 1.0 / TangentGradientMaxNorm(objective, *manifold, x.data());
      scaled->set_scale(scale);
      ceres::GradientProblemSolver::Options ceres_options;
      ceres_options.line_search_direction_type = ceres::BFGS;
      ceres_options.max_num_iterations = options.max_iterations - iterations;
      ceres_options.max_solver_time_in_seconds = std::max(options.max_time_s - time_s, 1e-3);
      ceres_options.function_tolerance =
          last ? options.function_tolerance : options.stage_function_tolerance;
      // Absolute in the caller's units, whatever the stage's scale.
      ceres_options.gradient_tolerance = options.gradient_tolerance * scale;
      ceres_options.parameter_tolerance = options.parameter_tolerance;
      ceres_options.update_state_every_iteration = true;
      // A Wolfe zoom that has not succeeded in 6 trials rarely does in 20 (on
      // the default scene: 99 instead of 152 evaluations, same answer); Ceres
      // then goes on from the best point the search found.
      ceres_options.max_num_line_search_step_size_iterations = kLineSearchTrials;
      // At most doubling the step while bracketing keeps a search from leaping
      // into the chart's flat tails (10, Ceres' default, stalled the energy/goal
      // trade-off test at the bound and took 50 iterations on the default scene).
      ceres_options.max_line_search_step_expansion = 2.0;
      // GLOG_v=3 shows Ceres' own per-iteration and line-search log.
      ceres_options.logging_type = VLOG_IS_ON(3) ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
      ceres_options.callbacks.push_back(&callback);
      callback.BeginStage(static_cast<int>(stage), iterations, time_s,
                          barrier >= 0 ? schedule[stage] : 0.0, stage > 0 || restart);

      ceres_summary = ceres::GradientProblemSolver::Summary();
      ceres::Solve(ceres_options, problem, x.data(), &ceres_summary);
      // Ceres' point is feasible (the chart and the spheres keep it so);
      // projecting it anyway renormalised its directions by rounding, and the
      // model, memoised on the exact x, then evaluated the stage's last point
      // twice more (the report's cost and the next stage's gradient).
      if (!space.IsFeasible(x.data())) space.Project(x.data());
      iterations += std::max(static_cast<int>(ceres_summary.iterations.size()) - 1, 0);
      time_s += ceres_summary.total_time_in_seconds;
      s.cost_evaluations += ceres_summary.num_cost_evaluations;
      s.gradient_evaluations += ceres_summary.num_gradient_evaluations;
      s.stages = static_cast<int>(stage) + 1;
      if (!cancelled) callback.ReportStageEnd(iterations, time_s);
      s.final_barrier_weight = barrier >= 0 ? schedule[stage] : 0.0;
      VLOG(1) << "barrier stage " << stage << (restart ? " (restarted)" : "") << " weight "
              << schedule[stage] << ": " << ceres_summary.iterations.size() - 1
              << " iterations, cost " << ceres_summary.initial_cost << " -> "
              << ceres_summary.final_cost << ", " << ceres_summary.total_time_in_seconds
              << " s: " << ceres_summary.message;
      // Before the last stage the next stage is the restart.
      if (!last || cancelled || iterations >= options.max_iterations ||
          time_s >= options.max_time_s || !StoppedOnAnExhaustedSearch(ceres_summary))
        break;
      ++s.restarts;
    }
    // A stage that fails (a line search without a valid step) leaves x where
    // it was; the next, weaker barrier often moves on from there.
    if (cancelled || iterations >= options.max_iterations || time_s >= options.max_time_s) break;
  }
  // Both ends with the weights of the last stage: what was minimised.
  double final_value = 0.0;
  if (!objective->Evaluate(x_start.data(), &initial, nullptr))
    return InternalError("Optimize: the objective cannot be evaluated at the initial design");
  const std::vector<double> initial_terms = objective->last_values();
  if (!objective->Evaluate(x.data(), &final_value, nullptr))
    return InternalError("Optimize: the objective cannot be evaluated at the final design");
  for (size_t t = 0; t < objective->terms().size(); ++t)
    s.terms.push_back(
        {objective->terms()[t].term->name(), initial_terms[t], objective->last_values()[t]});
  s.initial_x = x_start;
  s.final_x = x;
  s.initial_objective = initial;
  s.final_objective = final_value;
  s.iterations = iterations;
  s.termination = ceres_summary.message;
  if (s.stages > 1) s.termination += " (barrier stage " + std::to_string(s.stages) + ")";
  if (s.restarts > 0)
    s.termination +=
        " (after " + std::to_string(s.restarts) + (s.restarts == 1 ? " restart)" : " restarts)");
  s.time_s = time_s;
  if (cancelled) {
    s.outcome = OptimizerOutcome::kCancelled;
  } else if (ceres_summary.termination_type == ceres::CONVERGENCE) {
    s.outcome = OptimizerOutcome::kConverged;
  } else if (ceres_summary.termination_type == ceres::NO_CONVERGENCE) {
    s.outcome = OptimizerOutcome::kNoConvergence;
  } else {
    s.outcome = ceres_summary.termination_type == ceres::USER_SUCCESS ? OptimizerOutcome::kConverged
                                                                      : OptimizerOutcome::kFailed;
  }
  return x;
}

namespace {

LightingCounters CountersSince(const LightingCounters& now, const LightingCounters& then) {
  LightingCounters d;
  d.evaluations = now.evaluations - then.evaluations;
  d.cost_only_evaluations = now.cost_only_evaluations - then.cost_only_evaluations;
  d.radiosity_solves = now.radiosity_solves - then.radiosity_solves;
  d.influence_solves = now.influence_solves - then.influence_solves;
  d.setup_radiosity_solves = now.setup_radiosity_solves - then.setup_radiosity_solves;
  d.setup_influence_solves = now.setup_influence_solves - then.setup_influence_solves;
  d.unconverged_radiosity_solves =
      now.unconverged_radiosity_solves - then.unconverged_radiosity_solves;
  d.unconverged_influence_solves =
      now.unconverged_influence_solves - then.unconverged_influence_solves;
  return d;
}

}  // namespace

Status Optimize(const DesignProblem& problem, const OptimizerOptions& options,
                OptimizerSummary* summary) {
  return Optimize(problem, problem.model->space().InitialPoint(), options, summary);
}

Status Optimize(const DesignProblem& problem, const Eigen::VectorXd& x0,
                const OptimizerOptions& options, OptimizerSummary* summary) {
  if (summary == nullptr) return InvalidArgumentError("Optimize: summary must not be null");
  *summary = OptimizerSummary();
  const LightingCounters before = problem.model->counters();
  RADIOPT_ASSIGN_OR_RETURN(
      const Eigen::VectorXd x,
      Optimize(*problem.objective, problem.model->space(), x0, options, summary));
  // Goals at both ends, in the model (the fresh re-solve of the final design
  // is the caller's: output/report_json.h CheckFinalDesign).
  StatusOr<std::vector<GoalOutcome>> initial = problem.GoalsAt(summary->initial_x.data());
  if (!initial.ok())
    return Status(initial.status().code(),
                  "Optimize: goals at the initial design: " + initial.status().message());
  StatusOr<std::vector<GoalOutcome>> final_goals = problem.GoalsAt(x.data());
  if (!final_goals.ok())
    return Status(final_goals.status().code(),
                  "Optimize: goals at the final design: " + final_goals.status().message());
  summary->goals = std::move(final_goals).value();
  for (size_t g = 0; g < summary->goals.size(); ++g)
    summary->goals[g].initial_value = (*initial)[g].final_value;
  summary->counters = CountersSince(problem.model->counters(), before);
  summary->model_counters = problem.model->counters();
  return OkStatus();
}

}  // namespace radiopt