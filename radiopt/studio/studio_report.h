// The per-iteration goal and variable values a studio run's events carry
// (studio/). The report itself is radiopt_optimize's, built by the same
// library calls (output/report_json.h BuildOptimizationReport).
//
//   nlohmann::json goals = GoalProgressJson(problem, x);
//
// Thread safety: evaluates the problem's model, so call from its thread.
#ifndef RADIOPT_STUDIO_STUDIO_REPORT_H_
#define RADIOPT_STUDIO_STUDIO_REPORT_H_

#include <nlohmann/json.hpp>

#include "radiopt/optimize/design_problem.h"

namespace radiopt {

// [{"label", "constraint", "achieved", "satisfied"}] per goal at x in the
// optimiser's model (DesignProblem::GoalsAt: surface goals, then grid goals
// by their true value); "constraint" is the goal's index in goals.json's
// "constraints"; achieved is null (and satisfied false) if the lighting at x
// cannot be evaluated.
nlohmann::json GoalProgressJson(const DesignProblem& problem, const double* x);
// [{"target", "kind", "value": [...]}] per free variable at x.
nlohmann::json VariableValuesJson(const DesignSpace& space, const double* x);

}  // namespace radiopt

#endif  // RADIOPT_STUDIO_STUDIO_REPORT_H_
