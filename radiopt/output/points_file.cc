#include "radiopt/output/points_file.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "radiopt/base/error_list.h"
#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"

namespace radiopt {

namespace {

using nlohmann::json;

bool ReadVec3(const json& j, Vec3* out) {
  if (!j.is_array() || j.size() != 3) return false;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) return false;
    (*out)[k] = j[k].get<double>();
  }
  return out->allFinite();
}

}  // namespace

StatusOr<std::vector<CalculationPoint>> ParsePoints(const std::string& text,
                                                    const std::string& context) {
  ErrorList errors(context);
  RADIOPT_ASSIGN_OR_RETURN(const json list, ParseJsonList<json>(text, context, "points"));
  std::vector<CalculationPoint> points;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "points[" + std::to_string(i) + "]";
    const json& p = list[i];
    if (!p.is_object()) {
      errors.Add(where, "must be an object");
      continue;
    }
    CalculationPoint point;
    bool ok = true;
    for (auto it = p.begin(); it != p.end(); ++it) {
      if (it.key() != "name" && it.key() != "position" && it.key() != "normal") {
        errors.Add(where, "unknown key '" + it.key() + "'");
        ok = false;
      }
    }
    if (!p.contains("name") || !p["name"].is_string() || p["name"].get<std::string>().empty()) {
      errors.Add(where, "'name' must be a non-empty string");
      ok = false;
    } else {
      point.name = p["name"].get<std::string>();
    }
    if (!p.contains("position") || !ReadVec3(p["position"], &point.position_m)) {
      errors.Add(where, "'position' must be an array of 3 finite numbers (metres)");
      ok = false;
    }
    Vec3 normal;
    // stableNorm: norm() overflows for components above ~1e154, and the
    // normal then came out as zero (found by tests/fuzz/points_fuzzer.cc).
    if (!p.contains("normal") || !ReadVec3(p["normal"], &normal) || !(normal.stableNorm() > 0.0)) {
      errors.Add(where, "'normal' must be an array of 3 finite numbers, not all zero");
      ok = false;
    } else {
      point.normal = normal.stableNormalized();
    }
    if (ok) points.push_back(point);
  }
  if (!errors.empty()) return errors.ToStatus();
  return points;
}

StatusOr<std::vector<CalculationPoint>> ReadPointsFile(const std::string& path) {
  RADIOPT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParsePoints(text, path);
}

}  // namespace radiopt
