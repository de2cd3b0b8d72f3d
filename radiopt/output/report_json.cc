#include "radiopt/output/report_json.h"

#include <cmath>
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

  if (!problems.empty()) {
    std::string message;
    for (const std::string& p : problems) message += (message.empty() ? "" : "\n") + p;
    return InvalidArgumentError(message);
  }
  return root.dump(2) + "\n";
}

Status WriteReportJson(const std::string& path, const OptimizationReport& report) {
  StatusOr<std::string> text = OptimizationReportToJson(report);
  if (!text.ok()) return InvalidArgumentError(path + ": " + text.status().message());
  return WriteFileAtomically(path, *text);
}

}  // namespace radiopt
