#include "radiopt/output/report_json.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "radiopt/base/file_util.h"

namespace radiopt {
namespace {

// Keys come out in schema order, not sorted.
using Json = nlohmann::ordered_json;

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Values(const std::vector<double>& v, bool as_array) {
  if (!as_array) return Number(v[0]);
  Json a = Json::array();
  for (double x : v) a.push_back(Number(x));
  return a;
}

// A report row's values: start and end in the model, and the fresh solve's
// value, which decides whether the goal is met.
template <typename Row>
void SetGoalValues(const GoalOutcome& model, const GoalOutcome& fresh, Row* row) {
  row->initial_value = model.initial_value;
  row->model_value = model.final_value;
  row->achieved = fresh.final_value;
  row->satisfied = fresh.satisfied;
  row->model_satisfied = model.satisfied;
}

}  // namespace

StatusOr<std::string> OptimizationReportToJson(const OptimizationReport& report) {
  std::vector<std::string> problems;
  Json root;
  Json variables = Json::array();
  for (size_t i = 0; i < report.variables.size(); ++i) {
    const ReportVariable& v = report.variables[i];
    const std::string where = "report variables[" + std::to_string(i) + "]";
    const bool direction = v.kind == "direction";
    if (!direction && v.kind != "emission" && v.kind != "reflectance" && v.kind != "flux" &&
        v.kind != "exponent") {
      problems.push_back(where + ": unknown kind '" + v.kind +
                         "' (emission, reflectance, flux, direction, exponent)");
      continue;
    }
    const size_t size = direction ? 3 : 1;
    if (v.initial_value.size() != size || v.final_value.size() != size) {
      problems.push_back(where + ": a " + v.kind + " needs " + std::to_string(size) +
                         " number(s) for initial and final");
      continue;
    }
    if (v.target.empty()) problems.push_back(where + ": the target has no name");
    Json row;
    row["target"] = v.target;
    row["kind"] = v.kind;
    row["initial"] = Values(v.initial_value, direction);
    row["final"] = Values(v.final_value, direction);
    variables.push_back(std::move(row));
  }
  root["variables"] = std::move(variables);

  Json terms = Json::object();
  std::set<std::string> names;
  for (const ReportTerm& t : report.terms) {
    if (t.name.empty() || !names.insert(t.name).second) {
      problems.push_back("report objective terms: term name '" + t.name + "' is empty or repeated");
      continue;
    }
    terms[t.name] = {{"initial", Number(t.initial_value)}, {"final", Number(t.final_value)}};
  }
  root["objective"] = {{"initial", Number(report.initial_objective)},
                       {"final", Number(report.final_objective)},
                       {"terms", std::move(terms)}};

  Json constraints = Json::array();
  for (size_t i = 0; i < report.constraints.size(); ++i) {
    const ReportConstraint& c = report.constraints[i];
    Json target = Json::object();
    if (c.equal) target["equal"] = Number(*c.equal);
    if (c.min) target["min"] = Number(*c.min);
    if (c.max) target["max"] = Number(*c.max);
    if (target.empty())
      problems.push_back("report constraints[" + std::to_string(i) +
                         "]: no target (equal, min or max)");
    Json row;
    row["surfaces"] = c.surfaces;
    row["quantity"] = c.quantity;
    row["aggregate"] = c.aggregate;
    row["target"] = std::move(target);
    row["initial"] = Number(c.initial_value);
    row["model"] = Number(c.model_value);
    row["achieved"] = Number(c.achieved);
    row["satisfied"] = c.satisfied;
    constraints.push_back(std::move(row));
  }
  root["constraints"] = std::move(constraints);
  if (!report.grid_goals.empty()) {
    Json grid_goals = Json::array();
    for (size_t i = 0; i < report.grid_goals.size(); ++i) {
      const ReportGridGoal& g = report.grid_goals[i];
      Json target = Json::object();
      if (g.min) target["min"] = Number(*g.min);
      if (g.max) target["max"] = Number(*g.max);
      if (target.empty() || g.grid.empty())
        problems.push_back("report grid_goals[" + std::to_string(i) + "]: no grid or no target");
      Json row;
      row["grid"] = g.grid;
      row["quantity"] = g.quantity;
      row["target"] = std::move(target);
      row["maintenance_factor"] = Number(g.maintenance_factor);
      row["initial"] = Number(g.initial_value);
      row["model"] = Number(g.model_value);
      row["achieved"] = Number(g.achieved);
      row["satisfied"] = g.satisfied;
      row["mean_lux"] = Number(g.mean_lux);
      row["min_lux"] = Number(g.min_lux);
      row["u0"] = Number(g.u0);
      grid_goals.push_back(std::move(row));
    }
    root["grid_goals"] = std::move(grid_goals);
  }
  if (report.power_density_w_per_m2)
    root["power_density_w_per_m2"] = {{"initial", Number(report.power_density_w_per_m2->first)},
                                      {"final", Number(report.power_density_w_per_m2->second)}};
  root["iterations"] = report.iterations;
  root["termination"] = report.termination;
  root["time_s"] = Number(report.time_s);
  root["evaluations"] = report.evaluations;
  root["radiosity_solves"] = report.radiosity_solves;
  root["influence_solves"] = report.influence_solves;
  root["unconverged_radiosity_solves"] = report.unconverged_radiosity_solves;
  root["unconverged_influence_solves"] = report.unconverged_influence_solves;
  if (!report.warnings.empty()) root["warnings"] = report.warnings;
  if (report.rounds > 1) root["rounds"] = report.rounds;

  if (!problems.empty()) {
    std::string message;
    for (const std::string& p : problems) message += (message.empty() ? "" : "\n") + p;
    return InvalidArgumentError(message);
  }
  return root.dump(2) + "\n";
}

StatusOr<OptimizationReport> BuildOptimizationReport(const DesignProblem& problem,
                                                     const OptimizerSummary& summary,
                                                     const FinalDesignCheck& fresh) {
  const DesignSpace& space = problem.model->space();
  const size_t goal_count = problem.constraints.size() + problem.grid_goals.size();
  if (summary.initial_x.size() != space.size() || summary.final_x.size() != space.size() ||
      summary.goals.size() != goal_count || fresh.goals.size() != goal_count ||
      fresh.grids.size() != problem.goals.grids.size() ||
      problem.goals.constraints.size() != problem.constraints.size() ||
      problem.goals.grid_goals.size() != problem.grid_goals.size())
    return InvalidArgumentError(
        "BuildOptimizationReport: the summary or the fresh solve is not of this problem");
  OptimizationReport report;
  for (size_t v = 0; v < space.variables().size(); ++v) {
    const int i = static_cast<int>(v);
    report.variables.push_back({VariableTargetName(space, i), ToString(space.variables()[v].kind),
                                VariableValue(space, summary.initial_x.data(), i),
                                VariableValue(space, summary.final_x.data(), i)});
  }
  report.initial_objective = summary.initial_objective;
  report.final_objective = summary.final_objective;
  for (const TermOutcome& t : summary.terms)
    report.terms.push_back({t.name, t.initial_value, t.final_value});
  for (size_t k = 0; k < goal_count; ++k) {
    const GoalOutcome& model = summary.goals[k];
    const GoalOutcome& truth = fresh.goals[k];
    if (!model.grid) {
      const ConstraintSpec& spec = problem.constraints[model.index]->spec();
      ReportConstraint row;
      row.surfaces = problem.goals.constraints[model.index].surface_names;
      row.quantity = ToString(spec.quantity);
      row.aggregate = ToString(spec.aggregate);
      row.equal = spec.equal;
      row.min = spec.min;
      row.max = spec.max;
      SetGoalValues(model, truth, &row);
      report.constraints.push_back(std::move(row));
    } else {
      const GridGoalSpec& spec = problem.grid_goals[model.index]->spec();
      const GridResult& grid = fresh.grids[problem.goals.grid_goals[model.index].grid];
      ReportGridGoal row;
      row.grid = spec.grid;
      row.quantity = ToString(spec.quantity);
      row.min = spec.min;
      row.max = spec.max;
      row.maintenance_factor = spec.maintenance_factor;
      SetGoalValues(model, truth, &row);
      row.mean_lux = grid.statistics.mean_lux;
      row.min_lux = grid.statistics.min_lux;
      row.u0 = grid.statistics.u0;
      report.grid_goals.push_back(std::move(row));
    }
  }
  if (problem.power_density)
    report.power_density_w_per_m2 = {
        problem.power_density->Of(space.Apply(summary.initial_x.data())),
        problem.power_density->Of(fresh.design)};
  report.iterations = summary.iterations;
  report.termination = std::string(ToString(summary.outcome)) + ": " + summary.termination;
  report.time_s = summary.time_s;
  // The model's totals, set-up included (what the optimisation cost in all).
  const LightingCounters& counters = summary.model_counters;
  report.evaluations = counters.evaluations;
  report.radiosity_solves = counters.radiosity_solves;
  report.influence_solves = counters.influence_solves;
  report.unconverged_radiosity_solves = counters.unconverged_radiosity_solves;
  report.unconverged_influence_solves = counters.unconverged_influence_solves;
  report.warnings = ReportWarnings(report);
  return report;
}

StatusOr<OptimizationReport> CombineRoundReports(const std::vector<OptimizationReport>& rounds) {
  if (rounds.empty()) return InvalidArgumentError("CombineRoundReports: no rounds");
  const OptimizationReport& first = rounds.front();
  OptimizationReport combined = rounds.back();
  if (combined.variables.size() != first.variables.size() ||
      combined.terms.size() != first.terms.size() ||
      combined.constraints.size() != first.constraints.size() ||
      combined.grid_goals.size() != first.grid_goals.size() ||
      combined.power_density_w_per_m2.has_value() != first.power_density_w_per_m2.has_value())
    return InvalidArgumentError(
        "CombineRoundReports: the rounds do not have the same variables, terms and goals");
  for (size_t v = 0; v < first.variables.size(); ++v) {
    if (combined.variables[v].target != first.variables[v].target ||
        combined.variables[v].kind != first.variables[v].kind)
      return InvalidArgumentError("CombineRoundReports: variable " + std::to_string(v) +
                                  " differs between rounds");
    combined.variables[v].initial_value = first.variables[v].initial_value;
  }
  combined.initial_objective = first.initial_objective;
  for (size_t t = 0; t < first.terms.size(); ++t) {
    if (combined.terms[t].name != first.terms[t].name)
      return InvalidArgumentError("CombineRoundReports: term '" + first.terms[t].name +
                                  "' differs between rounds");
    combined.terms[t].initial_value = first.terms[t].initial_value;
  }
  for (size_t c = 0; c < first.constraints.size(); ++c)
    combined.constraints[c].initial_value = first.constraints[c].initial_value;
  for (size_t g = 0; g < first.grid_goals.size(); ++g)
    combined.grid_goals[g].initial_value = first.grid_goals[g].initial_value;
  if (first.power_density_w_per_m2)
    combined.power_density_w_per_m2->first = first.power_density_w_per_m2->first;
  combined.iterations = combined.evaluations = combined.radiosity_solves = 0;
  combined.influence_solves = combined.unconverged_radiosity_solves = 0;
  combined.unconverged_influence_solves = 0;
  combined.time_s = 0.0;
  for (const OptimizationReport& r : rounds) {
    combined.iterations += r.iterations;
    combined.time_s += r.time_s;
    combined.evaluations += r.evaluations;
    combined.radiosity_solves += r.radiosity_solves;
    combined.influence_solves += r.influence_solves;
    combined.unconverged_radiosity_solves += r.unconverged_radiosity_solves;
    combined.unconverged_influence_solves += r.unconverged_influence_solves;
  }
  combined.rounds = static_cast<int>(rounds.size());
  return combined;
}

std::vector<std::string> ReportWarnings(const OptimizationReport& report) {
  std::vector<std::string> warnings;
  auto check = [&](const std::string& goal, double model, double fresh, bool model_met, bool met) {
    char line[400];
    if (!std::isfinite(model) || !std::isfinite(fresh)) {
      std::snprintf(line, sizeof line, "%s: no value (model %.4g, fresh solve %.4g)", goal.c_str(),
                    model, fresh);
    } else if (model_met && !met) {
      std::snprintf(line, sizeof line,
                    "%s: met in the optimiser's model (%.4g) but not on a fresh solve of the final "
                    "design (%.4g, %+.1f %%); run again from optimized.gltf to optimise on a "
                    "hierarchy refined for it",
                    goal.c_str(), model, fresh, 100.0 * (fresh - model) / std::abs(model));
    } else if (std::abs(model - fresh) > kModelFreshDisagreement * std::abs(fresh)) {
      std::snprintf(line, sizeof line,
                    "%s: the optimiser's model gives %.4g but a fresh solve of the final design "
                    "%.4g (%+.1f %%); achieved and satisfied are the fresh solve's",
                    goal.c_str(), model, fresh, 100.0 * (model - fresh) / std::abs(fresh));
    } else {
      return;
    }
    warnings.push_back(line);
  };
  for (const ReportConstraint& c : report.constraints) {
    std::string surfaces;
    for (const std::string& s : c.surfaces) surfaces += (surfaces.empty() ? "" : " + ") + s;
    check("goal " + surfaces + " " + c.quantity + " " + c.aggregate, c.model_value, c.achieved,
          c.model_satisfied, c.satisfied);
  }
  for (const ReportGridGoal& g : report.grid_goals)
    check("goal grid " + g.grid + " " + g.quantity, g.model_value, g.achieved, g.model_satisfied,
          g.satisfied);
  return warnings;
}

Status WriteReportJson(const std::string& path, const OptimizationReport& report) {
  StatusOr<std::string> text = OptimizationReportToJson(report);
  if (!text.ok()) return InvalidArgumentError(path + ": " + text.status().message());
  return WriteFileAtomically(path, *text);
}

}  // namespace radiopt
