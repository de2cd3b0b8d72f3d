#include "radiopt/scene/luminaire_choice.h"

#include <algorithm>

namespace radiopt {
namespace {

bool Matches(const std::string& part, const std::string& name) {
  if (!part.empty() && part.back() == '*')
    return name.compare(0, part.size() - 1, part, 0, part.size() - 1) == 0;
  return name == part;
}

std::string PhotometricLightNames(const Scene& scene) {
  std::string names;
  for (const Light& l : scene.lights)
    if (l.type == LightType::kPhotometric) names += (names.empty() ? "'" : ", '") + l.name + "'";
  return names.empty() ? std::string("none") : names;
}

}  // namespace

StatusOr<std::vector<int>> MatchLights(const Scene& scene, const std::string& selector,
                                       const std::string& context) {
  std::vector<int> lights;
  size_t start = 0;
  while (start <= selector.size()) {
    const size_t comma = std::min(selector.find(',', start), selector.size());
    const std::string part = selector.substr(start, comma - start);
    start = comma + 1;
    if (part.empty())
      return InvalidArgumentError(context + ": '" + selector +
                                  "' has an empty part (expected light names or prefixes "
                                  "ending in '*', separated by commas)");
    bool any = false;
    for (size_t i = 0; i < scene.lights.size(); ++i) {
      if (!Matches(part, scene.lights[i].name)) continue;
      any = true;
      if (scene.lights[i].type != LightType::kPhotometric)
        return InvalidArgumentError(context + ": light '" + scene.lights[i].name + "' is a " +
                                    ToString(scene.lights[i].type) +
                                    " light, not a photometric luminaire (only lights with "
                                    "extras.radiopt.photometry can change product)");
      lights.push_back(static_cast<int>(i));
    }
    if (!any)
      return InvalidArgumentError(context + ": '" + part +
                                  "' names no light of the scene (its photometric lights: " +
                                  PhotometricLightNames(scene) + ")");
  }
  std::sort(lights.begin(), lights.end());
  lights.erase(std::unique(lights.begin(), lights.end()), lights.end());
  return lights;
}

Status ReplaceLightPhotometry(Scene* scene, const std::vector<int>& lights,
                              std::shared_ptr<const PhotometricTable> table,
                              const std::string& file) {
  if (!table || !(table->flux_lm > 0.0))
    return InvalidArgumentError(file + " has no light (integrated flux 0 lm)");
  for (int index : lights) {
    if (index < 0 || index >= static_cast<int>(scene->lights.size()))
      return InvalidArgumentError("light " + std::to_string(index) + " does not exist");
    Light& l = scene->lights[index];
    if (l.type != LightType::kPhotometric || !l.photometry)
      return InvalidArgumentError("light '" + l.name + "' is not a photometric luminaire");
    const double multiplier = PhotometricMultiplier(l);
    const double dimming = l.rated_flux_lm > 0.0 ? l.flux_lm / l.rated_flux_lm : 1.0;
    if (l.photometry->input_power_w > 0.0) l.luminous_efficacy_lm_per_w.reset();
    SetLightPhotometry(&l, table, file, multiplier, dimming);
  }
  return OkStatus();
}

}  // namespace radiopt
