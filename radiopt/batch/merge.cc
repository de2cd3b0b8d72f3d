#include "radiopt/batch/merge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/batch/task_run.h"

namespace radiopt {
namespace {

using json = nlohmann::ordered_json;

// The file's JSON; null when it is missing or not JSON (a task not run yet).
json ReadJsonOrNull(const std::string& path) {
  StatusOr<json> doc = ReadJsonFile<json>(path);
  return doc.ok() ? std::move(doc).value() : json();
}

double Number(const json& j, double otherwise = NAN) {
  return j.is_number() ? j.get<double>() : otherwise;
}

// Relative shortfall of one report.json constraint against its target.
double GoalViolation(const json& constraint) {
  const double achieved = Number(constraint.value("achieved", json()));
  const json target = constraint.value("target", json::object());
  auto relative = [](double gap, double to) { return gap / std::max(std::abs(to), 1e-12); };
  double violation = 0.0;
  if (target.contains("equal")) {
    const double equal = Number(target["equal"]);
    violation = relative(std::abs(achieved - equal), equal);
  }
  if (target.contains("min")) {
    const double lo = Number(target["min"]);
    violation = std::max(violation, relative(std::max(0.0, lo - achieved), lo));
  }
  if (target.contains("max")) {
    const double hi = Number(target["max"]);
    violation = std::max(violation, relative(std::max(0.0, achieved - hi), hi));
  }
  return std::isfinite(achieved) ? violation : NAN;
}

// The weight of term `name` in a task's goals.json ("impression clear" is
// objective.clear), or 0.
double TermWeight(const json& goals, const std::string& name) {
  std::string key = name;
  if (key.rfind("impression ", 0) == 0) key = key.substr(11);
  const json objective = goals.value("objective", json::object());
  return objective.is_object() ? Number(objective.value(key, json()), 0.0) : 0.0;
}

std::string CsvField(const json& value) {
  if (value.is_null()) return "";
  std::string text = value.is_string() ? value.get<std::string>() : value.dump();
  if (text.find_first_of(",\"\n") != std::string::npos) {
    std::string quoted = "\"";
    for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  return text;
}

// Per photometry selector, how each product did (see the header).
json ProductSummary(const std::vector<BatchTask>& tasks, const json& rows) {
  std::vector<std::string> selectors;
  for (const BatchTask& task : tasks)
    for (const auto& [selector, file] : task.products)
      if (std::find(selectors.begin(), selectors.end(), selector) == selectors.end())
        selectors.push_back(selector);
  json out = json::array();
  for (const std::string& selector : selectors) {
    std::vector<std::string> files;
    std::map<std::string, json> by_file;
    for (size_t t = 0; t < tasks.size(); ++t) {
      for (const auto& [s, file] : tasks[t].products) {
        if (s != selector) continue;
        if (!by_file.count(file)) {
          files.push_back(file);
          by_file[file] = {{"file", file},
                           {"tasks", 0},
                           {"done", 0},
                           {"goals_met", 0},
                           {"best_index", json()},
                           {"best_objective", json()},
                           {"lowest_index", json()},
                           {"lowest_objective", json()}};
        }
        json& entry = by_file[file];
        entry["tasks"] = entry["tasks"].get<int>() + 1;
        const json& row = rows[t];
        if (row.value("status", "") != "done") continue;
        entry["done"] = entry["done"].get<int>() + 1;
        if (!row["objective"].is_number()) continue;
        const double value = row["objective"].get<double>();
        if (entry["lowest_objective"].is_null() ||
            value < entry["lowest_objective"].get<double>()) {
          entry["lowest_objective"] = value;
          entry["lowest_index"] = row["index"];
        }
        if (!row.value("goals_met", false)) continue;
        entry["goals_met"] = entry["goals_met"].get<int>() + 1;
        const double objective = row["objective"].get<double>();
        if (entry["best_objective"].is_null() ||
            objective < entry["best_objective"].get<double>()) {
          entry["best_objective"] = objective;
          entry["best_index"] = row["index"];
        }
      }
    }
    json list = json::array(), best, lowest;
    for (const std::string& file : files) {
      const json& entry = by_file[file];
      list.push_back(entry);
      if (entry["lowest_objective"].is_number() &&
          (lowest.is_null() ||
           entry["lowest_objective"].get<double>() < lowest["objective"].get<double>()))
        lowest = {{"file", file},
                  {"index", entry["lowest_index"]},
                  {"objective", entry["lowest_objective"]}};
      if (entry["best_objective"].is_number() &&
          (best.is_null() ||
           entry["best_objective"].get<double>() < best["objective"].get<double>()))
        best = {
            {"file", file}, {"index", entry["best_index"]}, {"objective", entry["best_objective"]}};
    }
    out.push_back(
        {{"selector", selector}, {"products", list}, {"best", best}, {"lowest_objective", lowest}});
  }
  return out;
}

}  // namespace

std::vector<ParetoPoint> ParetoFront(const std::vector<ParetoPoint>& points) {
  std::vector<ParetoPoint> sorted;
  for (const ParetoPoint& p : points)
    if (std::isfinite(p.x) && std::isfinite(p.y)) sorted.push_back(p);
  std::sort(sorted.begin(), sorted.end(), [](const ParetoPoint& a, const ParetoPoint& b) {
    return a.x != b.x ? a.x < b.x : (a.y != b.y ? a.y < b.y : a.index < b.index);
  });
  // Sweeping by x, a point is on the front when its y is below every y seen
  // so far (equal points: the first is kept, the copy is dominated by none
  // but adds nothing, so it is kept too).
  std::vector<ParetoPoint> front;
  for (const ParetoPoint& p : sorted) {
    if (front.empty() || p.y < front.back().y || (p.x == front.back().x && p.y == front.back().y))
      front.push_back(p);
  }
  return front;
}

StatusOr<json> MergeBatch(const std::string& batch_dir, const std::vector<BatchTask>& tasks) {
  json summary;
  summary["batch_dir"] = batch_dir;
  json rows = json::array();
  json missing = json::array(), failed = json::array();
  int done_count = 0;
  // Per criterion: the designs' (flux, value).
  std::map<std::string, std::vector<ParetoPoint>> criteria;
  std::vector<std::string> criteria_order;
  auto add_point = [&](const std::string& criterion, const ParetoPoint& p) {
    if (!criteria.count(criterion)) criteria_order.push_back(criterion);
    criteria[criterion].push_back(p);
  };
  for (const BatchTask& task : tasks) {
    json row;
    row["index"] = task.index;
    const std::string folder = TaskFolder(batch_dir, task.index);
    const json record = ReadJsonOrNull(folder + "/task.json");
    if (record.is_object() && record.value("status", "") == "done") {
      const json report = ReadJsonOrNull(folder + "/report.json");
      const json solution = ReadJsonOrNull(folder + "/solution.json");
      const json goals = ReadJsonOrNull(folder + "/goals.json");
      row["status"] = "done";
      row["inputs"] = TaskToJson(task);
      const json objective =
          report.is_object() ? report.value("objective", json::object()) : json::object();
      row["objective"] = objective.value("final", json());
      json terms = json::object();
      const json report_terms = objective.value("terms", json::object());
      for (const auto& [name, values] : report_terms.items())
        terms[name] = values.value("final", json());
      row["terms"] = terms;
      bool met = true;
      double worst = 0.0;
      const json constraints =
          report.is_object() ? report.value("constraints", json::array()) : json::array();
      for (const json& c : constraints) {
        met = met && c.value("satisfied", false);
        worst = std::max(worst, GoalViolation(c));
      }
      row["goals_met"] = met;
      row["worst_goal_violation"] = constraints.empty() ? json() : json(worst);
      const double flux =
          solution.is_object()
              ? Number(solution.value("totals", json::object()).value("emitted_flux_lm", json()))
              : NAN;
      row["emitted_flux_lm"] = std::isfinite(flux) ? json(flux) : json();
      row["time_s"] = record.value("time_s", json());
      row["optimize_time_s"] = report.is_object() ? report.value("time_s", json()) : json();
      ++done_count;
      for (const auto& [name, value] : terms.items()) {
        if (name == "energy" || name == "barrier" || name.rfind("constraint", 0) == 0) continue;
        const double weight = goals.is_object() ? TermWeight(goals, name) : 0.0;
        if (!(weight > 0) || !value.is_number()) continue;
        add_point(name, {task.index, flux, value.get<double>() / weight});
      }
      if (!constraints.empty()) add_point("worst_goal_violation", {task.index, flux, worst});
    } else if (record.is_object() ||
               ReadJsonOrNull(FailedTaskFolder(batch_dir, task.index) + "/task.json").is_object()) {
      const json failure =
          record.is_object()
              ? record
              : ReadJsonOrNull(FailedTaskFolder(batch_dir, task.index) + "/task.json");
      row["status"] = "failed";
      row["inputs"] = TaskToJson(task);
      row["error"] =
          failure.value("error", "radiopt_optimize exited with code " +
                                     failure.value("exit_code", json()).dump() + " (see " +
                                     FailedTaskFolder(batch_dir, task.index) + "/log.txt)");
      row["time_s"] = failure.value("time_s", json());
      failed.push_back(task.index);
    } else {
      row["status"] = "missing";
      row["inputs"] = TaskToJson(task);
      missing.push_back(task.index);
    }
    rows.push_back(row);
  }
  summary["counts"] = {{"tasks", tasks.size()},
                       {"done", done_count},
                       {"failed", failed.size()},
                       {"missing", missing.size()}};
  summary["tasks"] = rows;
  summary["missing"] = missing;
  summary["failed"] = failed;
  json fronts = json::array();
  for (const std::string& criterion : criteria_order) {
    json points = json::array();
    for (const ParetoPoint& p : ParetoFront(criteria[criterion]))
      points.push_back({{"index", p.index}, {"emitted_flux_lm", p.x}, {"value", p.y}});
    json all = json::array();
    for (const ParetoPoint& p : criteria[criterion])
      all.push_back({{"index", p.index}, {"emitted_flux_lm", p.x}, {"value", p.y}});
    fronts.push_back({{"criterion", criterion}, {"points", points}, {"designs", all}});
  }
  summary["pareto"] = fronts;
  summary["products"] = ProductSummary(tasks, rows);
  return summary;
}

std::string SummaryCsv(const json& summary) {
  std::vector<std::string> setting_keys, term_names, selectors;
  std::set<std::string> seen_settings, seen_terms, seen_selectors;
  for (const json& row : summary["tasks"]) {
    const json products = row["inputs"].value("products", json::object());
    for (const auto& [selector, file] : products.items())
      if (seen_selectors.insert(selector).second) selectors.push_back(selector);
    const json settings = row["inputs"].value("settings", json::object());
    for (const auto& [key, value] : settings.items())
      if (seen_settings.insert(key).second) setting_keys.push_back(key);
    const json terms = row.value("terms", json::object());
    for (const auto& [name, value] : terms.items())
      if (seen_terms.insert(name).second) term_names.push_back(name);
  }
  std::string csv = "index,status,scene,goals,room";
  for (const std::string& selector : selectors) csv += "," + CsvField("photometry " + selector);
  for (const std::string& key : setting_keys) csv += "," + CsvField(key);
  csv += ",objective,goals_met,worst_goal_violation,emitted_flux_lm,time_s";
  for (const std::string& name : term_names) csv += "," + CsvField("term " + name);
  csv += "\n";
  for (const json& row : summary["tasks"]) {
    const json& inputs = row["inputs"];
    csv += row["index"].dump() + "," + CsvField(row["status"]) + "," + CsvField(inputs["scene"]) +
           "," + CsvField(inputs["goals"]) + "," +
           (inputs.contains("room") ? CsvField(inputs["room"]["name"]) : std::string());
    const json products = inputs.value("products", json::object());
    for (const std::string& selector : selectors)
      csv += "," + (products.contains(selector)
                        ? CsvField(std::filesystem::path(products[selector].get<std::string>())
                                       .filename()
                                       .string())
                        : std::string());
    const json settings = inputs.value("settings", json::object());
    for (const std::string& key : setting_keys) csv += "," + CsvField(settings.value(key, json()));
    for (const char* key :
         {"objective", "goals_met", "worst_goal_violation", "emitted_flux_lm", "time_s"})
      csv += "," + CsvField(row.value(key, json()));
    const json terms = row.value("terms", json::object());
    for (const std::string& name : term_names) csv += "," + CsvField(terms.value(name, json()));
    csv += "\n";
  }
  return csv;
}

std::string ParetoData(const json& summary) {
  std::string data;
  auto block = [&](const json& points, const std::string& title) {
    data += "# " + title + ": index emitted_flux_lm value\n";
    for (const json& p : points) {
      char line[128];
      std::snprintf(line, sizeof line, "%d %.9g %.9g\n", p["index"].get<int>(),
                    p["emitted_flux_lm"].get<double>(), p["value"].get<double>());
      data += line;
    }
    data += "\n\n";
  };
  for (const json& front : summary["pareto"]) {
    block(front["designs"], front["criterion"].get<std::string>() + ", every design");
    block(front["points"], front["criterion"].get<std::string>() + ", the front by flux");
  }
  return data;
}

std::string ParetoGnuplotScript(const json& summary, const std::string& data_path,
                                const std::string& png_path) {
  const size_t fronts = summary["pareto"].size();
  if (fronts == 0) return "";
  std::string gp;
  char line[512];
  std::snprintf(line, sizeof line,
                "set terminal pngcairo size %d,420 noenhanced\nset output '%s'\n"
                "set multiplot layout 1,%zu title 'radiopt batch: non-dominated designs "
                "(energy against each criterion; lower is better on both axes)'\n",
                static_cast<int>(560 * fronts), png_path.c_str(), fronts);
  gp += line;
  gp +=
      "set grid\nset format x \"%.0f\"\nset xtics rotate by -30\nset format y \"%.4g\"\nset key "
      "top right\nset xlabel 'emitted flux, lm'\n";
  for (size_t f = 0; f < fronts; ++f) {
    const std::string criterion = summary["pareto"][f]["criterion"].get<std::string>();
    const std::string label = criterion == "worst_goal_violation"
                                  ? std::string("worst goal violation (relative)")
                                  : "'" + criterion + "' term, unweighted";
    std::snprintf(
        line, sizeof line,
        "set title '%s'\nset ylabel \"%s\"\n"
        "plot '%s' index %zu using 2:3 with points pt 7 ps 1 lc rgb '#aaaaaa' title 'designs', \\\n"
        "     '' index %zu using 2:3 with linespoints pt 7 ps 1.4 lw 2 "
        "lc rgb '#d62728' title 'Pareto front', \\\n"
        "     '' index %zu using 2:3:(sprintf('%%d', $1)) with labels offset 0.8,0.8 "
        "font ',8' notitle\n",
        criterion.c_str(), label.c_str(), data_path.c_str(), 2 * f, 2 * f + 1, 2 * f);
    gp += line;
  }
  gp += "unset multiplot\n";
  return gp;
}

}  // namespace radiopt
