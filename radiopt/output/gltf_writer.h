// Writing the optimised scene back as glTF (output/): the designer opens the
// result in any glTF viewer, or feeds it to radiopt again.
//
// WriteOptimizedGltf loads the ORIGINAL file (never modifying it), writes the
// optimised parameters of every Scene entity that came from it (those with a
// glTF index: Material::gltf_material, Surface::gltf_node, Light::gltf_node
// and gltf_light) into the model, and writes a self-contained copy. Everything
// else in the file (geometry, cameras, other nodes, extras, names) is kept.
// What is written, in the units and conventions of the glTF reader
// (gltf_reader.h, docs/design.md "Files"):
//
// * Reflectance: pbrMetallicRoughness.baseColorFactor rgb (alpha kept).
// * Emission, luminance L in cd/m² (exitance E = π L):
//     emissiveFactor = L / max_k L_k,
//     KHR_materials_emissive_strength.emissiveStrength = max_k L_k
//   (the extension is added to extensionsUsed); a non-emitting material gets
//   emissiveFactor 0 and loses the extension.
// * Light output: KHR_lights_punctual `intensity` = on-axis candela
//     spot:  I0 = Φ (n + 1) / (2π),      point:  I = Φ / (4π)
//   and, for spots, node extras {"radiopt": {"exponent": n}} (other extras
//   kept). When n changed, the cone angles are set to where cos^n θ = 0.9
//   (inner) and 0.1 (outer), for viewers that do not read the extras.
// * Spot direction V: the light node is turned by the smallest rotation that
//   makes its world −Z point along V. With P the parent's world matrix, the
//   node's local −Z must point along P⁻¹ V; translation and scale are kept, so
//   the light does not move. A node given by a `matrix` is rewritten as
//   translation/rotation/scale when the matrix is a rotation times a positive
//   scale, else (shear, mirror) its matrix is multiplied on the right by the
//   rotation. Children of the light node turn with it.
// * Materials split by DesignSpace::Apply (a freed surface gets a material of
//   its own; its gltf_material may be -1 or a copy of the shared one's): each
//   glTF material keeps the values of the lowest-indexed Scene material in
//   use that claims it; another Scene material in use takes over its
//   surface's glTF material if nothing else claims that, else gets a new
//   glTF material (a copy of the one its surface used, named
//   "<name> (<surface>)" when the name is taken). The surface's mesh primitives are pointed at it;
//   a mesh that other nodes share is cloned first, so only that node changes.
//   A light shared by several nodes is cloned the same way.
//
// The output is .gltf JSON with every buffer embedded as a base64 data URI
// (external .bin files of the input are inlined), or a .glb when
// `output_path` ends in ".glb". Images that tinygltf can read are embedded
// as buffer views; textures are otherwise untouched (radiopt ignores them).
// The file is written atomically (WriteFileAtomically). Photometric lights
// keep their rated multiplier as `intensity` and get their dimming (flux /
// rated flux) as extras.radiopt.dimming, their aim and C0 axis as the node
// rotation, and their IES / EULUMDAT file copied beside the output at the
// relative path the glTF names (so the output reads as it is).
//
// Errors: NotFound when the input does not exist; InvalidArgument when it
// cannot be loaded, when output_path equals the input, has another
// extension, or when the Scene does not match the file (an index out of
// range, a surface whose node has no mesh, a light whose node does not
// hold that light, a name that differs); Unavailable when writing fails.
// Messages start with the path and name the entity.
//
// Example:
//   Scene optimized = space.Apply(x.data());
//   Status s = WriteOptimizedGltf("room.gltf", optimized, "out/room_optimized.gltf");
//
// Thread safety: no shared state; concurrent calls on different outputs are
// safe.
#ifndef RADIOPT_OUTPUT_GLTF_WRITER_H_
#define RADIOPT_OUTPUT_GLTF_WRITER_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// Writes `optimized` (a Scene read from `input_path`, with changed
// parameters) into a copy of `input_path` at `output_path`, as above.
Status WriteOptimizedGltf(const std::string& input_path, const Scene& optimized,
                          const std::string& output_path);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_GLTF_WRITER_H_
