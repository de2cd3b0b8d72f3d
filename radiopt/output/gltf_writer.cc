#include "radiopt/output/gltf_writer.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/internal/gltf_file_system.h"

namespace radiopt {
namespace {

using Mat4 = Eigen::Matrix4d;

constexpr char kExtLights[] = "KHR_lights_punctual";
constexpr char kExtEmissiveStrength[] = "KHR_materials_emissive_strength";

std::string Label(const char* kind, size_t index, const std::string& name) {
  std::string s = std::string(kind) + " " + std::to_string(index);
  if (!name.empty()) s += " '" + name + "'";
  return s;
}

// ------------------------------------------------------------- Loading.

// Images are not decoded; their encoded bytes are kept so that the output
// can embed them (the output must not depend on files beside the input).
using ImageBytes = std::map<int, std::vector<unsigned char>>;
bool KeepImageBytes(tinygltf::Image*, const int index, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void* user) {
  auto* images = static_cast<ImageBytes*>(user);
  (*images)[index].assign(bytes, bytes + size);
  return true;
}
// Keeps every image's URI (or buffer view) as it is in the model.
bool WriteNoImage(const std::string*, const std::string*, const tinygltf::Image*, bool,
                  std::string*, void*) {
  return false;
}

std::string SniffMimeType(const std::vector<unsigned char>& b, const std::string& given) {
  if (b.size() >= 8 && std::memcmp(b.data(), "\x89PNG", 4) == 0) return "image/png";
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 &&
      std::memcmp(b.data() + 8, "WEBP", 4) == 0)
    return "image/webp";
  return given.empty() ? "application/octet-stream" : given;
}

Status LoadModel(const std::string& path, tinygltf::Model* model, ImageBytes* images) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return NotFoundError(path + ": file not found");
  RADIOPT_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(path));
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  tinygltf::TinyGLTF loader;
  // The reader's file-system rules: external files only from beside the
  // glTF, no URI expansion, no writes.
  GltfFileSystem file_system(base_dir);
  loader.SetFsCallbacks(file_system.callbacks());
  loader.SetImageLoader(&KeepImageBytes, images);
  std::string err, warn;
  bool ok = false;
  try {
    const auto size = static_cast<unsigned int>(bytes.size());
    ok = bytes.compare(0, 4, "glTF") == 0
             ? loader.LoadBinaryFromMemory(model, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           size, base_dir)
             : loader.LoadASCIIFromString(model, &err, &warn, bytes.data(), size, base_dir);
  } catch (const std::exception& e) {
    ok = false;
    err += e.what();
  }
  if (!ok)
    return InvalidArgumentError(
        path + ": cannot load the glTF: " + (err.empty() ? std::string("no reason given") : err));
  return OkStatus();
}

// Moves the bytes of images that had a URI into a buffer of their own, so
// that the written file is self-contained.
void EmbedImages(const ImageBytes& images, tinygltf::Model* model) {
  tinygltf::Buffer buffer;
  buffer.name = "radiopt_images";
  const int buffer_index = static_cast<int>(model->buffers.size());
  for (const auto& [index, bytes] : images) {
    if (index < 0 || index >= static_cast<int>(model->images.size())) continue;
    tinygltf::Image& image = model->images[index];
    if (image.bufferView >= 0 || bytes.empty()) continue;
    while (buffer.data.size() % 4 != 0) buffer.data.push_back(0);  // glTF alignment.
    tinygltf::BufferView view;
    view.buffer = buffer_index;
    view.byteOffset = buffer.data.size();
    view.byteLength = bytes.size();
    buffer.data.insert(buffer.data.end(), bytes.begin(), bytes.end());
    image.bufferView = static_cast<int>(model->bufferViews.size());
    model->bufferViews.push_back(view);
    image.mimeType = SniffMimeType(bytes, image.mimeType);
    image.uri.clear();
  }
  if (!buffer.data.empty()) model->buffers.push_back(std::move(buffer));
}

// ------------------------------------------------------------- Transforms.

Mat4 LocalMatrix(const tinygltf::Node& node) {
  Mat4 m = Mat4::Identity();
  if (node.matrix.size() == 16) return Eigen::Map<const Mat4>(node.matrix.data());
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (node.rotation.size() == 4)
    q = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2])
            .normalized();
  Vec3 s = Vec3::Ones(), t = Vec3::Zero();
  if (node.scale.size() == 3) s = Vec3(node.scale[0], node.scale[1], node.scale[2]);
  if (node.translation.size() == 3)
    t = Vec3(node.translation[0], node.translation[1], node.translation[2]);
  m.block<3, 3>(0, 0) = q.toRotationMatrix() * s.asDiagonal();
  m.block<3, 1>(0, 3) = t;
  return m;
}

// World matrices of every node's PARENT (identity for roots), composed the
// way the reader composes them (world = parent_world × local).
std::vector<Mat4> ParentWorldMatrices(const tinygltf::Model& model) {
  const int n = static_cast<int>(model.nodes.size());
  std::vector<int> parent(n, -1);
  for (int i = 0; i < n; ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && c < n) parent[c] = i;
  std::vector<Mat4> world(n), parent_world(n, Mat4::Identity());
  std::vector<int> state(n, 0);  // 0 new, 1 in progress, 2 done.
  for (int start = 0; start < n; ++start) {
    // Walk up to the first finished ancestor (or a root), then down.
    std::vector<int> chain;
    for (int i = start; i >= 0 && state[i] == 0; i = parent[i]) {
      state[i] = 1;
      chain.push_back(i);
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int p = parent[*it];
      parent_world[*it] = (p >= 0 && state[p] == 2) ? world[p] : Mat4::Identity();
      world[*it] = parent_world[*it] * LocalMatrix(model.nodes[*it]);
      state[*it] = 2;
    }
  }
  return parent_world;
}

// Turns `node` so that its world −Z points along `direction` (unit), as the
// header describes.
Status AimNode(tinygltf::Node* node, const Mat4& parent_world, const Vec3& direction,
               const std::string& where) {
  const Mat3 p = parent_world.block<3, 3>(0, 0);
  if (!(std::abs(p.determinant()) > 1e-300))
    return InvalidArgumentError(where + ": the parent transform is singular; cannot aim the light");
  const Vec3 local_direction = (p.inverse() * direction).normalized();
  const Vec3 minus_z(0, 0, -1);
  if (node->matrix.size() == 16) {
    Mat4 m = Eigen::Map<const Mat4>(node->matrix.data());
    const Mat3 linear = m.block<3, 3>(0, 0);
    const Vec3 scale = linear.colwise().norm();
    const Mat3 rotation = linear * scale.cwiseInverse().asDiagonal();
    const bool is_trs = scale.minCoeff() > 0.0 &&
                        (rotation.transpose() * rotation - Mat3::Identity()).norm() < 1e-9 &&
                        rotation.determinant() > 0.0;
    if (!is_trs) {
      // Shear or mirror: TRS cannot hold it, so turn inside the matrix.
      if (!(std::abs(linear.determinant()) > 1e-300))
        return InvalidArgumentError(where + ": the node's matrix is singular");
      const Vec3 axis = (linear.inverse() * local_direction).normalized();
      m.block<3, 3>(0, 0) =
          linear * Eigen::Quaterniond::FromTwoVectors(minus_z, axis).toRotationMatrix();
      node->matrix.assign(m.data(), m.data() + 16);
      return OkStatus();
    }
    const Eigen::Quaterniond q(rotation);
    node->translation = {m(0, 3), m(1, 3), m(2, 3)};
    node->rotation = {q.x(), q.y(), q.z(), q.w()};
    node->scale = {scale[0], scale[1], scale[2]};
    node->matrix.clear();
  }
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (node->rotation.size() == 4)
    q = Eigen::Quaterniond(node->rotation[3], node->rotation[0], node->rotation[1],
                           node->rotation[2])
            .normalized();
  // A negative z scale flips the local −Z axis.
  const double scale_z = node->scale.size() == 3 ? node->scale[2] : 1.0;
  const Vec3 wanted = scale_z < 0.0 ? -local_direction : local_direction;
  const Eigen::Quaterniond turned =
      (Eigen::Quaterniond::FromTwoVectors(q * minus_z, wanted) * q).normalized();
  node->rotation = {turned.x(), turned.y(), turned.z(), turned.w()};
  return OkStatus();
}

// Turns a photometric luminaire's node so that its world −Z is `nadir` and
// its world +X is `c0` (unit, orthogonal): the whole frame the luminaire
// was evaluated in, not only the axis. Falls back to AimNode (axis only, the
// turn about it then follows the smallest rotation) where the node's
// rotation cannot hold it: a matrix node, or a parent that shears or scales
// unevenly.
Status AimPhotometricNode(tinygltf::Node* node, const Mat4& parent_world, const Vec3& nadir,
                          const Vec3& c0, const std::string& where) {
  const Mat3 p = parent_world.block<3, 3>(0, 0);
  const Vec3 norms = p.colwise().norm();
  const double s = norms.mean();
  const bool similarity = s > 0.0 && (norms.array() - s).abs().maxCoeff() <= 1e-9 * s &&
                          ((p / s).transpose() * (p / s) - Mat3::Identity()).norm() < 1e-9 &&
                          p.determinant() > 0.0;
  const bool positive_scale =
      node->scale.size() != 3 || (node->scale[0] > 0 && node->scale[1] > 0 && node->scale[2] > 0);
  if (node->matrix.size() == 16 || !similarity || !positive_scale)
    return AimNode(node, parent_world, nadir, where);
  Mat3 world;
  world.col(0) = c0;
  world.col(1) = c0.cross(nadir);
  world.col(2) = -nadir;
  const Eigen::Quaterniond q(Mat3((p / s).transpose() * world));
  const Eigen::Quaterniond unit = q.normalized();
  node->rotation = {unit.x(), unit.y(), unit.z(), unit.w()};
  return OkStatus();
}

// ------------------------------------------------------------- Materials.

struct MaterialValues {
  Rgb reflectance = Rgb::Ones();
  Rgb luminance_cd_per_m2 = Rgb::Zero();
};

MaterialValues ValuesOf(const tinygltf::Material& m) {
  MaterialValues v;
  const std::vector<double>& base = m.pbrMetallicRoughness.baseColorFactor;
  if (base.size() >= 3) v.reflectance = Rgb(base[0], base[1], base[2]);
  double strength = 1.0;
  const auto ext = m.extensions.find(kExtEmissiveStrength);
  if (ext != m.extensions.end() && ext->second.IsObject() && ext->second.Has("emissiveStrength") &&
      ext->second.Get("emissiveStrength").IsNumber())
    strength = ext->second.Get("emissiveStrength").GetNumberAsDouble();
  if (m.emissiveFactor.size() == 3)
    v.luminance_cd_per_m2 =
        Rgb(m.emissiveFactor[0], m.emissiveFactor[1], m.emissiveFactor[2]) * strength;
  return v;
}

bool Same(const Rgb& a, const Rgb& b) {
  return ((a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300)).all();
}

void AddExtensionUsed(tinygltf::Model* model, const std::string& ext) {
  if (std::find(model->extensionsUsed.begin(), model->extensionsUsed.end(), ext) ==
      model->extensionsUsed.end())
    model->extensionsUsed.push_back(ext);
}

void WriteMaterial(const Material& m, tinygltf::Material* gm, tinygltf::Model* model) {
  const MaterialValues current = ValuesOf(*gm);
  if (!Same(current.reflectance, m.reflectance)) {
    std::vector<double>& base = gm->pbrMetallicRoughness.baseColorFactor;
    const double alpha = base.size() == 4 ? base[3] : 1.0;
    base = {m.reflectance[0], m.reflectance[1], m.reflectance[2], alpha};
  }
  if (!Same(current.luminance_cd_per_m2, m.emission_luminance_cd_per_m2)) {
    const double peak = m.emission_luminance_cd_per_m2.maxCoeff();
    if (peak > 0.0) {
      const Rgb factor = m.emission_luminance_cd_per_m2 / peak;
      gm->emissiveFactor = {factor[0], factor[1], factor[2]};
      tinygltf::Value::Object strength;
      strength["emissiveStrength"] = tinygltf::Value(peak);
      gm->extensions[kExtEmissiveStrength] = tinygltf::Value(std::move(strength));
      AddExtensionUsed(model, kExtEmissiveStrength);
    } else {
      gm->emissiveFactor = {0.0, 0.0, 0.0};
      gm->extensions.erase(kExtEmissiveStrength);
    }
  }
}

// The reader's material for primitives without one, unchanged: such
// surfaces keep having no glTF material.
bool IsUnchangedDefault(const Material& m) {
  return m.gltf_material < 0 && m.name == kDefaultMaterialName &&
         (m.reflectance == Rgb::Constant(0.5)).all() && !m.IsEmitter();
}

// ------------------------------------------------------------- Lights.

// The exponent the file implies for a spot (as the reader derives it).
double FileExponent(const tinygltf::Node& node, const tinygltf::Light& light) {
  if (node.extras.IsObject() && node.extras.Has("radiopt")) {
    const tinygltf::Value& r = node.extras.Get("radiopt");
    if (r.IsObject() && r.Has("exponent") && r.Get("exponent").IsNumber())
      return r.Get("exponent").GetNumberAsDouble();
  }
  const double half_angle_rad = 0.5 * (light.spot.innerConeAngle + light.spot.outerConeAngle);
  return std::log(0.5) / std::log(std::cos(half_angle_rad));
}

void SetRadioptExtra(tinygltf::Node* node, const char* key, double value) {
  tinygltf::Value::Object extras;
  if (node->extras.IsObject()) extras = node->extras.Get<tinygltf::Value::Object>();
  tinygltf::Value::Object radiopt;
  const auto it = extras.find("radiopt");
  if (it != extras.end() && it->second.IsObject())
    radiopt = it->second.Get<tinygltf::Value::Object>();
  radiopt[key] = tinygltf::Value(value);
  extras["radiopt"] = tinygltf::Value(std::move(radiopt));
  node->extras = tinygltf::Value(std::move(extras));
}

void SetExponentExtras(tinygltf::Node* node, double exponent) {
  SetRadioptExtra(node, "exponent", exponent);
}

// Cone angles where cos^n θ falls to 0.9 and 0.1 of the on-axis intensity,
// the convention of testdata/generate_testdata.py, for other viewers.
void SetCones(double exponent, tinygltf::SpotLight* spot) {
  if (!(exponent > 0.0)) {
    spot->innerConeAngle = 0.0;
    spot->outerConeAngle = kPi / 2;
    return;
  }
  spot->outerConeAngle = std::acos(std::pow(0.1, 1.0 / exponent));
  spot->innerConeAngle =
      std::min(std::acos(std::pow(0.9, 1.0 / exponent)), 0.999 * spot->outerConeAngle);
}

int LightOfNode(const tinygltf::Node& node) {
  const auto ext = node.extensions.find(kExtLights);
  if (ext == node.extensions.end() || !ext->second.IsObject() || !ext->second.Has("light") ||
      !ext->second.Get("light").IsInt())
    return -1;
  return ext->second.Get("light").GetNumberAsInt();
}

void SetLightOfNode(tinygltf::Node* node, int light) {
  tinygltf::Value::Object ext;
  const auto it = node->extensions.find(kExtLights);
  if (it != node->extensions.end() && it->second.IsObject())
    ext = it->second.Get<tinygltf::Value::Object>();
  ext["light"] = tinygltf::Value(light);
  node->extensions[kExtLights] = tinygltf::Value(std::move(ext));
}

// ------------------------------------------------------------- Writer.

class Updater {
 public:
  Updater(std::string path, const Scene& scene, tinygltf::Model* model)
      : path_(std::move(path)), scene_(scene), model_(*model) {}

  Status Run() {
    RADIOPT_RETURN_IF_ERROR(CheckScene());
    WriteMaterials();
    return WriteLights();
  }

 private:
  Status CheckScene() {
    std::vector<std::string> problems;
    const int nodes = static_cast<int>(model_.nodes.size());
    for (const Surface& s : scene_.surfaces) {
      if (s.gltf_node < 0) continue;
      const std::string where = "surface '" + s.name + "'";
      if (s.gltf_node >= nodes) {
        problems.push_back(where + ": glTF node " + std::to_string(s.gltf_node) +
                           " does not exist (the file has " + std::to_string(nodes) + " nodes)");
        continue;
      }
      const tinygltf::Node& node = model_.nodes[s.gltf_node];
      const std::string node_label = Label("node", s.gltf_node, node.name);
      if (node.mesh < 0 || node.mesh >= static_cast<int>(model_.meshes.size())) {
        problems.push_back(where + ": " + node_label + " has no mesh");
        continue;
      }
      // The reader names a node's surfaces by the node (else its mesh, else
      // "node N"), adding "/Material", "[instance]", " (node N)" or
      // " (back)" (gltf_reader.h): the name must start with the node's.
      std::string name = node.name.empty() ? model_.meshes[node.mesh].name : node.name;
      if (name.empty()) name = "node " + std::to_string(s.gltf_node);
      if (s.name.compare(0, name.size(), name) != 0)
        problems.push_back(where + ": " + node_label + " names another surface");
      if (s.material < 0 || s.material >= static_cast<int>(scene_.materials.size()))
        problems.push_back(where + ": material " + std::to_string(s.material) +
                           " does not exist in the scene");
    }
    for (const Light& l : scene_.lights) {
      if (l.gltf_node < 0) continue;
      const std::string where = "light '" + l.name + "'";
      if (l.gltf_node >= nodes || l.gltf_light < 0 ||
          l.gltf_light >= static_cast<int>(model_.lights.size())) {
        problems.push_back(where + ": glTF node " + std::to_string(l.gltf_node) + " / light " +
                           std::to_string(l.gltf_light) + " does not exist");
        continue;
      }
      const tinygltf::Node& node = model_.nodes[l.gltf_node];
      if (LightOfNode(node) != l.gltf_light)
        problems.push_back(where + ": " + Label("node", l.gltf_node, node.name) +
                           " does not hold light " + std::to_string(l.gltf_light));
      const std::string& name = node.name.empty() ? model_.lights[l.gltf_light].name : node.name;
      if (name != l.name)
        problems.push_back(where + ": " + Label("node", l.gltf_node, node.name) +
                           " names another light");
      if (l.type == LightType::kSpot && !(l.direction.norm() > 1e-12 && l.direction.allFinite()))
        problems.push_back(where + ": the direction is zero or not finite");
    }
    for (const Material& m : scene_.materials)
      if (m.gltf_material >= static_cast<int>(model_.materials.size()))
        problems.push_back("material '" + m.name + "': glTF material " +
                           std::to_string(m.gltf_material) + " does not exist");
    if (problems.empty()) return OkStatus();
    std::string message;
    for (const std::string& p : problems)
      message +=
          (message.empty() ? "" : "\n") + path_ + ": the scene does not match the file: " + p;
    return InvalidArgumentError(message);
  }

  void WriteMaterials() {
    const int count = static_cast<int>(scene_.materials.size());
    std::vector<bool> used(count, false);
    for (const Surface& s : scene_.surfaces)
      if (s.gltf_node >= 0) used[s.material] = true;
    // Lowest Scene index first: the materials the reader made keep their glTF
    // slots, and copies that Apply appended get new ones.
    constexpr int kUnassigned = -2;
    std::vector<int> gltf_of(count, kUnassigned);
    std::set<int> claimed;
    for (int m = 0; m < count; ++m) {
      const int g = scene_.materials[m].gltf_material;
      if (used[m] && g >= 0 && claimed.insert(g).second) gltf_of[m] = g;
    }
    std::map<int, int> mesh_users;
    for (const tinygltf::Node& node : model_.nodes)
      if (node.mesh >= 0) ++mesh_users[node.mesh];
    std::set<std::string> names;
    for (const tinygltf::Material& gm : model_.materials) names.insert(gm.name);

    for (const Surface& s : scene_.surfaces) {
      if (s.gltf_node < 0) continue;
      tinygltf::Node& node = model_.nodes[s.gltf_node];
      const int current = model_.meshes[node.mesh].primitives.empty()
                              ? -1
                              : model_.meshes[node.mesh].primitives[0].material;
      const Material& material = scene_.materials[s.material];
      if (gltf_of[s.material] == kUnassigned) {
        if (IsUnchangedDefault(material)) {
          gltf_of[s.material] = -1;
        } else if (current >= 0 && claimed.insert(current).second) {
          // The surface's own glTF material, which no Scene material in use
          // claims any more: reuse it rather than leave it orphaned.
          gltf_of[s.material] = current;
        } else {
          tinygltf::Material gm;
          if (current >= 0) {
            gm = model_.materials[current];
          } else {
            gm.pbrMetallicRoughness.metallicFactor = 0.0;
            gm.pbrMetallicRoughness.roughnessFactor = 1.0;
          }
          gm.name = material.name.empty() || names.count(material.name)
                        ? (material.name.empty() ? s.name : material.name) + " (" + s.name + ")"
                        : material.name;
          names.insert(gm.name);
          gltf_of[s.material] = static_cast<int>(model_.materials.size());
          model_.materials.push_back(std::move(gm));
        }
      }
      const int wanted = gltf_of[s.material];
      bool repoint = false;
      for (const tinygltf::Primitive& p : model_.meshes[node.mesh].primitives)
        repoint |= p.material != wanted;
      if (!repoint) continue;
      if (mesh_users[node.mesh] > 1) {
        // Other nodes keep the shared mesh and their material.
        --mesh_users[node.mesh];
        tinygltf::Mesh copy = model_.meshes[node.mesh];
        copy.name = (copy.name.empty() ? s.name : copy.name) + " (" + s.name + ")";
        node.mesh = static_cast<int>(model_.meshes.size());
        mesh_users[node.mesh] = 1;
        model_.meshes.push_back(std::move(copy));
      }
      for (tinygltf::Primitive& p : model_.meshes[node.mesh].primitives) p.material = wanted;
    }
    for (int m = 0; m < count; ++m)
      if (used[m] && gltf_of[m] >= 0)
        WriteMaterial(scene_.materials[m], &model_.materials[gltf_of[m]], &model_);
  }

  Status WriteLights() {
    const std::vector<Mat4> parent_world = ParentWorldMatrices(model_);
    std::set<int> claimed;
    for (const Light& l : scene_.lights) {
      if (l.gltf_node < 0) continue;
      tinygltf::Node& node = model_.nodes[l.gltf_node];
      const std::string where = path_ + ": " + Label("node", l.gltf_node, node.name);
      int index = l.gltf_light;
      if (!claimed.insert(index).second) {
        // A light shared by two nodes: this node gets a copy of its own.
        index = static_cast<int>(model_.lights.size());
        model_.lights.push_back(model_.lights[l.gltf_light]);
        SetLightOfNode(&node, index);
      }
      tinygltf::Light& gl = model_.lights[index];
      gl.intensity = l.OnAxisIntensityCd();
      if (l.type == LightType::kPhotometric && l.photometry) {
        // `intensity` stays the rated multiplier; the dimming (flux / rated
        // flux) goes in extras.radiopt.dimming, the photometry extras stay.
        gl.intensity = PhotometricMultiplier(l);  // The tilt factor is the reader's.
        SetRadioptExtra(&node, "dimming",
                        l.rated_flux_lm > 0.0 ? l.flux_lm / l.rated_flux_lm : 0.0);
        const Mat4 world = parent_world[l.gltf_node] * LocalMatrix(node);
        const Vec3 current = (world.block<3, 3>(0, 0) * Vec3(0, 0, -1)).normalized();
        if ((current - l.direction.normalized()).norm() > 1e-14) {
          Vec3 c0, c90;
          PhotometricFrame(l.direction.normalized(), l.photometry_c0, &c0, &c90);
          RADIOPT_RETURN_IF_ERROR(AimPhotometricNode(&node, parent_world[l.gltf_node],
                                                     l.direction.normalized(), c0, where));
        }
        continue;
      }
      if (l.type != LightType::kSpot) continue;
      const double file_exponent = FileExponent(node, gl);
      if (!(std::abs(file_exponent - l.exponent) <= 1e-12 * std::max(1.0, l.exponent)))
        SetCones(l.exponent, &gl.spot);
      SetExponentExtras(&node, l.exponent);

      const Mat4 world = parent_world[l.gltf_node] * LocalMatrix(node);
      const Vec3 current = (world.block<3, 3>(0, 0) * Vec3(0, 0, -1)).normalized();
      const Vec3 wanted = l.direction.normalized();
      if ((current - wanted).norm() > 1e-14)
        RADIOPT_RETURN_IF_ERROR(AimNode(&node, parent_world[l.gltf_node], wanted, where));
    }
    return OkStatus();
  }

  std::string path_;
  const Scene& scene_;
  tinygltf::Model& model_;
};

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

// The IES / EULUMDAT files photometric lights name go beside the output, at
// the relative path the glTF gives, so the written glTF reads as it is.
Status CopyPhotometryFiles(const Scene& scene, const std::string& output_path) {
  const std::filesystem::path out_dir = std::filesystem::path(output_path).parent_path();
  for (const Light& l : scene.lights) {
    if (l.type != LightType::kPhotometric || !l.photometry || l.photometry_file.empty()) continue;
    const std::filesystem::path target = out_dir / l.photometry_file;
    std::error_code ec;
    if (std::filesystem::equivalent(l.photometry->source, target, ec)) continue;
    RADIOPT_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(l.photometry->source));
    if (!target.parent_path().empty())
      RADIOPT_RETURN_IF_ERROR(MakeDirectories(target.parent_path().string()));
    RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(target.string(), bytes));
  }
  return OkStatus();
}

Status WriteOptimizedGltf(const std::string& input_path, const Scene& optimized,
                          const std::string& output_path) {
  const std::string ext = LowerExtension(output_path);
  if (ext != ".gltf" && ext != ".glb")
    return InvalidArgumentError(output_path + ": the output must end in .gltf or .glb");
  std::error_code ec;
  const auto in = std::filesystem::weakly_canonical(input_path, ec);
  const auto out = std::filesystem::weakly_canonical(output_path, ec);
  if (in == out || std::filesystem::equivalent(input_path, output_path, ec))
    return InvalidArgumentError(output_path +
                                ": is the input file; radiopt never overwrites "
                                "its input");

  tinygltf::Model model;
  ImageBytes images;
  RADIOPT_RETURN_IF_ERROR(LoadModel(input_path, &model, &images));
  RADIOPT_RETURN_IF_ERROR(Updater(input_path, optimized, &model).Run());
  EmbedImages(images, &model);
  // Buffers are written from their data: a cleared URI makes the .glb
  // writer put buffer 0 in the BIN chunk and the .gltf writer embed all.
  for (tinygltf::Buffer& b : model.buffers) b.uri.clear();

  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(&WriteNoImage, nullptr);
  std::ostringstream stream;
  const bool binary = ext == ".glb";
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/true, binary))
    return InternalError(output_path + ": tinygltf could not serialise the model");
  RADIOPT_RETURN_IF_ERROR(CopyPhotometryFiles(optimized, output_path));
  return WriteFileAtomically(output_path, stream.str());
}

}  // namespace radiopt
