// glTF model pieces shared by the writers of output/ (internal/gltf_model.h).
#include "radiopt/output/internal/gltf_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace radiopt {
namespace output_internal {
namespace {

constexpr char kExtLights[] = "KHR_lights_punctual";

// The rotation that turns −Z onto `direction`.
Eigen::Quaterniond AimMinusZ(const Vec3& direction) {
  return Eigen::Quaterniond::FromTwoVectors(Vec3(0, 0, -1), direction.normalized());
}

}  // namespace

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

void AddLightNodes(const Scene& scene, tinygltf::Model* model_out, tinygltf::Scene* gscene_out) {
  tinygltf::Model& model = *model_out;
  tinygltf::Scene& gscene = *gscene_out;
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
}

}  // namespace output_internal
}  // namespace radiopt
