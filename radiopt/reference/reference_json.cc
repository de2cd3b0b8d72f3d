#include "radiopt/reference/reference_json.h"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"

namespace radiopt {

using json = nlohmann::ordered_json;

std::string ReferenceToJson(const ReferenceResult& reference, const LightTracerOptions& options,
                            const EngineValues& engine) {
  const std::vector<double>* engine_lux = engine.surface_lux;
  const ReferenceComparison* comparison = engine.surfaces;
  json root;
  root["photons"] = reference.photons;
  root["batches"] = options.batches;
  root["seed"] = options.seed;
  root["time_s"] = reference.time_s;
  root["energy"] = {{"emitted_lm", reference.emitted_flux_lm},
                    {"absorbed_front_lm", reference.absorbed_front_lm},
                    {"absorbed_back_lm", reference.absorbed_back_lm},
                    {"escaped_lm", reference.escaped_lm},
                    {"lost_lm", reference.lost_flux_lm}};
  json surfaces = json::array();
  for (size_t s = 0; s < reference.surfaces.size(); ++s) {
    const SurfaceReference& r = reference.surfaces[s];
    json row = {{"name", r.name},
                {"area_m2", r.area_m2},
                {"mean_illuminance_lux", r.mean_illuminance_lux},
                {"standard_error_lux", r.standard_error_lux}};
    if (engine_lux != nullptr) {
      row["engine_lux"] = (*engine_lux)[s];
      // null where the reference receives nothing (no relative error).
      row["relative_error"] = r.mean_illuminance_lux > 0.0
                                  ? json((*engine_lux)[s] / r.mean_illuminance_lux - 1.0)
                                  : json(nullptr);
    }
    surfaces.push_back(std::move(row));
  }
  root["surfaces"] = std::move(surfaces);
  if (comparison != nullptr)
    root["comparison"] = {
        {"l1_relative", comparison->l1_relative},
        {"signed_relative", comparison->signed_relative},
        {"reference_standard_error_relative", comparison->reference_standard_error_relative}};
  if (!reference.points.empty()) {
    root["paths_per_point"] = options.paths_per_point;
    json points = json::array();
    for (size_t p = 0; p < reference.points.size(); ++p) {
      const PointReference& r = reference.points[p];
      json row = {{"name", r.name},
                  {"illuminance_lux", r.illuminance_lux},
                  {"standard_error_lux", r.standard_error_lux},
                  {"direct_illuminance_lux", r.direct_illuminance_lux}};
      if (engine.point_lux != nullptr) {
        row["engine_lux"] = (*engine.point_lux)[p];
        row["relative_error"] = r.illuminance_lux > 0.0
                                    ? json((*engine.point_lux)[p] / r.illuminance_lux - 1.0)
                                    : json(nullptr);
      }
      points.push_back(std::move(row));
    }
    root["points"] = std::move(points);
  }
  if (engine.points != nullptr)
    root["point_comparison"] = {{"rms_relative", engine.points->rms_relative},
                                {"max_abs_relative", engine.points->max_abs_relative},
                                {"max_point", engine.points->max_point},
                                {"compared", engine.points->compared},
                                {"reference_standard_error_rms_relative",
                                 engine.points->reference_standard_error_rms_relative}};
  return root.dump(2) + "\n";
}

namespace {

StatusOr<nlohmann::json> ReadSolution(const std::string& path) {
  RADIOPT_ASSIGN_OR_RETURN(nlohmann::json root, ReadJsonFile(path));
  if (!root.is_object())
    return InvalidArgumentError(path + ": not a JSON object (a solution.json of radiopt_solve?)");
  return root;
}

// Adds name -> illuminance_lux of every entry of `rows` (an array) to `lux`.
Status CollectPointLux(const std::string& path, const std::string& where,
                       const nlohmann::json& rows, std::map<std::string, double>* lux) {
  if (!rows.is_array()) return InvalidArgumentError(path + ": '" + where + "' is not an array");
  for (const nlohmann::json& row : rows) {
    if (!row.is_object() || !row.contains("name") || !row["name"].is_string() ||
        !row.contains("illuminance_lux") || !row["illuminance_lux"].is_number())
      return InvalidArgumentError(path + ": a " + where +
                                  " entry without 'name' and a numeric 'illuminance_lux'");
    (*lux)[row["name"].get<std::string>()] = row["illuminance_lux"].get<double>();
  }
  return OkStatus();
}

}  // namespace

StatusOr<std::vector<double>> ReadSolutionPointLux(const std::string& path,
                                                   const ReferenceResult& reference) {
  RADIOPT_ASSIGN_OR_RETURN(const nlohmann::json root, ReadSolution(path));
  std::map<std::string, double> lux;
  if (root.contains("points"))
    RADIOPT_RETURN_IF_ERROR(CollectPointLux(path, "points[]", root["points"], &lux));
  if (root.contains("grids") && root["grids"].is_array()) {
    for (const nlohmann::json& grid : root["grids"]) {
      if (!grid.is_object() || !grid.contains("values"))
        return InvalidArgumentError(path + ": a grids[] entry without 'values'");
      RADIOPT_RETURN_IF_ERROR(CollectPointLux(path, "grids[].values[]", grid["values"], &lux));
    }
  }
  std::vector<double> values;
  for (const PointReference& r : reference.points) {
    const auto it = lux.find(r.name);
    if (it == lux.end())
      return InvalidArgumentError(path + ": no point named '" + r.name +
                                  "' in points[] or grids[].values[] (solved with the same "
                                  "--points/--grids?)");
    values.push_back(it->second);
  }
  return values;
}

StatusOr<std::vector<double>> ReadSolutionSurfaceLux(const std::string& path,
                                                     const ReferenceResult& reference) {
  RADIOPT_ASSIGN_OR_RETURN(const nlohmann::json root, ReadSolution(path));
  if (!root.contains("surfaces") || !root["surfaces"].is_array())
    return InvalidArgumentError(path + ": not a solution.json (no 'surfaces' array)");
  std::map<std::string, double> lux;
  for (const nlohmann::json& s : root["surfaces"]) {
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string() ||
        !s.contains("mean_illuminance_lux") || !s["mean_illuminance_lux"].is_number())
      return InvalidArgumentError(path +
                                  ": a surfaces[] entry without 'name' and a numeric "
                                  "'mean_illuminance_lux'");
    lux[s["name"].get<std::string>()] = s["mean_illuminance_lux"].get<double>();
  }
  std::vector<double> values;
  for (const SurfaceReference& r : reference.surfaces) {
    const auto it = lux.find(r.name);
    if (it == lux.end())
      return InvalidArgumentError(path + ": no surface named '" + r.name +
                                  "' (is it the solution of the same scene?)");
    values.push_back(it->second);
  }
  return values;
}

}  // namespace radiopt
