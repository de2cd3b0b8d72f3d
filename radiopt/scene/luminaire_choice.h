// Choosing a luminaire's product (scene/): the lights a selector names and a
// scene in which they use another photometry file. A batch enumerates
// products this way (one optimisation per product, batch/product_scene.h);
// there is no continuous relaxation between files.
//
// Selector: comma-separated parts, each a light name (exact) or a prefix
// ending in '*' ("Panel*" = every light whose name starts with "Panel"; "*"
// = every light). "Downlight1,Downlight3" names two lights.
//
// Example:
//   StatusOr<std::vector<int>> lights = MatchLights(scene, "Downlight*", "batch.json");
//   Status s = ReplaceLightPhotometry(&scene, *lights, table, "panel.ldt");
//
// Thread safety: pure functions of their arguments.
#ifndef RADIOPT_SCENE_LUMINAIRE_CHOICE_H_
#define RADIOPT_SCENE_LUMINAIRE_CHOICE_H_

#include <memory>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/photometry/photometric_table.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// The indices (ascending) of the lights `selector` names. InvalidArgument
// starting with `context` when the selector is empty, a part is empty, a
// part matches no light (the message lists the scene's photometric lights),
// or a matched light is not photometric.
StatusOr<std::vector<int>> MatchLights(const Scene& scene, const std::string& selector,
                                       const std::string& context);

// Gives lights `lights` of `scene` (each photometric) the distribution
// `table` read from `file`, keeping each light's position, aim, C0 reference,
// glTF multiplier and dimming fraction (SetLightPhotometry); the efficacy of
// the old file's power is dropped first. InvalidArgument for a light that is
// out of range or not photometric, or a table without light.
Status ReplaceLightPhotometry(Scene* scene, const std::vector<int>& lights,
                              std::shared_ptr<const PhotometricTable> table,
                              const std::string& file);

}  // namespace radiopt

#endif  // RADIOPT_SCENE_LUMINAIRE_CHOICE_H_
