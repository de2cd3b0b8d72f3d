#include "radiopt/studio/studio_report.h"

#include <cstdlib>

#include <string>

namespace radiopt {
namespace {

std::vector<double> VariableValue(const DesignSpace& space, const double* x, int v) {
  if (space.variables()[v].kind == VariableKind::kDirection) {
    const Vec3 d = space.Direction(x, v);
    return {d.x(), d.y(), d.z()};
  }
  return {space.Physical(x, v)};
}

std::string TargetName(const Scene& scene, const VariableSpec& spec) {
  const bool surface =
      spec.kind == VariableKind::kEmission || spec.kind == VariableKind::kReflectance;
  return surface ? scene.surfaces[spec.target].name : scene.lights[spec.target].name;
}

}  // namespace

StatusOr<StudioReportStart> StudioReportStart::At(DesignProblem* problem,
                                                  const Eigen::VectorXd& x0) {
  StudioReportStart start;
  start.x0 = x0;
  RADIOPT_ASSIGN_OR_RETURN(TermInput input, problem->InputAt(x0.data()));
  for (const auto& c : problem->constraints) start.achieved.push_back(c->Achieved(input));
  return start;
}

StatusOr<OptimizationReport> BuildStudioReport(const Scene& scene, DesignProblem* problem,
                                               const StudioReportStart& start,
                                               const Eigen::VectorXd& x,
                                               const OptimizerSummary& summary) {
  const DesignSpace& space = problem->model->space();
  OptimizationReport report;
  if (!problem->objective->Evaluate(start.x0.data(), &report.initial_objective, nullptr))
    return InternalError("the objective cannot be evaluated at the initial design");
  const std::vector<double> initial_terms = problem->objective->last_values();
  if (!problem->objective->Evaluate(x.data(), &report.final_objective, nullptr))
    return InternalError("the objective cannot be evaluated at the final design");
  const std::vector<double> final_terms = problem->objective->last_values();
  for (size_t v = 0; v < space.variables().size(); ++v)
    report.variables.push_back({TargetName(scene, space.variables()[v]),
                                ToString(space.variables()[v].kind),
                                VariableValue(space, start.x0.data(), static_cast<int>(v)),
                                VariableValue(space, x.data(), static_cast<int>(v))});
  for (size_t t = 0; t < problem->objective->terms().size(); ++t)
    report.terms.push_back(
        {problem->objective->terms()[t].term->name(), initial_terms[t], final_terms[t]});
  RADIOPT_ASSIGN_OR_RETURN(TermInput input, problem->InputAt(x.data()));
  for (size_t c = 0; c < problem->constraints.size(); ++c) {
    const ConstraintSpec& spec = problem->constraints[c]->spec();
    ReportConstraint row;
    row.surfaces = problem->goals.constraints[c].surface_names;
    row.quantity = ToString(spec.quantity);
    row.aggregate = ToString(spec.aggregate);
    row.equal = spec.equal;
    row.min = spec.min;
    row.max = spec.max;
    row.initial_value = start.achieved[c];
    row.achieved = problem->constraints[c]->Achieved(input);
    row.satisfied = problem->constraints[c]->Violation(input) <= kStudioSatisfiedViolation;
    report.constraints.push_back(row);
  }
  const LightingCounters& counters = problem->model->counters();
  report.iterations = summary.iterations;
  report.termination = std::string(ToString(summary.outcome)) + ": " + summary.termination;
  report.time_s = summary.time_s;
  report.evaluations = counters.evaluations;
  report.radiosity_solves = counters.radiosity_solves;
  report.influence_solves = counters.influence_solves;
  report.unconverged_radiosity_solves = counters.unconverged_radiosity_solves;
  report.unconverged_influence_solves = counters.unconverged_influence_solves;
  return report;
}

namespace {

// The index N of "goals.json: constraints[N]" (the goal's place in the
// file the page edits), or -1.
int ConstraintIndexOf(const std::string& source) {
  const std::string key = "constraints[";
  const size_t at = source.rfind(key);
  if (at == std::string::npos) return -1;
  return std::atoi(source.c_str() + at + key.size());
}

}  // namespace

nlohmann::json GoalProgressJson(DesignProblem* problem, const double* x) {
  nlohmann::json goals = nlohmann::json::array();
  StatusOr<TermInput> input = problem->InputAt(x);
  auto add = [&](const std::string& label, const std::string& source, auto achieved,
                 auto violation) {
    nlohmann::json row = {{"label", label}, {"constraint", ConstraintIndexOf(source)}};
    if (input.ok()) {
      row["achieved"] = achieved(*input);
      row["satisfied"] = violation(*input) <= kStudioSatisfiedViolation;
    } else {
      row["achieved"] = nullptr;
      row["satisfied"] = false;
    }
    goals.push_back(row);
  };
  for (size_t c = 0; c < problem->constraints.size(); ++c) {
    const std::shared_ptr<ConstraintTerm>& term = problem->constraints[c];
    add(problem->goals.constraints[c].label, problem->goals.constraints[c].source,
        [&](const TermInput& in) { return term->Achieved(in); },
        [&](const TermInput& in) { return term->Violation(in); });
  }
  // Grid goals report the true value (true U0, not its smooth minimum).
  for (size_t g = 0; g < problem->grid_goals.size(); ++g) {
    const std::shared_ptr<GridGoalTerm>& term = problem->grid_goals[g];
    add(problem->goals.grid_goals[g].label, problem->goals.grid_goals[g].source,
        [&](const TermInput& in) { return term->TrueValue(in); },
        [&](const TermInput& in) { return term->ViolationOf(term->TrueValue(in)); });
  }
  return goals;
}

nlohmann::json VariableValuesJson(const Scene& scene, const DesignSpace& space, const double* x) {
  nlohmann::json values = nlohmann::json::array();
  for (size_t v = 0; v < space.variables().size(); ++v)
    values.push_back({{"target", TargetName(scene, space.variables()[v])},
                      {"kind", ToString(space.variables()[v].kind)},
                      {"value", VariableValue(space, x, static_cast<int>(v))}});
  return values;
}

}  // namespace radiopt
