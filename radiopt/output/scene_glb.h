// Writing a Scene that did not come from a file (a procedural building,
// scene/procedural_scene.h) as a binary glTF (output/), so that the tools
// that read glTF (radiopt_solve, radiopt_optimize) can run on it.
//
// What is written reads back through ReadGltfScene (gltf_reader.h) as the
// same scene: one node and mesh per surface, named as the surface, its
// triangles unindexed in world coordinates (float32; front = counter-
// clockwise, as the reader takes it); one material per Scene material,
//   baseColorFactor = reflectance (alpha 1),
//   emissiveFactor = L / max_k L_k, KHR_materials_emissive_strength
//   .emissiveStrength = max_k L_k            (L in cd/m²),
// metallic 0, roughness 1; a surface with a back-side twin ("Name (back)")
// is written once with a doubleSided material; lights as baked_gltf.h
// writes them. Positions are rounded to float32 (~1e-7 relative).
//
//   Status s = WriteSceneGlb(scene, "out/building.glb");
//
// Errors: InvalidArgument when the path does not end in .glb or the scene
// has photometric lights (their files are not written); Internal when
// tinygltf fails; Unavailable when writing fails. Thread-safe.
#ifndef RADIOPT_OUTPUT_SCENE_GLB_H_
#define RADIOPT_OUTPUT_SCENE_GLB_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

StatusOr<std::string> SceneGlb(const Scene& scene);
Status WriteSceneGlb(const Scene& scene, const std::string& path);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_SCENE_GLB_H_
