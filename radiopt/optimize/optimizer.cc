#include "radiopt/optimize/optimizer.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

namespace radiopt {

namespace {

// Scalars are Euclidean, each spot direction a unit sphere: a product
// manifold composed at run time (Ceres' ProductManifold is compile-time).
class DesignManifold : public ceres::Manifold {
 public:
  explicit DesignManifold(const DesignSpace& space) {
    int ambient = 0, tangent = 0;
    for (size_t v = 0; v < space.variables().size(); ++v) {
      const bool sphere = space.variables()[v].kind == VariableKind::kDirection;
      blocks_.push_back({ambient, tangent, sphere});
      ambient += sphere ? 3 : 1;
      tangent += sphere ? 2 : 1;
    }
    ambient_ = ambient;
    tangent_ = tangent;
  }
  int AmbientSize() const override { return ambient_; }
  int TangentSize() const override { return tangent_; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    for (const Block& b : blocks_) {
      if (b.sphere) {
        if (!sphere_.Plus(x + b.ambient, delta + b.tangent, x_plus_delta + b.ambient)) return false;
      } else {
        x_plus_delta[b.ambient] = x[b.ambient] + delta[b.tangent];
      }
    }
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    // Row-major ambient × tangent, block diagonal.
    std::fill(jacobian, jacobian + ambient_ * tangent_, 0.0);
    for (const Block& b : blocks_) {
      if (b.sphere) {
        double block[6];
        if (!sphere_.PlusJacobian(x + b.ambient, block)) return false;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 2; ++c) jacobian[(b.ambient + r) * tangent_ + b.tangent + c] = block[r * 2 + c];
      } else {
        jacobian[b.ambient * tangent_ + b.tangent] = 1.0;
      }
    }
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    for (const Block& b : blocks_) {
      if (b.sphere) {
        if (!sphere_.Minus(y + b.ambient, x + b.ambient, y_minus_x + b.tangent)) return false;
      } else {
        y_minus_x[b.tangent] = y[b.ambient] - x[b.ambient];
      }
    }
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    std::fill(jacobian, jacobian + ambient_ * tangent_, 0.0);
    for (const Block& b : blocks_) {
      if (b.sphere) {
        double block[6];
        if (!sphere_.MinusJacobian(x + b.ambient, block)) return false;
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < 3; ++c) jacobian[(b.tangent + r) * ambient_ + b.ambient + c] = block[r * 3 + c];
      } else {
        jacobian[b.tangent * ambient_ + b.ambient] = 1.0;
      }
    }
    return true;
  }

 private:
  struct Block {
    int ambient, tangent;
    bool sphere;
  };
  std::vector<Block> blocks_;
  int ambient_ = 0, tangent_ = 0;
  ceres::SphereManifold<3> sphere_;
};

// Ceres owns the function it is given; the caller owns the SumFunction.
class Borrowed : public ceres::FirstOrderFunction {
 public:
  explicit Borrowed(SumFunction* f) : f_(f) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    return f_->Evaluate(x, cost, gradient);
  }
  int NumParameters() const override { return f_->NumParameters(); }

 private:
  SumFunction* f_;
};

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(SumFunction* objective, const double* x, const OptimizerOptions& options,
                   bool* cancelled)
      : objective_(objective), x_(x), options_(options), cancelled_(cancelled) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    IterationReport report;
    report.iteration = summary.iteration;
    report.objective = summary.cost;
    report.gradient_max_norm = summary.gradient_max_norm;
    report.step_norm = summary.step_norm;
    report.time_s = summary.cumulative_time_in_seconds;
    report.x = x_;
    // Re-evaluate at the accepted point so the term values belong to it (the
    // lighting state is memoised, so this costs no solve).
    double cost = 0.0;
    if (objective_->Evaluate(x_, &cost, nullptr)) {
      for (size_t t = 0; t < objective_->terms().size(); ++t) {
        report.term_names.push_back(objective_->terms()[t].term->name());
        report.term_values.push_back(objective_->last_values()[t]);
      }
    }
    bool go_on = true;
    if (options_.callback) go_on = options_.callback(report);
    if (options_.cancel && options_.cancel->load()) go_on = false;
    if (!go_on) {
      *cancelled_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  SumFunction* objective_;
  const double* x_;
  const OptimizerOptions& options_;
  bool* cancelled_;
};

}  // namespace

Status OptimizerOptions::Validate() const {
  if (max_iterations < 0) return InvalidArgumentError("OptimizerOptions.max_iterations must be >= 0");
  if (!(max_time_s > 0.0)) return InvalidArgumentError("OptimizerOptions.max_time_s must be > 0");
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) || !(parameter_tolerance >= 0.0))
    return InvalidArgumentError("OptimizerOptions tolerances must be >= 0");
  return OkStatus();
}

const char* ToString(OptimizerOutcome outcome) {
  switch (outcome) {
    case OptimizerOutcome::kConverged: return "converged";
    case OptimizerOutcome::kNoConvergence: return "no convergence";
    case OptimizerOutcome::kCancelled: return "cancelled";
    case OptimizerOutcome::kFailed: return "failed";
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
     << "initial objective     " << initial_objective << "\n"
     << "final objective       " << final_objective << "\n"
     << "cost evaluations      " << cost_evaluations << "\n"
     << "gradient evaluations  " << gradient_evaluations << "\n"
     << "time s                " << time_s << "\n";
  return os.str();
}

StatusOr<Eigen::VectorXd> Optimize(SumFunction* objective, const DesignSpace& space,
                                   const Eigen::VectorXd& x0, const OptimizerOptions& options,
                                   OptimizerSummary* summary) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  if (x0.size() != space.size() || objective->NumParameters() != space.size())
    return InvalidArgumentError("Optimize: the design vector does not match the design space");
  OptimizerSummary local;
  OptimizerSummary& s = summary ? *summary : local;
  s = OptimizerSummary();
  Eigen::VectorXd x = x0;
  space.Project(x.data());
  double initial = 0.0;
  if (!objective->Evaluate(x.data(), &initial, nullptr))
    return InvalidArgumentError("Optimize: the objective cannot be evaluated at the initial design");
  s.initial_objective = initial;

  ceres::GradientProblem problem(new Borrowed(objective), new DesignManifold(space));
  ceres::GradientProblemSolver::Options ceres_options;
  ceres_options.line_search_direction_type = ceres::BFGS;
  ceres_options.max_num_iterations = options.max_iterations;
  ceres_options.max_solver_time_in_seconds = options.max_time_s;
  ceres_options.function_tolerance = options.function_tolerance;
  ceres_options.gradient_tolerance = options.gradient_tolerance;
  ceres_options.parameter_tolerance = options.parameter_tolerance;
  ceres_options.update_state_every_iteration = true;
  ceres_options.logging_type = ceres::SILENT;
  bool cancelled = false;
  ProgressCallback callback(objective, x.data(), options, &cancelled);
  ceres_options.callbacks.push_back(&callback);

  ceres::GradientProblemSolver::Summary ceres_summary;
  ceres::Solve(ceres_options, problem, x.data(), &ceres_summary);
  space.Project(x.data());
  double final_value = 0.0;
  if (!objective->Evaluate(x.data(), &final_value, nullptr))
    return InternalError("Optimize: the objective cannot be evaluated at the final design");
  s.final_objective = final_value;
  s.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  s.termination = ceres_summary.message;
  s.cost_evaluations = ceres_summary.num_cost_evaluations;
  s.gradient_evaluations = ceres_summary.num_gradient_evaluations;
  s.time_s = ceres_summary.total_time_in_seconds;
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

}  // namespace radiopt
