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
#include "radiopt/output/rasterizer.h"

namespace radiopt {
namespace {

constexpr char kExtLights[] = "KHR_lights_punctual";
constexpr char kExtUnlit[] = "KHR_materials_unlit";

// Appends float data to buffer 0 and returns the accessor index.
int AddFloatAccessor(const std::vector<float>& data, int components, bool with_bounds,
                     tinygltf::Model* model) {
  tinygltf::Buffer& buffer = model->buffers[0];
  while (buffer.data.size() % 4 != 0) buffer.data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.data.size();
  view.byteLength = data.size() * sizeof(float);
  view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
  const size_t offset = buffer.data.size();
  buffer.data.resize(offset + view.byteLength);
  std::memcpy(buffer.data.data() + offset, data.data(), view.byteLength);
  model->bufferViews.push_back(view);

  tinygltf::Accessor accessor;
  accessor.bufferView = static_cast<int>(model->bufferViews.size()) - 1;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.count = data.size() / components;
  accessor.type = components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_SCALAR;
  if (with_bounds) {  // POSITION must carry min and max.
    accessor.minValues.assign(components, std::numeric_limits<double>::infinity());
    accessor.maxValues.assign(components, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < data.size(); ++i) {
      const int c = static_cast<int>(i % components);
      accessor.minValues[c] = std::min(accessor.minValues[c], static_cast<double>(data[i]));
      accessor.maxValues[c] = std::max(accessor.maxValues[c], static_cast<double>(data[i]));
    }
  }
  model->accessors.push_back(accessor);
  return static_cast<int>(model->accessors.size()) - 1;
}

// The rotation that turns −Z onto `direction`.
Eigen::Quaterniond AimMinusZ(const Vec3& direction) {
  return Eigen::Quaterniond::FromTwoVectors(Vec3(0, 0, -1), direction.normalized());
}

}  // namespace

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

  if (!scene.lights.empty()) model.extensionsUsed.push_back(kExtLights);
  for (const Light& l : scene.lights) {
    tinygltf::Light gl;
    gl.name = l.name;
    gl.color = {l.color[0], l.color[1], l.color[2]};
    gl.intensity = l.OnAxisIntensityCd();
    tinygltf::Node node;
    node.name = l.name;
    node.translation = {l.position_m.x(), l.position_m.y(), l.position_m.z()};
    if (l.type == LightType::kSpot) {
      gl.type = "spot";
      if (l.exponent > 0.0) {
        gl.spot.outerConeAngle = std::acos(std::pow(0.1, 1.0 / l.exponent));
        gl.spot.innerConeAngle =
            std::min(std::acos(std::pow(0.9, 1.0 / l.exponent)), 0.999 * gl.spot.outerConeAngle);
      } else {
        gl.spot.innerConeAngle = 0.0;
        gl.spot.outerConeAngle = kPi / 2;
      }
      const Eigen::Quaterniond q = AimMinusZ(l.direction);
      node.rotation = {q.x(), q.y(), q.z(), q.w()};
      tinygltf::Value::Object radiopt;
      radiopt["exponent"] = tinygltf::Value(l.exponent);
      tinygltf::Value::Object extras;
      extras["radiopt"] = tinygltf::Value(radiopt);
      node.extras = tinygltf::Value(extras);
    } else {
      gl.type = "point";
    }
    model.lights.push_back(gl);
    tinygltf::Value::Object ext;
    ext["light"] = tinygltf::Value(static_cast<int>(model.lights.size()) - 1);
    node.extensions[kExtLights] = tinygltf::Value(ext);
    model.nodes.push_back(node);
    gscene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }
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
