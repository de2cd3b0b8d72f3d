#include "radiopt/output/scene_glb.h"

#include <tiny_gltf.h>

#include <sstream>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/output/internal/gltf_model.h"

namespace radiopt {
namespace {

constexpr char kExtEmissiveStrength[] = "KHR_materials_emissive_strength";

}  // namespace

StatusOr<std::string> SceneGlb(const Scene& scene) {
  for (const Light& l : scene.lights) {
    if (l.type == LightType::kPhotometric)
      return InvalidArgumentError("SceneGlb: light '" + l.name +
                                  "' is photometric; its file would not be written");
  }
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "radiopt scene writer";
  model.buffers.resize(1);
  model.buffers[0].name = "radiopt_scene";

  // A material is double-sided when any surface using it has a back twin.
  std::vector<bool> double_sided(scene.materials.size(), false);
  for (const Surface& s : scene.surfaces) {
    if (s.twin >= 0 && !s.back_side) double_sided[s.material] = true;
  }
  bool emissive = false;
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    const Material& source = scene.materials[m];
    tinygltf::Material material;
    material.name = source.name;
    material.pbrMetallicRoughness.baseColorFactor = {source.reflectance[0], source.reflectance[1],
                                                     source.reflectance[2], 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 1.0;
    material.doubleSided = double_sided[m];
    const double peak = source.emission_luminance_cd_per_m2.maxCoeff();
    if (peak > 0.0) {
      const Rgb factor = source.emission_luminance_cd_per_m2 / peak;
      material.emissiveFactor = {factor[0], factor[1], factor[2]};
      tinygltf::Value::Object strength;
      strength["emissiveStrength"] = tinygltf::Value(peak);
      material.extensions[kExtEmissiveStrength] = tinygltf::Value(strength);
      emissive = true;
    }
    model.materials.push_back(material);
  }
  if (emissive) model.extensionsUsed.push_back(kExtEmissiveStrength);

  tinygltf::Scene gscene;
  gscene.name = "radiopt";
  for (const Surface& s : scene.surfaces) {
    if (s.back_side) continue;  // Its front's double-sided material brings it back.
    std::vector<float> positions;
    positions.reserve(s.triangles.size() * 9);
    for (const Triangle& t : s.triangles) {
      for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c) positions.push_back(static_cast<float>(t.vertex(k)[c]));
      }
    }
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = s.material;
    primitive.attributes["POSITION"] =
        output_internal::AddFloatAccessor(positions, 3, /*with_bounds=*/true, &model);
    tinygltf::Mesh mesh;
    mesh.name = s.name;
    mesh.primitives.push_back(primitive);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = s.name;
    node.mesh = static_cast<int>(model.meshes.size()) - 1;
    model.nodes.push_back(node);
    gscene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }
  output_internal::AddLightNodes(scene, &model, &gscene);
  model.scenes.push_back(gscene);
  model.defaultScene = 0;

  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false, /*writeBinary=*/true))
    return InternalError("SceneGlb: tinygltf could not serialise the model");
  return stream.str();
}

Status WriteSceneGlb(const Scene& scene, const std::string& path) {
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".glb") != 0)
    return InvalidArgumentError(path + ": the scene must be written as .glb");
  StatusOr<std::string> glb = SceneGlb(scene);
  if (!glb.ok()) return Status(glb.status().code(), path + ": " + glb.status().message());
  return WriteFileAtomically(path, *glb);
}

}  // namespace radiopt
