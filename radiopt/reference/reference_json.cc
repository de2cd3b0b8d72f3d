#include "radiopt/reference/reference_json.h"

#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"

namespace radiopt {

using json = nlohmann::ordered_json;

std::string ReferenceToJson(const ReferenceResult& reference, const LightTracerOptions& options,
                            const std::vector<double>* engine_lux,
                            const ReferenceComparison* comparison) {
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
  return root.dump(2) + "\n";
}

StatusOr<std::vector<double>> ReadSolutionSurfaceLux(const std::string& path,
                                                     const ReferenceResult& reference) {
  RADIOPT_ASSIGN_OR_RETURN(const nlohmann::json root, ReadJsonFile(path));
  if (!root.is_object() || !root.contains("surfaces") ||
      !root["surfaces"].is_array())
    return InvalidArgumentError(path + ": not a solution.json (no 'surfaces' array)");
  std::map<std::string, double> lux;
  for (const nlohmann::json& s : root["surfaces"]) {
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string() ||
        !s.contains("mean_illuminance_lux") || !s["mean_illuminance_lux"].is_number())
      return InvalidArgumentError(path + ": a surfaces[] entry without 'name' and a numeric "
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
