// glTF model pieces shared by the writers of output/ (baked_gltf.h,
// scene_glb.h): float accessors and KHR_lights_punctual light nodes.
// Not installed API.
#ifndef RADIOPT_OUTPUT_INTERNAL_GLTF_MODEL_H_
#define RADIOPT_OUTPUT_INTERNAL_GLTF_MODEL_H_

#include <tiny_gltf.h>

#include <vector>

#include "radiopt/scene/scene.h"

namespace radiopt {
namespace output_internal {

// Appends float data to buffer 0 (which must exist) and returns the new
// accessor's index; with_bounds adds min/max (POSITION needs them).
int AddFloatAccessor(const std::vector<float>& data, int components, bool with_bounds,
                     tinygltf::Model* model);

// One node per light of `scene` (point or spot, on-axis candela as
// `intensity`, a spot's exponent as extras.radiopt.exponent and cone angles
// where cos^n = 0.9 and 0.1), added to `gscene`'s roots.
void AddLightNodes(const Scene& scene, tinygltf::Model* model, tinygltf::Scene* gscene);

}  // namespace output_internal
}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_INTERNAL_GLTF_MODEL_H_
