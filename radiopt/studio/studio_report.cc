#include "radiopt/studio/studio_report.h"

#include <cmath>
#include <cstdlib>
#include <string>

namespace radiopt {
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

nlohmann::json GoalProgressJson(const DesignProblem& problem, const double* x) {
  nlohmann::json rows = nlohmann::json::array();
  const StatusOr<std::vector<GoalOutcome>> goals = problem.GoalsAt(x);
  const size_t count = problem.goals.constraints.size() + problem.goals.grid_goals.size();
  for (size_t k = 0; k < count; ++k) {
    const bool grid = k >= problem.goals.constraints.size();
    const size_t i = grid ? k - problem.goals.constraints.size() : k;
    const std::string& label =
        grid ? problem.goals.grid_goals[i].label : problem.goals.constraints[i].label;
    const std::string& source =
        grid ? problem.goals.grid_goals[i].source : problem.goals.constraints[i].source;
    nlohmann::json row = {{"label", label}, {"constraint", ConstraintIndexOf(source)}};
    const bool known = goals.ok() && std::isfinite((*goals)[k].final_value);
    row["achieved"] = known ? nlohmann::json((*goals)[k].final_value) : nlohmann::json(nullptr);
    row["satisfied"] = known && (*goals)[k].satisfied;
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json VariableValuesJson(const DesignSpace& space, const double* x) {
  nlohmann::json values = nlohmann::json::array();
  for (size_t v = 0; v < space.variables().size(); ++v) {
    const int i = static_cast<int>(v);
    values.push_back({{"target", VariableTargetName(space, i)},
                      {"kind", ToString(space.variables()[v].kind)},
                      {"value", VariableValue(space, x, i)}});
  }
  return values;
}

}  // namespace radiopt
