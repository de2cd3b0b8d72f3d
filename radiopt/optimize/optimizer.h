// Minimising the design objective with Ceres' line-search BFGS (optimize/).
//
// The design vector (objective/design_space.h) lives on a product manifold:
// Euclidean for the scaled scalars, the unit sphere for each spot direction
// (ceres::SphereManifold<3> per direction, composed at run time for any
// number of lights). ceres::GradientProblemSolver with
// line_search_direction_type = BFGS minimises SumFunction; a point outside
// the bounds makes the function return false, so Ceres shortens the step and
// no variable ever leaves its bounds.
//
//   OptimizerOptions options;
//   OptimizerSummary summary;
//   StatusOr<Eigen::VectorXd> x = Optimize(&objective, model.space(), x0, options, &summary);
//
// Thread safety: one optimisation per LightingModel at a time.
#ifndef RADIOPT_OPTIMIZE_OPTIMIZER_H_
#define RADIOPT_OPTIMIZE_OPTIMIZER_H_

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "radiopt/base/status.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/objective/terms.h"

namespace radiopt {

// What the iteration callback sees after each BFGS iteration.
struct IterationReport {
  int iteration = 0;
  double objective = 0.0;
  std::vector<std::string> term_names;
  std::vector<double> term_values;  // Weighted.
  double gradient_max_norm = 0.0;
  double step_norm = 0.0;
  double time_s = 0.0;  // Since the start.
  const double* x = nullptr;  // The current design vector.
};

struct OptimizerOptions {
  // BFGS iterations, >= 0.
  int max_iterations = 200;
  // Wall-clock limit, > 0.
  double max_time_s = 600.0;
  // Ceres' convergence tolerances (see ceres::GradientProblemSolver::Options).
  double function_tolerance = 1e-8;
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

struct OptimizerSummary {
  OptimizerOutcome outcome = OptimizerOutcome::kFailed;
  std::string termination;  // Ceres' message.
  int iterations = -1;
  double initial_objective = -1.0;
  double final_objective = -1.0;
  int cost_evaluations = -1;
  int gradient_evaluations = -1;
  double time_s = -1.0;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Minimises `objective` from x0 (size space.size()); returns the best
// design vector, projected onto the bounds.
StatusOr<Eigen::VectorXd> Optimize(SumFunction* objective, const DesignSpace& space,
                                   const Eigen::VectorXd& x0, const OptimizerOptions& options,
                                   OptimizerSummary* summary);

}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_OPTIMIZER_H_
