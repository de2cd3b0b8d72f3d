// glTF 2.0 reader: .gltf (embedded base64 or external buffers) or .glb ->
// Scene. First step of the pipeline (glTF -> Scene -> hierarchy/ -> ...).
//
// What a file means to radiopt (docs/design.md "Files"; metres, +Y up):
//
// * Traversal: the default scene (`scene`), else scenes[0], else every root
//   node, depth first, composing node transforms (matrix or T·R·S) from the
//   root down: world = parent_world × local. Node cycles, a node with two
//   parents and out-of-range child indices are errors.
// * Surfaces: every node with a mesh gives one surface per material its
//   primitives use, named by the node when there is one material, else
//   "Node/Material" (material name, else "material N"). The node's name is
//   its own, else its mesh's, else "node N"; a name an earlier node already
//   has becomes "Name (node N)" (both listed in Scene::warnings). A material
//   with doubleSided adds the back side "Name (back)" (scene.h). Triangles are
//   in world space. Only mode 4 (TRIANGLES, the default) is read; POSITION must
//   be float VEC3, or with KHR_mesh_quantization (8/16-bit, normalized or not)
//   integer VEC3; indices (optional) are unsigned 8/16/32-bit. Every accessor
//   and buffer view is bounds-checked (count × stride must fit the view, the
//   view its buffer, index values must be < the vertex count). The front of a
//   triangle is its counter-clockwise side in world space: a node whose world
//   matrix has a negative determinant (a mirror) has its triangles' winding
//   flipped so the front stays where the file's author saw it. NORMAL is
//   ignored. World geometry that is not finite (huge scales) is an error
//   naming the node. EXT_mesh_gpu_instancing: instance i (float TRANSLATION /
//   ROTATION / SCALE) of node N gives surfaces "N[i]".
// * Materials: reflectance = pbrMetallicRoughness.baseColorFactor rgb
//   (linear; glTF's default 1 when absent) × the mean linear colour of every
//   texel of baseColorTexture (sRGB-decoded, alpha ignored; the whole image,
//   not the UV footprint); emission luminance in cd/m²
//     L = emissiveFactor × KHR_materials_emissive_strength.emissiveStrength
//         × mean of emissiveTexture
//   (strength 1 when absent), so exitance E = π L lm/m². An image that cannot
//   be loaded or decoded is an error naming it (GltfReadOptions::
//   reject_textures refuses every texture). A primitive without a material
//   gets the default material `kDefaultMaterialName`, grey reflectance 0.5,
//   not emitting, one-sided. metallic/roughness and alpha are ignored.
// * Extensions: KHR_draco_mesh_compression and EXT_meshopt_compression are
//   refused with one message saying how to export without them; an unknown
//   required extension is an error, an unknown used one a warning.
// * External files (buffers, images) must resolve inside the glTF's folder.
// * Lights (KHR_lights_punctual), placed at the node's world origin, aimed
//   along the node's world -Z (normalised):
//     point:  Φ = 4π I                       (I = `intensity`, candela)
//     spot:   Φ = 2π I0 / (n + 1)            (I0 = `intensity`, on-axis cd)
//   with I(θ) = Φ (n+1)/(2π) cos^n θ (Kawai, Painter & Cohen 1993). The
//   exponent n is the node's extras {"radiopt": {"exponent": n}} when given
//   (then the cone angles are ignored); otherwise it is fitted to the cone so
//   that the cos^n beam falls to half its on-axis intensity half-way between
//   the inner and outer cone angles:
//     θ½ = (innerConeAngle + outerConeAngle) / 2   (glTF defaults 0 and π/4)
//     n  = ln(0.5) / ln(cos θ½)
//   (defaults give θ½ = π/8 and n ≈ 8.7). `directional` is rejected
//   ("daylight is planned"), any other type is an error. The colour is
//   normalised to unit luminance Y = 0.2126 R + 0.7152 G + 0.0722 B so that Φ
//   stays photometric; a colour with Y = 0 is an error. `range` is ignored.
//   The light is named by its node (else the light's name). A luminous
//   efficacy (lm/W, > 0) comes from the node's extras
//   {"radiopt": {"luminous_efficacy_lm_per_w": x}} (or, equivalently, a
//   top-level extras key "luminous_efficacy_lm_per_w").
// * Photometric luminaires: a point or spot light node with extras
//   {"radiopt": {"photometry": "file.ies"}} (or .ldt; relative to the glTF,
//   inside its folder) becomes LightType::kPhotometric: nadir (γ = 0) along
//   the node's world −Z, C = 0 along its +X; `intensity` is a multiplier of
//   the file's candela (rated flux = intensity × the table's flux), cone
//   angles are ignored, extras.radiopt.dimming in [0, 1] (default 1) scales
//   the flux, and the luminous efficacy is the file's flux / input watts.
// * Node extras: "radiopt" must be an object whose keys are among "exponent"
//   (spot-light nodes only), "luminous_efficacy_lm_per_w" (light nodes
//   only), "photometry" (light nodes) and "dimming" (photometric nodes); any
//   other key is an error naming the key and the node.
// * Cameras: perspective only (orthographic is an error); position = node's
//   world origin, forward = world -Z, up = world +Y made orthogonal to
//   forward; yfov in radians; aspectRatio (0 when absent).
// * Every entity keeps its origin in `source`: "node 4 'Desk' (mesh 2
//   'desk_mesh')", "material 1 'Oak'", "node 9 'Spot1' (light 0 'spot')".
//
// Errors: the reader collects every problem (its own and ValidateScene's) and
// fails once, one line per problem, each starting with the path and naming
// the element by index and name, e.g.
//   "room.gltf: mesh 2 'desk_mesh' primitive 0: mode 1 (LINES) is not
//    supported; only triangles (mode 4)"
// The code is NotFound when the file (or an external buffer it names) does
// not exist, else InvalidArgument. Input files are never modified.
//
// Example:
//   StatusOr<Scene> scene = ReadGltfScene("testdata/default/conference_room.gltf");
//   if (!scene.ok()) { std::cerr << scene.status().message() << "\n"; return 1; }
//   for (const Surface& s : scene->surfaces) Use(s.name, s.AreaM2());
//
// Thread safety: ReadGltfScene has no shared state; concurrent calls are safe.
#ifndef RADIOPT_SCENE_GLTF_READER_H_
#define RADIOPT_SCENE_GLTF_READER_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// Name of the material given to primitives that have none (reflectance 0.5).
inline constexpr char kDefaultMaterialName[] = "radiopt_default_grey";

struct GltfReadOptions {
  // When true, a material with any texture (base colour, emissive, normal,
  // occlusion, metallic-roughness) is an error, for users who want constant
  // factors only. By default colour textures count by their mean.
  bool reject_textures = false;
  // When true, a surface lying in the plane of another and overlapping it
  // (a poster on a wall, a rug on a floor) has the covered part removed
  // from the surface below (scene/coplanar_overlap.h), each noted in
  // Scene::warnings; otherwise both would be lit and the light reflected
  // there counted twice.
  bool clip_coplanar_overlaps = true;
};

// Reads a glTF 2.0 file (.gltf or .glb; the format is taken from the file's
// first four bytes) into a validated Scene, as described above.
StatusOr<Scene> ReadGltfScene(const std::string& path, const GltfReadOptions& options = {});

}  // namespace radiopt

#endif  // RADIOPT_SCENE_GLTF_READER_H_
