#include "radiopt/bench/targets.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/json_parse.h"

namespace radiopt {
namespace {

using nlohmann::json;

// Every key of `object` in `allowed` or `optional`, and each of `allowed`
// present.
Status CheckKeys(const json& object, const std::set<std::string>& allowed, const std::string& where,
                 const std::set<std::string>& optional = {}) {
  if (!object.is_object()) return InvalidArgumentError(where + ": must be an object");
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (!allowed.count(it.key()) && !optional.count(it.key()))
      return InvalidArgumentError(where + ": unknown key '" + it.key() + "'");
  }
  for (const std::string& key : allowed) {
    if (!object.contains(key)) return InvalidArgumentError(where + ": missing key '" + key + "'");
  }
  return OkStatus();
}

}  // namespace

StatusOr<BenchTargets> ParseTargets(const std::string& text, const std::string& source) {
  RADIOPT_ASSIGN_OR_RETURN(const json doc, ParseJson<json>(text, source));
  RADIOPT_RETURN_IF_ERROR(
      CheckKeys(doc, {"accuracy", "optimizer"}, source, {"truth", "scaling", "studio"}));
  BenchTargets targets;
  if (doc.contains("scaling")) {
    const json& scaling = doc["scaling"];
    const std::string where = source + ": scaling";
    RADIOPT_RETURN_IF_ERROR(CheckKeys(scaling, {"targets", "max_links_exponent"}, where));
    const json& exponent = scaling["max_links_exponent"];
    if (!exponent.is_number() || !(exponent.get<double>() > 0) ||
        !std::isfinite(exponent.get<double>()))
      return InvalidArgumentError(where + ".max_links_exponent must be a number > 0");
    targets.scaling.max_links_exponent = exponent.get<double>();
    if (!scaling["targets"].is_array())
      return InvalidArgumentError(where + ".targets must be an array");
    for (size_t i = 0; i < scaling["targets"].size(); ++i) {
      const json& t = scaling["targets"][i];
      const std::string at = where + ".targets[" + std::to_string(i) + "]";
      RADIOPT_RETURN_IF_ERROR(
          CheckKeys(t, {"name", "triangles", "max_total_s", "max_peak_rss_mib"}, at));
      ScalingSizeTarget target;
      if (!t["name"].is_string()) return InvalidArgumentError(at + ".name must be a string");
      target.name = t["name"].get<std::string>();
      if (!t["triangles"].is_number_integer() || t["triangles"].get<int64_t>() < 1)
        return InvalidArgumentError(at + ".triangles must be an integer >= 1");
      target.triangles = t["triangles"].get<int64_t>();
      for (const auto& [key, value] :
           {std::make_pair("max_total_s", &target.max_total_s),
            std::make_pair("max_peak_rss_mib", &target.max_peak_rss_mib)}) {
        const json& v = t[key];
        if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>()))
          return InvalidArgumentError(at + "." + key + " must be a number > 0");
        *value = v.get<double>();
      }
      targets.scaling.sizes.push_back(std::move(target));
    }
  }
  if (doc.contains("studio")) {
    const json& studio = doc["studio"];
    RADIOPT_RETURN_IF_ERROR(CheckKeys(studio, {"max_latency_ms_median"}, source + ": studio"));
    const json& v = studio["max_latency_ms_median"];
    if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>()))
      return InvalidArgumentError(source + ": studio.max_latency_ms_median must be a number > 0");
    targets.studio.max_latency_ms_median = v.get<double>();
  }
  if (doc.contains("truth")) {
    const json& truth = doc["truth"];
    const std::vector<std::pair<std::string, double*>> keys = {
        {"max_l1_relative", &targets.truth.max_l1_relative},
        {"max_surface_relative", &targets.truth.max_surface_relative},
        {"max_energy_difference", &targets.truth.max_energy_difference},
        {"max_point_rms_relative", &targets.truth.max_point_rms_relative},
        {"max_point_abs_relative", &targets.truth.max_point_abs_relative}};
    std::set<std::string> names;
    for (const auto& [name, value] : keys) names.insert(name);
    RADIOPT_RETURN_IF_ERROR(CheckKeys(truth, names, source + ": truth"));
    for (const auto& [name, value] : keys) {
      const json& v = truth[name];
      if (!v.is_number() || !(v.get<double>() > 0 && v.get<double>() < 1))
        return InvalidArgumentError(source + ": truth." + name + " must be a number in (0, 1)");
      *value = v.get<double>();
    }
  }
  const json& accuracy = doc["accuracy"];
  RADIOPT_RETURN_IF_ERROR(CheckKeys(accuracy, {"max_relative_error"}, source + ": accuracy"));
  const json& max_error = accuracy["max_relative_error"];
  if (!max_error.is_number() || !(max_error.get<double>() > 0 && max_error.get<double>() < 1))
    return InvalidArgumentError(source +
                                ": accuracy.max_relative_error must be a number in (0, 1)");
  targets.max_relative_error = max_error.get<double>();

  const json& optimizer = doc["optimizer"];
  RADIOPT_RETURN_IF_ERROR(CheckKeys(optimizer, {"targets", "none"}, source + ": optimizer"));
  if (!optimizer["none"].is_string())
    return InvalidArgumentError(source + ": optimizer.none must be a string");
  targets.no_optimizer_target = optimizer["none"].get<std::string>();
  if (!optimizer["targets"].is_array())
    return InvalidArgumentError(source + ": optimizer.targets must be an array");
  for (size_t i = 0; i < optimizer["targets"].size(); ++i) {
    const json& t = optimizer["targets"][i];
    const std::string where = source + ": optimizer.targets[" + std::to_string(i) + "]";
    RADIOPT_RETURN_IF_ERROR(
        CheckKeys(t, {"name", "design", "min_variables", "limit_s"}, where, {"iteration_limit_s"}));
    OptimizerSpeedTarget target;
    if (!t["name"].is_string()) return InvalidArgumentError(where + ".name must be a string");
    target.name = t["name"].get<std::string>();
    if (t["design"] != "linear" && t["design"] != "nonlinear")
      return InvalidArgumentError(where + ".design must be \"linear\" or \"nonlinear\"");
    target.linear = t["design"] == "linear";
    if (!t["min_variables"].is_number_integer() || t["min_variables"].get<int>() < 0)
      return InvalidArgumentError(where + ".min_variables must be an integer >= 0");
    target.min_variables = t["min_variables"].get<int>();
    if (!t["limit_s"].is_number() || !(t["limit_s"].get<double>() > 0) ||
        !std::isfinite(t["limit_s"].get<double>()))
      return InvalidArgumentError(where + ".limit_s must be a number of seconds > 0");
    target.limit_s = t["limit_s"].get<double>();
    if (t.contains("iteration_limit_s")) {
      const json& limit = t["iteration_limit_s"];
      if (!limit.is_number() || !(limit.get<double>() > 0) || !std::isfinite(limit.get<double>()))
        return InvalidArgumentError(where + ".iteration_limit_s must be a number of seconds > 0");
      target.iteration_limit_s = limit.get<double>();
    }
    targets.optimizer.push_back(std::move(target));
  }
  return targets;
}

StatusOr<BenchTargets> ReadTargetsFile(const std::string& path) {
  RADIOPT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParseTargets(text, path);
}

TargetVerdict JudgeOptimizerRun(const BenchTargets& targets, const OptimizerTimes& run) {
  TargetVerdict verdict;
  verdict.name = targets.no_optimizer_target;
  for (const OptimizerSpeedTarget& t : targets.optimizer) {
    if (t.linear != run.linear || run.variables < t.min_variables) continue;
    verdict.name = t.name;
    verdict.applies = true;
    verdict.limit_s = t.limit_s;
    verdict.holds_optimizer_phase = run.converged && run.optimizer_s < t.limit_s;
    verdict.holds_including_setup = run.converged && run.total_s < t.limit_s;
    verdict.iteration_limit_s = t.iteration_limit_s;
    verdict.holds_per_iteration =
        t.iteration_limit_s > 0.0 && run.time_per_iteration_s < t.iteration_limit_s;
    return verdict;
  }
  return verdict;
}

std::vector<ScalingVerdict> JudgeScaling(const ScalingTargets& targets,
                                         const std::vector<ScalingPoint>& clustered,
                                         double links_exponent) {
  std::vector<ScalingVerdict> verdicts;
  for (const ScalingSizeTarget& t : targets.sizes) {
    ScalingVerdict v;
    v.name = t.name;
    const ScalingPoint* row = nullptr;
    for (const ScalingPoint& p : clustered) {
      if (p.triangles >= t.triangles && (!row || p.triangles < row->triangles)) row = &p;
    }
    if (!row) {
      v.verdict = "not measured";
      v.detail = "no row with >= " + FormatNumber(static_cast<double>(t.triangles)) + " triangles";
    } else {
      v.row_triangles = row->triangles;
      if (!row->finished) {
        v.verdict = "FAILS";
        v.detail = "did not finish";
      } else {
        v.verdict = row->total_s <= t.max_total_s && row->peak_rss_mib <= t.max_peak_rss_mib
                        ? "holds"
                        : "FAILS";
        v.detail =
            FormatNumber(row->total_s, 3) + " s, " + FormatNumber(row->peak_rss_mib, 4) + " MiB";
      }
    }
    verdicts.push_back(std::move(v));
  }
  if (targets.max_links_exponent > 0) {
    ScalingVerdict v;
    v.name = "links exponent <= " + FormatNumber(targets.max_links_exponent);
    if (!std::isfinite(links_exponent)) {
      v.verdict = "not measured";
      v.detail = "fewer than two finished sizes";
    } else {
      v.verdict = links_exponent <= targets.max_links_exponent ? "holds" : "FAILS";
      v.detail = "exponent " + FormatNumber(links_exponent, 3);
    }
    verdicts.push_back(std::move(v));
  }
  return verdicts;
}

}  // namespace radiopt
