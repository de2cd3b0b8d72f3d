#include "radiopt/output/baked_gltf.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/output/internal/gltf_model.h"
#include "radiopt/output/rasterizer.h"

namespace radiopt {
namespace {

constexpr char kExtUnlit[] = "KHR_materials_unlit";

}  // namespace

using output_internal::AddFloatAccessor;
using output_internal::AddLightNodes;

StatusOr<std::string> BakedGlb(const RadiositySolution& solution, const BakedGltfOptions& options) {
  RADIOPT_ASSIGN_OR_RETURN(ToneMapper mapper, ToneMapper::ForSolution(solution, options.tone_map));
  const Scene& scene = solution.scene();
  const ElementForest& forest = solution.forest();
  const std::vector<int>& leaves = solution.transport().leaves();
  const Eigen::MatrixX3d luminance = LeafLuminanceCdPerM2(solution);
  std::vector<std::array<Eigen::Array3d, 3>> corners;
  if (options.smooth_shading) corners = SmoothLeafCornerValues(solution, luminance);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "radiopt baked radiosity";
  model.buffers.resize(1);
  model.buffers[0].name = "radiopt_baked";
  model.extensionsUsed.push_back(kExtUnlit);

  tinygltf::Material material;
  material.name = "baked_unlit";
  material.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  material.extensions[kExtUnlit] = tinygltf::Value(tinygltf::Value::Object());
  model.materials.push_back(material);

  tinygltf::Scene gscene;
  gscene.name = "radiopt";
  std::vector<std::vector<int>> slots_of_surface(scene.surfaces.size());
  for (size_t s = 0; s < leaves.size(); ++s)
    slots_of_surface[forest[leaves[s]].surface].push_back(static_cast<int>(s));
  for (size_t surface = 0; surface < scene.surfaces.size(); ++surface) {
    const std::vector<int>& slots = slots_of_surface[surface];
    if (slots.empty()) continue;
    std::vector<float> positions, normals, colours;
    positions.reserve(slots.size() * 9);
    normals.reserve(slots.size() * 9);
    colours.reserve(slots.size() * 9);
    for (int s : slots) {
      const Element& e = forest[leaves[s]];
      for (int k = 0; k < 3; ++k) {
        const Rgb value =
            options.smooth_shading ? Rgb(corners[s][k]) : Rgb(luminance.row(s).transpose().array());
        const Rgb display = mapper.MapLinear(value);
        for (int c = 0; c < 3; ++c) {
          positions.push_back(static_cast<float>(e.triangle.vertex(k)[c]));
          normals.push_back(static_cast<float>(e.unit_normal[c]));
          colours.push_back(static_cast<float>(display[c]));
        }
      }
    }
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = 0;
    primitive.attributes["POSITION"] = AddFloatAccessor(positions, 3, true, &model);
    primitive.attributes["NORMAL"] = AddFloatAccessor(normals, 3, false, &model);
    primitive.attributes["COLOR_0"] = AddFloatAccessor(colours, 3, false, &model);
    tinygltf::Mesh mesh;
    mesh.name = scene.surfaces[surface].name;
    mesh.primitives.push_back(primitive);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = scene.surfaces[surface].name;
    node.mesh = static_cast<int>(model.meshes.size()) - 1;
    model.nodes.push_back(node);
    gscene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }

  AddLightNodes(scene, &model, &gscene);
  model.scenes.push_back(gscene);
  model.defaultScene = 0;

  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false, /*writeBinary=*/true))
    return InternalError("BakedGlb: tinygltf could not serialise the model");
  return stream.str();
}

Status WriteBakedGlb(const RadiositySolution& solution, const std::string& path,
                     const BakedGltfOptions& options) {
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".glb") != 0)
    return InvalidArgumentError(path + ": a baked glTF must be written as .glb");
  StatusOr<std::string> glb = BakedGlb(solution, options);
  if (!glb.ok()) return Status(glb.status().code(), path + ": " + glb.status().message());
  return WriteFileAtomically(path, *glb);
}

}  // namespace radiopt
