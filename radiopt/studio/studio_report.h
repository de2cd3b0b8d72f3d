// report.json for a studio run, and the per-iteration goal and variable
// values its events carry (studio/). The report has the schema of
// radiopt_optimize's (output/report_json.h): initial and final design,
// objective and weighted terms (both evaluated with the last barrier
// weight, as the tool does), each goal's initial and achieved value and
// whether it holds.
//
//   StatusOr<StudioReportStart> start = StudioReportStart::At(&problem, x0);
//   ... Optimize ...
//   StatusOr<OptimizationReport> r = BuildStudioReport(scene, &problem, *start, x, summary);
//
// Thread safety: uses the problem, so call from its thread.
#ifndef RADIOPT_STUDIO_STUDIO_REPORT_H_
#define RADIOPT_STUDIO_STUDIO_REPORT_H_

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/report_json.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// A goal holds when its normalised violation is below 1 % of its target
// (the same tolerance as radiopt_optimize).
inline constexpr double kStudioSatisfiedViolation = 0.01;

// What the report needs from the start of the run.
struct StudioReportStart {
  Eigen::VectorXd x0;
  std::vector<double> achieved;  // Per goal, at x0.
  static StatusOr<StudioReportStart> At(DesignProblem* problem, const Eigen::VectorXd& x0);
};

StatusOr<OptimizationReport> BuildStudioReport(const Scene& scene, DesignProblem* problem,
                                               const StudioReportStart& start,
                                               const Eigen::VectorXd& x,
                                               const OptimizerSummary& summary);

// [{"label", "constraint", "achieved", "satisfied"}] per goal at x: the
// surface goals, then the grid goals (their true value: U0 itself, not its
// smooth minimum); "constraint" is the goal's index in goals.json's
// "constraints"; achieved is null if the lighting at x cannot be evaluated.
nlohmann::json GoalProgressJson(DesignProblem* problem, const double* x);
// [{"target", "kind", "value": [...]}] per free variable at x.
nlohmann::json VariableValuesJson(const Scene& scene, const DesignSpace& space, const double* x);

}  // namespace radiopt

#endif  // RADIOPT_STUDIO_STUDIO_REPORT_H_
