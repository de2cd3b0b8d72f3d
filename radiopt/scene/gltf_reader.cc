#include "radiopt/scene/gltf_reader.h"

#include <stb_image.h>
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "radiopt/base/error_list.h"
#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/scene/coplanar_overlap.h"
#include "radiopt/scene/internal/gltf_file_system.h"

namespace radiopt {
namespace {

using Mat4 = Eigen::Matrix4d;

constexpr char kExtLights[] = "KHR_lights_punctual";
constexpr char kExtEmissiveStrength[] = "KHR_materials_emissive_strength";
// 2^28 texels (16384 x 16384), 1 GiB as RGBA.
constexpr int64_t kMaxTexels = int64_t{1} << 28;
constexpr char kExtMeshQuantization[] = "KHR_mesh_quantization";
constexpr char kExtGpuInstancing[] = "EXT_mesh_gpu_instancing";
constexpr char kExtDraco[] = "KHR_draco_mesh_compression";
constexpr char kExtMeshopt[] = "EXT_meshopt_compression";
constexpr char kExtMeshoptKhr[] = "KHR_meshopt_compression";
constexpr char kExtrasRadiopt[] = "radiopt";
constexpr char kKeyExponent[] = "exponent";
constexpr char kKeyEfficacy[] = "luminous_efficacy_lm_per_w";
constexpr char kKeyPhotometry[] = "photometry";
constexpr char kKeyDimming[] = "dimming";

// Extensions a file may *require* that radiopt reads correctly (texture
// transforms are harmless because a texture counts by its whole-image mean).
const char* const kSupportedRequiredExtensions[] = {kExtLights, kExtEmissiveStrength,
                                                    "KHR_texture_transform", kExtMeshQuantization,
                                                    kExtGpuInstancing};
// Extensions a file may *use* that radiopt reads or that cannot change its
// answer (KHR_materials_* of specular shading only; texture transforms);
// any other one gets one warning.
const char* const kUnderstoodExtensions[] = {
    kExtLights,           kExtEmissiveStrength,      "KHR_texture_transform",
    kExtMeshQuantization, kExtGpuInstancing,         "KHR_materials_specular",
    "KHR_materials_ior",  "KHR_materials_clearcoat", "KHR_materials_sheen"};

bool IsOneOf(const std::string& ext, const char* const* list, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (ext == list[i]) return true;
  return false;
}

// "node 4 'Desk'" or "node 4" when the element has no name.
std::string Label(const char* kind, size_t index, const std::string& name) {
  std::string s = std::string(kind) + " " + std::to_string(index);
  if (!name.empty()) s += " '" + name + "'";
  return s;
}

// Every problem found in one file; the reader fails once with all of them,
// NotFound when an external buffer file is missing.
class Problems : public ErrorList {
 public:
  using ErrorList::ErrorList;
  void MarkNotFound() { not_found_ = true; }
  Status ToStatus() const {
    return ErrorList::ToStatus(not_found_ ? StatusCode::kNotFound : StatusCode::kInvalidArgument);
  }

 private:
  bool not_found_ = false;
};

// ---------------------------------------------------------------- Loading.

// Decodes an image (PNG, JPEG, ... whatever stb_image reads) to 8-bit RGBA
// for the texture means; an image that cannot be decoded fails the load
// with a message naming it.
bool DecodeImage(tinygltf::Image* image, const int image_index, std::string* err, std::string*, int,
                 int, const unsigned char* bytes, int size, void*) {
  int width = 0, height = 0, channels = 0;
  // A header may declare any size; refuse what would not fit in memory
  // before stb_image allocates it.
  if (stbi_info_from_memory(bytes, size, &width, &height, &channels) != 0 &&
      static_cast<int64_t>(width) * height > kMaxTexels) {
    if (err != nullptr) {
      *err += Label("image", static_cast<size_t>(image_index), image->name) + ": " +
              std::to_string(width) + " x " + std::to_string(height) +
              " texels is more than radiopt decodes (" + std::to_string(kMaxTexels) +
              "); scale the texture down\n";
    }
    return false;
  }
  unsigned char* pixels = stbi_load_from_memory(bytes, size, &width, &height, &channels, 4);
  if (pixels == nullptr) {
    if (err != nullptr) {
      *err += Label("image", static_cast<size_t>(image_index), image->name) +
              ": cannot decode the texture (" + stbi_failure_reason() +
              "); radiopt reads PNG and JPEG images\n";
    }
    return false;
  }
  image->width = width;
  image->height = height;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(pixels, pixels + static_cast<size_t>(width) * height * 4);
  stbi_image_free(pixels);
  return true;
}

// The sRGB transfer function's inverse (IEC 61966-2-1), for 8-bit values.
double SrgbToLinear(unsigned char value) {
  const double c = value / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Mean linear RGB of every texel of a decoded image (alpha ignored).
Rgb MeanLinearColour(const tinygltf::Image& image) {
  double table[256];
  for (int v = 0; v < 256; ++v) table[v] = SrgbToLinear(static_cast<unsigned char>(v));
  Rgb sum = Rgb::Zero();
  const size_t texels = static_cast<size_t>(image.width) * image.height;
  for (size_t t = 0; t < texels; ++t)
    for (int c = 0; c < 3; ++c) sum[c] += table[image.image[4 * t + c]];
  return texels > 0 ? Rgb(sum / static_cast<double>(texels)) : Rgb(Rgb::Zero());
}

uint32_t ReadU32(const std::vector<unsigned char>& bytes, size_t offset) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + offset, 4);  // GLB is little-endian, as is x86/ARM.
  return v;
}

// Checks the GLB container completely before tinygltf sees it: tinygltf 2.7
// checks the BIN chunk against the declared length but not its 8-byte header,
// so a truncated file could make it read past the end.
void CheckGlbContainer(const std::vector<unsigned char>& bytes, Problems* problems) {
  const size_t size = bytes.size();
  if (size < 12) {
    problems->AddFileLevel("truncated .glb: the file has " + std::to_string(size) +
                           " bytes, fewer than the 12-byte GLB header");
    return;
  }
  const uint32_t version = ReadU32(bytes, 4);
  const uint32_t length = ReadU32(bytes, 8);
  if (version != 2) {
    problems->AddFileLevel("GLB version " + std::to_string(version) + " is not supported; only 2");
    return;
  }
  if (length != size) {
    problems->AddFileLevel(std::string(length > size ? "truncated .glb: " : "malformed .glb: ") +
                           "the header declares " + std::to_string(length) +
                           " bytes but the file has " + std::to_string(size));
    return;
  }
  size_t offset = 12;
  for (int chunk = 0; offset < size; ++chunk) {
    if (size - offset < 8) {
      problems->AddFileLevel("truncated .glb: chunk " + std::to_string(chunk) +
                             " header needs 8 bytes but only " + std::to_string(size - offset) +
                             " remain");
      return;
    }
    const uint32_t chunk_length = ReadU32(bytes, offset);
    const uint32_t chunk_type = ReadU32(bytes, offset + 4);
    if (chunk == 0 && chunk_type != 0x4E4F534Au) {
      problems->AddFileLevel("malformed .glb: the first chunk is not JSON");
      return;
    }
    if (chunk_length > size - offset - 8) {
      problems->AddFileLevel("truncated .glb: chunk " + std::to_string(chunk) + " declares " +
                             std::to_string(chunk_length) + " bytes but only " +
                             std::to_string(size - offset - 8) + " remain");
      return;
    }
    offset += 8 + size_t{chunk_length};
  }
}

bool IsCompression(const std::string& ext) {
  return ext == kExtDraco || ext == kExtMeshopt || ext == kExtMeshoptKhr;
}

std::string CompressionMessage(const std::string& ext) {
  return "the file uses " + ext + " (" + (ext == kExtDraco ? "Draco" : "meshoptimizer") +
         "-compressed meshes), which radiopt cannot decode: export it again without "
         "compression (Blender: File > Export > glTF 2.0, Data > Compression off; "
         "gltfpack: without -c/-cc; gltf-transform: `gltf-transform copy in.glb out.glb` writes "
         "plain buffers)";
}

// Compression extensions named in extensionsUsed or extensionsRequired of
// the JSON (a .gltf, or a .glb's first chunk), looked for before tinygltf,
// which fails on compressed accessors with a message that says nothing
// about compression.
std::set<std::string> CompressionExtensions(const std::vector<unsigned char>& bytes, bool binary) {
  std::set<std::string> found;
  size_t begin = 0, length = bytes.size();
  if (binary) {
    if (bytes.size() < 20) return found;
    begin = 20;
    length = std::min<size_t>(ReadU32(bytes, 12), bytes.size() - 20);
  }
  const StatusOr<nlohmann::json> parsed =
      ParseJson(std::string_view(reinterpret_cast<const char*>(bytes.data()) + begin, length), "");
  if (!parsed.ok() || !parsed->is_object()) return found;
  const nlohmann::json& doc = *parsed;
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_array()) continue;
    for (const nlohmann::json& e : *it)
      if (e.is_string() && IsCompression(e.get<std::string>())) found.insert(e.get<std::string>());
  }
  return found;
}

// Loads the model with tinygltf; false (with problems recorded) on failure.
bool LoadModel(const std::string& path, const std::vector<unsigned char>& bytes,
               tinygltf::Model* model, Problems* problems) {
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) {
    CheckGlbContainer(bytes, problems);
    if (!problems->empty()) return false;
  } else if (bytes.empty()) {
    problems->AddFileLevel("the file is empty; expected glTF JSON or a .glb");
    return false;
  }
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
    problems->AddFileLevel("the file is larger than 4 GiB");
    return false;
  }
  const std::set<std::string> compression = CompressionExtensions(bytes, binary);
  for (const std::string& ext : compression) problems->AddFileLevel(CompressionMessage(ext));
  if (!compression.empty()) return false;

  GltfFileSystem file_system(std::filesystem::path(path).parent_path().string());
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(file_system.callbacks());
  loader.SetImageLoader(&DecodeImage, nullptr);

  std::string err, warn;
  bool ok = false;
  try {
    const auto length = static_cast<unsigned int>(bytes.size());
    ok = binary ? loader.LoadBinaryFromMemory(model, &err, &warn, bytes.data(), length,
                                              file_system.base_dir())
                : loader.LoadASCIIFromString(model, &err, &warn,
                                             reinterpret_cast<const char*>(bytes.data()), length,
                                             file_system.base_dir());
  } catch (const std::exception& e) {
    ok = false;
    err += e.what();
  }

  // tinygltf reports problems in `err` even when it returns true (e.g. a
  // baseColorFactor of the wrong length is dropped); all of them are errors.
  std::istringstream err_lines(err);
  for (std::string line; std::getline(err_lines, line);) {
    if (line.empty()) continue;
    const std::string kNotFound = "File not found : ";
    if (line.compare(0, kNotFound.size(), kNotFound) == 0) {
      const std::string uri = line.substr(kNotFound.size());
      const std::filesystem::path uri_path(uri);
      bool escapes = uri_path.is_absolute();
      for (const auto& part : uri_path) escapes |= part == "..";
      if (escapes) {
        problems->AddFileLevel("external buffer '" + uri +
                               "' is outside the glTF's folder; radiopt reads external files "
                               "only from beside the glTF or below it");
        continue;
      }
      problems->MarkNotFound();
      problems->AddFileLevel("external buffer file '" + uri + "' not found (looked in '" +
                             (file_system.base_dir().empty() ? "." : file_system.base_dir()) +
                             "')");
    } else if (line.find("json.exception.parse_error") != std::string::npos) {
      problems->AddFileLevel("not valid JSON: " + line);
    } else {
      problems->AddFileLevel((ok ? "" : "cannot load: ") + line);
    }
  }
  if (!ok && err.empty()) problems->AddFileLevel("cannot load the glTF (no reason given)");

  // In tinygltf 2.7 warnings come only from images, which radiopt ignores;
  // any other warning means something was dropped, so it is an error.
  std::istringstream warn_lines(warn);
  for (std::string line; std::getline(warn_lines, line);) {
    if (line.empty() || line.find("image[") != std::string::npos) continue;
    bool about_image = false;
    for (const tinygltf::Image& image : model->images)
      if (!image.uri.empty() && line.find(image.uri) != std::string::npos) about_image = true;
    if (line.compare(0, 17, "File not found : ") == 0) about_image = true;  // Buffers go to err.
    if (!about_image) problems->AddFileLevel(line);
  }
  return ok && problems->empty();
}

// ---------------------------------------------------------------- Accessors.

int ComponentSizeBytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return 8;
  }
  return 0;
}

int ComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
  }
  return 0;
}

// A bounds-checked view of an accessor's elements.
struct ElementView {
  const unsigned char* data = nullptr;  // First element.
  size_t count = 0;
  size_t stride_bytes = 0;
  int component_type = 0;
  bool normalized = false;
};

// Resolves accessor `index` (used as `role`, e.g. "POSITION") or records why
// it cannot be read. Every offset is checked without overflow.
std::optional<ElementView> ResolveAccessor(const tinygltf::Model& model, int index,
                                           const std::string& user, const std::string& role,
                                           Problems* problems) {
  const std::string use = user + " " + role;
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) {
    problems->Add(use, "accessor " + std::to_string(index) + " does not exist (the file has " +
                           std::to_string(model.accessors.size()) + " accessors)");
    return std::nullopt;
  }
  const tinygltf::Accessor& a = model.accessors[index];
  const std::string where = Label("accessor", index, a.name) + " (" + role + " of " + user + ")";
  if (a.sparse.isSparse) {
    problems->Add(where, "sparse accessors are not supported");
    return std::nullopt;
  }
  if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model.bufferViews.size()) {
    problems->Add(where, "buffer view " + std::to_string(a.bufferView) + " does not exist");
    return std::nullopt;
  }
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  const std::string view_label = Label("buffer view", a.bufferView, view.name);
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size()) {
    problems->Add(where, view_label + " refers to buffer " + std::to_string(view.buffer) +
                             ", which does not exist");
    return std::nullopt;
  }
  const size_t buffer_size = model.buffers[view.buffer].data.size();
  if (view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset) {
    problems->Add(where, view_label + " spans bytes [" + std::to_string(view.byteOffset) + ", " +
                             std::to_string(view.byteOffset + view.byteLength) + ") but " +
                             Label("buffer", view.buffer, model.buffers[view.buffer].name) +
                             " has only " + std::to_string(buffer_size) + " bytes");
    return std::nullopt;
  }
  const size_t element_bytes =
      static_cast<size_t>(ComponentSizeBytes(a.componentType)) * ComponentCount(a.type);
  if (element_bytes == 0) {
    problems->Add(where, "invalid component type or type");
    return std::nullopt;
  }
  const size_t stride = view.byteStride != 0 ? view.byteStride : element_bytes;
  if (stride < element_bytes) {
    problems->Add(where, "byteStride " + std::to_string(stride) + " of " + view_label +
                             " is smaller than one element (" + std::to_string(element_bytes) +
                             " bytes)");
    return std::nullopt;
  }
  if (a.count == 0) {
    problems->Add(where, "count is 0");
    return std::nullopt;
  }
  // Last byte read: byteOffset + (count - 1) × stride + element_bytes.
  const size_t limit = view.byteLength;
  const bool fits = a.byteOffset <= limit && element_bytes <= limit - a.byteOffset &&
                    (a.count - 1) <= (limit - a.byteOffset - element_bytes) / stride;
  if (!fits) {
    problems->Add(where, "out of range: byteOffset " + std::to_string(a.byteOffset) + " + " +
                             std::to_string(a.count) + " elements × stride " +
                             std::to_string(stride) + " bytes does not fit in " + view_label +
                             " (" + std::to_string(limit) + " bytes)");
    return std::nullopt;
  }
  ElementView ev;
  ev.data = model.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset;
  ev.count = a.count;
  ev.stride_bytes = stride;
  ev.component_type = a.componentType;
  ev.normalized = a.normalized;
  return ev;
}

// Component k of element i as a number: floats as they are, integers
// (KHR_mesh_quantization) as they are or, when normalized, mapped to [0, 1]
// (unsigned) or [-1, 1] (signed) as glTF 2.0 §3.11 says.
double ReadComponent(const ElementView& v, size_t i, int k) {
  const unsigned char* p = v.data + i * v.stride_bytes;
  switch (v.component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t x;
      std::memcpy(&x, p + k, 1);
      return v.normalized ? std::max(x / 127.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t x;
      std::memcpy(&x, p + k, 1);
      return v.normalized ? x / 255.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t x;
      std::memcpy(&x, p + 2 * k, 2);
      return v.normalized ? std::max(x / 32767.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t x;
      std::memcpy(&x, p + 2 * k, 2);
      return v.normalized ? x / 65535.0 : x;
    }
    default: {
      float x;
      std::memcpy(&x, p + 4 * k, 4);
      return x;
    }
  }
}

Vec3 ReadFloat3(const ElementView& v, size_t i) {
  return Vec3(ReadComponent(v, i, 0), ReadComponent(v, i, 1), ReadComponent(v, i, 2));
}

uint32_t ReadIndex(const ElementView& v, size_t i) {
  const unsigned char* p = v.data + i * v.stride_bytes;
  switch (v.component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t x;
      std::memcpy(&x, p, 2);
      return x;
    }
    default: {
      uint32_t x;
      std::memcpy(&x, p, 4);
      return x;
    }
  }
}

const char* ModeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES:
      return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN:
      return "TRIANGLE_FAN";
  }
  return "unknown";
}

// ---------------------------------------------------------------- Meshes.

// A mesh read once in its own space, shared by every node that uses it: one
// part per material, in the order the materials first appear.
struct MeshPart {
  int gltf_material = -1;  // -1: the default material.
  std::vector<std::array<Vec3, 3>> triangles;
};
struct MeshGeometry {
  bool ok = false;
  std::vector<MeshPart> parts;
};

MeshGeometry ReadMesh(const tinygltf::Model& model, int mesh_index, Problems* problems) {
  MeshGeometry out;
  const tinygltf::Mesh& mesh = model.meshes[mesh_index];
  const std::string mesh_label = Label("mesh", mesh_index, mesh.name);
  if (mesh.primitives.empty()) {
    problems->Add(mesh_label, "mesh has no primitives");
    return out;
  }
  bool ok = true;
  // One surface per material: radiopt optimises a surface's reflectance as
  // one variable.
  auto part_for = [&out](int material) -> MeshPart& {
    for (MeshPart& part : out.parts)
      if (part.gltf_material == material) return part;
    out.parts.push_back(MeshPart{material, {}});
    return out.parts.back();
  };
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const std::string prim_label = mesh_label + " primitive " + std::to_string(p);
    if (prim.material < -1 || prim.material >= static_cast<int>(model.materials.size())) {
      problems->Add(prim_label, "material " + std::to_string(prim.material) +
                                    " does not exist (the file has " +
                                    std::to_string(model.materials.size()) + " materials)");
      ok = false;
    }
    if (prim.mode != TINYGLTF_MODE_TRIANGLES) {
      problems->Add(prim_label, "mode " + std::to_string(prim.mode) + " (" + ModeName(prim.mode) +
                                    ") is not supported; only triangles (mode 4)");
      ok = false;
      continue;
    }
    if (!prim.targets.empty()) {
      problems->Add(prim_label, "morph targets are not supported");
      ok = false;
      continue;
    }
    const auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) {
      problems->Add(prim_label, "has no POSITION attribute");
      ok = false;
      continue;
    }
    const std::optional<ElementView> positions =
        ResolveAccessor(model, pos_it->second, prim_label, "POSITION", problems);
    if (!positions) {
      ok = false;
      continue;
    }
    const tinygltf::Accessor& pos_accessor = model.accessors[pos_it->second];
    const bool quantized = pos_accessor.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                           pos_accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                           pos_accessor.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
                           pos_accessor.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    const bool quantization_declared =
        std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), kExtMeshQuantization) !=
        model.extensionsUsed.end();
    if (pos_accessor.type != TINYGLTF_TYPE_VEC3 ||
        !(pos_accessor.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
          (quantized && quantization_declared))) {
      problems->Add(Label("accessor", pos_it->second, pos_accessor.name) + " (POSITION of " +
                        prim_label + ")",
                    std::string("POSITION must be float VEC3 (componentType 5126, type VEC3)") +
                        (quantized && !quantization_declared
                             ? "; integer positions need KHR_mesh_quantization in extensionsUsed"
                             : ""));
      ok = false;
      continue;
    }
    std::vector<uint32_t> indices;
    if (prim.indices >= 0) {
      const std::optional<ElementView> index_view =
          ResolveAccessor(model, prim.indices, prim_label, "indices", problems);
      if (!index_view) {
        ok = false;
        continue;
      }
      const tinygltf::Accessor& ia = model.accessors[prim.indices];
      const std::string ia_label =
          Label("accessor", prim.indices, ia.name) + " (indices of " + prim_label + ")";
      if (ia.type != TINYGLTF_TYPE_SCALAR ||
          (ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
           ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
           ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
        problems->Add(ia_label, "indices must be unsigned 8/16/32-bit SCALAR");
        ok = false;
        continue;
      }
      indices.resize(index_view->count);
      size_t bad = 0;
      size_t first_bad_position = 0;
      uint32_t first_bad_value = 0;
      for (size_t i = 0; i < index_view->count; ++i) {
        indices[i] = ReadIndex(*index_view, i);
        if (indices[i] >= positions->count && bad++ == 0) {
          first_bad_position = i;
          first_bad_value = indices[i];
        }
      }
      if (bad > 0) {
        problems->Add(ia_label, std::to_string(bad) + " index value(s) out of range, first " +
                                    std::to_string(first_bad_value) + " at position " +
                                    std::to_string(first_bad_position) + ", but POSITION has " +
                                    std::to_string(positions->count) + " vertices");
        ok = false;
        continue;
      }
    }
    const size_t corner_count = prim.indices >= 0 ? indices.size() : positions->count;
    if (corner_count % 3 != 0) {
      problems->Add(prim_label, std::to_string(corner_count) + " " +
                                    (prim.indices >= 0 ? "indices" : "vertices") +
                                    " is not a multiple of 3 (mode TRIANGLES)");
      ok = false;
      continue;
    }
    MeshPart& part = part_for(prim.material < 0 ? -1 : prim.material);
    for (size_t t = 0; t < corner_count / 3; ++t) {
      std::array<Vec3, 3> tri;
      for (int k = 0; k < 3; ++k) {
        const size_t corner = 3 * t + k;
        tri[k] = ReadFloat3(*positions, prim.indices >= 0 ? indices[corner] : corner);
      }
      part.triangles.push_back(tri);
    }
  }
  out.ok = ok;
  return out;
}

// ---------------------------------------------------------------- Nodes.

// Local transform of a node (matrix, or T × R × S), or an error message.
std::optional<Mat4> LocalTransform(const tinygltf::Node& node, std::string* error) {
  Mat4 m = Mat4::Identity();
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) {
      *error = "matrix has " + std::to_string(node.matrix.size()) + " numbers; it needs 16";
      return std::nullopt;
    }
    m = Eigen::Map<const Mat4>(node.matrix.data());  // glTF is column-major, as Eigen.
    if (!m.allFinite()) {
      *error = "matrix is not finite";
      return std::nullopt;
    }
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
      *error = "matrix is not affine (its last row must be 0 0 0 1)";
      return std::nullopt;
    }
    m.row(3) << 0, 0, 0, 1;
    return m;
  }
  Vec3 t = Vec3::Zero(), s = Vec3::Ones();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) {
      *error = "translation needs 3 numbers";
      return std::nullopt;
    }
    t = Vec3(node.translation[0], node.translation[1], node.translation[2]);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) {
      *error = "scale needs 3 numbers";
      return std::nullopt;
    }
    s = Vec3(node.scale[0], node.scale[1], node.scale[2]);
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) {
      *error = "rotation needs 4 numbers (a quaternion x y z w)";
      return std::nullopt;
    }
    // glTF stores x, y, z, w; Eigen's constructor takes w first.
    q = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double norm = q.norm();
    if (!std::isfinite(norm) || norm < 1e-12) {
      *error = "rotation quaternion is zero or not finite";
      return std::nullopt;
    }
    q.normalize();  // Writers round; glTF asks for unit quaternions.
  }
  if (!t.allFinite() || !s.allFinite()) {
    *error = "translation or scale is not finite";
    return std::nullopt;
  }
  m.block<3, 3>(0, 0) = q.toRotationMatrix() * s.asDiagonal();
  m.block<3, 1>(0, 3) = t;
  return m;
}

struct RadioptExtras {
  std::optional<double> exponent;
  std::optional<double> efficacy_lm_per_w;
  std::optional<std::string> photometry;  // An .ies / .ldt file beside the glTF.
  std::optional<double> dimming;          // Photometric lights: flux / rated flux.
};

RadioptExtras ReadNodeExtras(const tinygltf::Node& node, const std::string& node_label,
                             Problems* problems) {
  RadioptExtras out;
  if (!node.extras.IsObject()) return out;
  auto read_number = [&](const tinygltf::Value& v,
                         const std::string& key) -> std::optional<double> {
    if (!v.IsNumber()) {
      problems->Add(node_label, key + " must be a number");
      return std::nullopt;
    }
    return v.GetNumberAsDouble();
  };
  if (node.extras.Has(kKeyEfficacy))
    out.efficacy_lm_per_w =
        read_number(node.extras.Get(kKeyEfficacy), std::string("extras.") + kKeyEfficacy);
  if (!node.extras.Has(kExtrasRadiopt)) return out;
  const tinygltf::Value& r = node.extras.Get(kExtrasRadiopt);
  if (!r.IsObject()) {
    problems->Add(node_label, "extras.radiopt must be a JSON object");
    return out;
  }
  for (const std::string& key : r.Keys()) {
    const std::string qualified = std::string("extras.radiopt.") + key;
    if (key == kKeyExponent) {
      out.exponent = read_number(r.Get(key), qualified);
    } else if (key == kKeyEfficacy) {
      if (out.efficacy_lm_per_w) {
        problems->Add(node_label, std::string("luminous efficacy given twice (extras.") +
                                      kKeyEfficacy + " and " + qualified + ")");
      }
      out.efficacy_lm_per_w = read_number(r.Get(key), qualified);
    } else if (key == kKeyDimming) {
      out.dimming = read_number(r.Get(key), qualified);
    } else if (key == kKeyPhotometry) {
      if (!r.Get(key).IsString()) {
        problems->Add(node_label, qualified + " must be a file name (a string)");
      } else {
        out.photometry = r.Get(key).Get<std::string>();
      }
    } else {
      problems->Add(node_label,
                    "unknown key '" + key + "' in extras.radiopt (known keys: " + kKeyExponent +
                        ", " + kKeyEfficacy + ", " + kKeyPhotometry + ", " + kKeyDimming + ")");
    }
  }
  return out;
}

// ---------------------------------------------------------------- Reader.

class Reader {
 public:
  // `gltf_dir`: the glTF's folder, where photometry files are looked for.
  Reader(const tinygltf::Model& model, const GltfReadOptions& options, Problems* problems,
         const std::string& gltf_dir = "")
      : model_(model), options_(options), problems_(problems), file_system_(gltf_dir) {}

  Scene Read() {
    // A compressed file's meshes cannot be read; one clear error is enough.
    if (!CheckAsset()) return std::move(scene_);
    ReadMaterials();
    const std::vector<int> roots = RootNodes();
    CheckNodeGraph();
    meshes_.resize(model_.meshes.size());
    Traverse(roots);
    if (scene_.surfaces.empty() && problems_->empty())
      problems_->AddFileLevel("the scene has no surfaces (no node with a mesh)");
    return std::move(scene_);
  }

 private:
  // False when the meshes cannot be read at all (compression).
  bool CheckAsset() {
    if (model_.asset.version.compare(0, 2, "2.") != 0)
      problems_->AddFileLevel("asset.version '" + model_.asset.version +
                              "' is not supported; only glTF 2.x");
    std::set<std::string> compression;
    for (const std::vector<std::string>* list :
         {&model_.extensionsRequired, &model_.extensionsUsed})
      for (const std::string& ext : *list)
        if (IsCompression(ext)) compression.insert(ext);
    for (const std::string& ext : compression) problems_->AddFileLevel(CompressionMessage(ext));
    for (const std::string& ext : model_.extensionsRequired) {
      if (compression.count(ext) > 0) continue;
      if (!IsOneOf(ext, kSupportedRequiredExtensions, std::size(kSupportedRequiredExtensions)))
        problems_->AddFileLevel("the file requires extension " + ext +
                                ", which radiopt does not support (export without it)");
    }
    for (const std::string& ext : model_.extensionsUsed) {
      if (compression.count(ext) > 0 ||
          std::find(model_.extensionsRequired.begin(), model_.extensionsRequired.end(), ext) !=
              model_.extensionsRequired.end())
        continue;
      if (!IsOneOf(ext, kUnderstoodExtensions, std::size(kUnderstoodExtensions)))
        scene_.warnings.push_back("optional extension " + ext +
                                  " is not read by radiopt and is ignored");
    }
    return compression.empty();
  }

  void ReadMaterials() {
    for (size_t i = 0; i < model_.materials.size(); ++i) {
      const tinygltf::Material& gm = model_.materials[i];
      Material m;
      m.name = gm.name;
      m.source = Label("material", i, gm.name);
      m.gltf_material = static_cast<int>(i);
      const std::vector<double>& base = gm.pbrMetallicRoughness.baseColorFactor;
      if (base.size() >= 3) m.reflectance = Rgb(base[0], base[1], base[2]);
      // Textures: factor × the texture's mean linear colour (gltf_reader.h).
      if (const std::optional<Rgb> mean = TextureMean(
              gm.pbrMetallicRoughness.baseColorTexture.index, m.source + " baseColorTexture"))
        m.reflectance = m.reflectance * *mean;
      double strength = 1.0;
      const auto ext = gm.extensions.find(kExtEmissiveStrength);
      if (ext != gm.extensions.end() && ext->second.IsObject() &&
          ext->second.Has("emissiveStrength")) {
        const tinygltf::Value& v = ext->second.Get("emissiveStrength");
        if (!v.IsNumber()) {
          problems_->Add(m.source,
                         std::string(kExtEmissiveStrength) + ".emissiveStrength must be a number");
        } else {
          strength = v.GetNumberAsDouble();
          if (!(strength >= 0.0) || !std::isfinite(strength)) {
            problems_->Add(m.source, "emissive strength " + FormatNumber(strength) +
                                         " must be finite and >= 0");
            strength = 0.0;
          }
        }
      }
      const std::vector<double>& e = gm.emissiveFactor;
      if (e.size() == 3) m.emission_luminance_cd_per_m2 = Rgb(e[0], e[1], e[2]) * strength;
      if (const std::optional<Rgb> mean =
              TextureMean(gm.emissiveTexture.index, m.source + " emissiveTexture"))
        m.emission_luminance_cd_per_m2 = m.emission_luminance_cd_per_m2 * *mean;
      if (options_.reject_textures &&
          (gm.pbrMetallicRoughness.baseColorTexture.index >= 0 ||
           gm.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0 ||
           gm.emissiveTexture.index >= 0 || gm.normalTexture.index >= 0 ||
           gm.occlusionTexture.index >= 0))
        problems_->Add(m.source, "has a texture, which radiopt ignores (reject_textures is set)");
      scene_.materials.push_back(std::move(m));
    }
  }

  // Mean linear colour of texture `index` (-1: none), or nothing with the
  // problem recorded against `use` when it cannot be read.
  std::optional<Rgb> TextureMean(int index, const std::string& use) {
    if (index == -1) return std::nullopt;
    if (index < 0 || index >= static_cast<int>(model_.textures.size())) {
      problems_->Add(use, "texture " + std::to_string(index) + " does not exist (the file has " +
                              std::to_string(model_.textures.size()) + " textures)");
      return std::nullopt;
    }
    const tinygltf::Texture& texture = model_.textures[index];
    const std::string texture_label = Label("texture", index, texture.name);
    if (texture.source < 0 || texture.source >= static_cast<int>(model_.images.size())) {
      problems_->Add(use + " (" + texture_label + ")",
                     "needs an image in 'source' (a texture that only names an extension image, "
                     "e.g. KHR_texture_basisu or EXT_texture_webp, cannot be read: export PNG or "
                     "JPEG textures)");
      return std::nullopt;
    }
    const tinygltf::Image& image = model_.images[texture.source];
    const std::string image_label = Label("image", texture.source, image.name);
    if (image.image.empty() || image.width <= 0 || image.height <= 0 || image.component != 4) {
      problems_->Add(use + " (" + texture_label + ", " + image_label + ")",
                     "the image could not be loaded" +
                         (image.uri.empty() ? std::string() : " from '" + image.uri + "'") +
                         " (a missing file beside the glTF, or not PNG/JPEG)");
      return std::nullopt;
    }
    auto cached = texture_means_.find(texture.source);
    if (cached == texture_means_.end())
      cached = texture_means_.emplace(texture.source, MeanLinearColour(image)).first;
    return cached->second;
  }

  int DefaultMaterial() {
    if (default_material_ < 0) {
      Material m;
      m.name = kDefaultMaterialName;
      m.reflectance = Rgb::Constant(0.5);
      m.source = "default material (for primitives without one)";
      scene_.materials.push_back(m);
      default_material_ = static_cast<int>(scene_.materials.size()) - 1;
    }
    return default_material_;
  }

  std::string NodeLabel(int i) const { return Label("node", i, model_.nodes[i].name); }

  std::vector<int> RootNodes() {
    std::vector<int> roots;
    const int scene_count = static_cast<int>(model_.scenes.size());
    int scene_index = model_.defaultScene;
    if (scene_index >= scene_count || scene_index < -1) {
      problems_->AddFileLevel("default scene " + std::to_string(scene_index) +
                              " does not exist (the file has " + std::to_string(scene_count) +
                              " scenes)");
      return roots;
    }
    if (scene_index < 0 && scene_count > 0) scene_index = 0;
    if (scene_index >= 0) {
      for (int n : model_.scenes[scene_index].nodes) {
        if (n < 0 || n >= static_cast<int>(model_.nodes.size())) {
          problems_->Add(Label("scene", scene_index, model_.scenes[scene_index].name),
                         "node " + std::to_string(n) + " does not exist");
        } else {
          roots.push_back(n);
        }
      }
      return roots;
    }
    std::vector<bool> is_child(model_.nodes.size(), false);
    for (const tinygltf::Node& node : model_.nodes)
      for (int c : node.children)
        if (c >= 0 && c < static_cast<int>(is_child.size())) is_child[c] = true;
    for (size_t i = 0; i < model_.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
    return roots;
  }

  // Children in range, at most one parent each, no cycles anywhere in the
  // node graph (so that Traverse may assume a forest).
  void CheckNodeGraph() {
    const int n = static_cast<int>(model_.nodes.size());
    std::vector<int> parent(n, -1);
    for (int i = 0; i < n; ++i) {
      for (int c : model_.nodes[i].children) {
        if (c < 0 || c >= n) {
          problems_->Add(NodeLabel(i), "child " + std::to_string(c) + " does not exist");
        } else if (parent[c] >= 0 && parent[c] != i) {
          problems_->Add(NodeLabel(c), "has two parents (" + NodeLabel(parent[c]) + " and " +
                                           NodeLabel(i) + "); a glTF node has at most one");
        } else {
          parent[c] = i;
        }
      }
    }
    // Iterative depth-first colouring: 0 new, 1 on the current path, 2 done.
    std::vector<int> colour(n, 0);
    for (int start = 0; start < n; ++start) {
      if (colour[start] != 0) continue;
      std::vector<std::pair<int, size_t>> stack = {{start, 0}};
      colour[start] = 1;
      while (!stack.empty()) {
        auto& [node, next] = stack.back();
        const std::vector<int>& children = model_.nodes[node].children;
        if (next == children.size()) {
          colour[node] = 2;
          stack.pop_back();
          continue;
        }
        const int c = children[next++];
        if (c < 0 || c >= n || colour[c] == 2) continue;
        if (colour[c] == 1) {
          std::string path;
          bool on = false;
          for (const auto& frame : stack) {
            on |= frame.first == c;
            if (on) path += NodeLabel(frame.first) + " -> ";
          }
          problems_->Add(NodeLabel(c), "node cycle: " + path + NodeLabel(c));
          continue;
        }
        colour[c] = 1;
        stack.push_back({c, 0});
      }
    }
  }

  void Traverse(const std::vector<int>& roots) {
    std::vector<bool> visited(model_.nodes.size(), false);
    struct Frame {
      int node;
      Mat4 world;
      size_t next_child;
    };
    for (int root : roots) {
      if (visited[root]) continue;
      std::vector<Frame> stack;
      auto enter = [&](int node, const Mat4& parent_world) {
        visited[node] = true;
        std::string error;
        const std::optional<Mat4> local = LocalTransform(model_.nodes[node], &error);
        if (!local) problems_->Add(NodeLabel(node), error);
        const Mat4 world = parent_world * local.value_or(Mat4::Identity());
        VisitNode(node, world, local.has_value());
        stack.push_back({node, world, 0});
      };
      enter(root, Mat4::Identity());
      while (!stack.empty()) {
        Frame& top = stack.back();
        const std::vector<int>& children = model_.nodes[top.node].children;
        if (top.next_child == children.size()) {
          stack.pop_back();
          continue;
        }
        const int c = children[top.next_child++];
        // Bad indices, cycles and second parents were reported by CheckNodeGraph.
        if (c < 0 || c >= static_cast<int>(model_.nodes.size()) || visited[c]) continue;
        const Mat4 world = top.world;  // `enter` may reallocate the stack.
        enter(c, world);
      }
    }
  }

  void VisitNode(int index, const Mat4& world, bool transform_ok) {
    const tinygltf::Node& node = model_.nodes[index];
    const std::string node_label = NodeLabel(index);
    const RadioptExtras extras = ReadNodeExtras(node, node_label, problems_);

    int light_index = -1;
    const auto light_ext = node.extensions.find(kExtLights);
    if (light_ext != node.extensions.end()) {
      const tinygltf::Value& v = light_ext->second;
      if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsInt()) {
        problems_->Add(node_label, std::string(kExtLights) + " needs an integer 'light'");
      } else {
        light_index = v.Get("light").GetNumberAsInt();
        if (light_index < 0 || light_index >= static_cast<int>(model_.lights.size())) {
          problems_->Add(node_label, "light " + std::to_string(light_index) +
                                         " does not exist (the file has " +
                                         std::to_string(model_.lights.size()) + " lights)");
          light_index = -1;
        }
      }
    }
    const bool is_spot = light_index >= 0 && model_.lights[light_index].type == "spot";
    if (extras.exponent && !is_spot)
      problems_->Add(node_label, "extras.radiopt.exponent applies only to spot-light nodes");
    if (extras.efficacy_lm_per_w && light_ext == node.extensions.end())
      problems_->Add(node_label, "a luminous efficacy applies only to light nodes");
    if (extras.photometry && light_ext == node.extensions.end())
      problems_->Add(node_label, "extras.radiopt.photometry applies only to light nodes");
    if (extras.dimming && !extras.photometry)
      problems_->Add(node_label,
                     "extras.radiopt.dimming applies only to photometric light "
                     "nodes (with extras.radiopt.photometry)");
    if (node.skin >= 0) problems_->Add(node_label, "skinned meshes are not supported");

    if (node.mesh >= 0 || node.mesh < -1) AddSurface(index, world, transform_ok);
    if (light_index >= 0 && transform_ok) AddLight(index, light_index, world, extras);
    if (node.camera != -1 && transform_ok) AddCamera(index, world);
  }

  // The name a mesh node's surfaces start from: the node's name, else its
  // mesh's, else "node N"; a name an earlier node already has gets
  // " (node N)" appended. Both changes are listed in Scene::warnings.
  std::string SurfaceBaseName(int node_index) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const std::string node_label = NodeLabel(node_index);
    std::string name = !node.name.empty() ? node.name : model_.meshes[node.mesh].name;
    if (name.empty()) {
      name = "node " + std::to_string(node_index);
      scene_.warnings.push_back(node_label +
                                ": the node and its mesh have no name; its surfaces are named '" +
                                name + "'");
    }
    const auto [it, inserted] = base_names_.emplace(name, node_index);
    if (!inserted) {
      const std::string renamed = name + " (node " + std::to_string(node_index) + ")";
      scene_.warnings.push_back(node_label + ": the name '" + name + "' is already used by " +
                                NodeLabel(it->second) + "; its surfaces are named '" + renamed +
                                "'");
      name = renamed;
    }
    return name;
  }

  std::string MaterialName(int gltf_material) const {
    if (gltf_material < 0) return kDefaultMaterialName;
    const std::string& name = model_.materials[gltf_material].name;
    return name.empty() ? "material " + std::to_string(gltf_material) : name;
  }

  // One surface per (node, material) pair, two when the material is
  // double-sided (gltf_reader.h).
  void AddSurface(int node_index, const Mat4& world, bool transform_ok) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const std::string node_label = NodeLabel(node_index);
    if (node.mesh >= static_cast<int>(model_.meshes.size()) || node.mesh < 0) {
      problems_->Add(node_label, "mesh " + std::to_string(node.mesh) +
                                     " does not exist (the file has " +
                                     std::to_string(model_.meshes.size()) + " meshes)");
      return;
    }
    const tinygltf::Mesh& mesh = model_.meshes[node.mesh];
    const std::string source = node_label + " (" + Label("mesh", node.mesh, mesh.name) + ")";
    const std::string base_name = SurfaceBaseName(node_index);
    if (!meshes_[node.mesh]) meshes_[node.mesh] = ReadMesh(model_, node.mesh, problems_);
    const MeshGeometry& geometry = *meshes_[node.mesh];
    if (!geometry.ok || !transform_ok) return;

    const std::optional<std::vector<Mat4>> instances = InstanceTransforms(node_index);
    if (!instances) return;
    for (size_t i = 0; i < instances->size(); ++i) {
      const std::string name = instances->size() == 1 && !node.extensions.count(kExtGpuInstancing)
                                   ? base_name
                                   : base_name + "[" + std::to_string(i) + "]";
      const std::string instance_source = node.extensions.count(kExtGpuInstancing)
                                              ? source + " instance " + std::to_string(i)
                                              : source;
      AddMeshParts(geometry, node_index, world * (*instances)[i], name, instance_source);
    }
  }

  // The per-instance transforms of EXT_mesh_gpu_instancing (TRANSLATION,
  // ROTATION, SCALE, float accessors of one count), or {identity} for a node
  // without the extension; nothing, with the problem recorded, when they
  // cannot be read.
  std::optional<std::vector<Mat4>> InstanceTransforms(int node_index) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const auto ext = node.extensions.find(kExtGpuInstancing);
    if (ext == node.extensions.end()) return std::vector<Mat4>{Mat4::Identity()};
    const std::string where = NodeLabel(node_index) + " " + kExtGpuInstancing;
    if (!ext->second.IsObject() || !ext->second.Has("attributes") ||
        !ext->second.Get("attributes").IsObject()) {
      problems_->Add(where, "needs an 'attributes' object");
      return std::nullopt;
    }
    const tinygltf::Value& attributes = ext->second.Get("attributes");
    struct Channel {
      const char* name;
      int type;
      std::optional<ElementView> view;
    };
    Channel channels[] = {{"TRANSLATION", TINYGLTF_TYPE_VEC3, std::nullopt},
                          {"ROTATION", TINYGLTF_TYPE_VEC4, std::nullopt},
                          {"SCALE", TINYGLTF_TYPE_VEC3, std::nullopt}};
    size_t count = 0;
    bool ok = true;
    for (Channel& c : channels) {
      if (!attributes.Has(c.name)) continue;
      const tinygltf::Value& a = attributes.Get(c.name);
      if (!a.IsInt()) {
        problems_->Add(where, std::string(c.name) + " must be an accessor index");
        ok = false;
        continue;
      }
      const int index = a.GetNumberAsInt();
      c.view = ResolveAccessor(model_, index, where, c.name, problems_);
      if (!c.view) {
        ok = false;
        continue;
      }
      const tinygltf::Accessor& acc = model_.accessors[index];
      if (acc.type != c.type || acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        problems_->Add(where, std::string(c.name) + " must be a float " +
                                  (c.type == TINYGLTF_TYPE_VEC3 ? "VEC3" : "VEC4") + " accessor");
        c.view.reset();
        ok = false;
        continue;
      }
      if (count != 0 && c.view->count != count) {
        problems_->Add(where, "TRANSLATION, ROTATION and SCALE must have the same count");
        ok = false;
      }
      count = c.view->count;
    }
    if (!ok) return std::nullopt;
    if (count == 0) {
      problems_->Add(where, "has no TRANSLATION, ROTATION or SCALE attribute");
      return std::nullopt;
    }
    std::vector<Mat4> out(count, Mat4::Identity());
    for (size_t i = 0; i < count; ++i) {
      Vec3 t = Vec3::Zero(), sc = Vec3::Ones();
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      if (channels[0].view) t = ReadFloat3(*channels[0].view, i);
      if (channels[1].view) {
        const ElementView& v = *channels[1].view;
        q = Eigen::Quaterniond(ReadComponent(v, i, 3), ReadComponent(v, i, 0),
                               ReadComponent(v, i, 1), ReadComponent(v, i, 2));
        if (!(q.norm() > 1e-12) || !std::isfinite(q.norm())) {
          problems_->Add(where,
                         "instance " + std::to_string(i) + ": rotation is zero or not finite");
          return std::nullopt;
        }
        q.normalize();
      }
      if (channels[2].view) sc = ReadFloat3(*channels[2].view, i);
      out[i].block<3, 3>(0, 0) = q.toRotationMatrix() * sc.asDiagonal();
      out[i].block<3, 1>(0, 3) = t;
    }
    return out;
  }

  void AddMeshParts(const MeshGeometry& geometry, int node_index, const Mat4& world,
                    const std::string& base_name, const std::string& source) {
    const Mat3 linear = world.block<3, 3>(0, 0);
    const Vec3 offset = world.block<3, 1>(0, 3);
    // A mirroring transform turns counter-clockwise into clockwise; swapping
    // two corners keeps the front on the side the author modelled.
    const bool mirrored = linear.determinant() < 0.0;
    for (const MeshPart& part : geometry.parts) {
      Surface s;
      s.name = geometry.parts.size() == 1 ? base_name
                                          : base_name + "/" + MaterialName(part.gltf_material);
      s.source = source;
      if (geometry.parts.size() > 1)
        s.source += " material '" + MaterialName(part.gltf_material) + "'";
      s.gltf_node = node_index;
      s.material = part.gltf_material >= 0 ? part.gltf_material : DefaultMaterial();
      s.triangles.reserve(part.triangles.size());
      for (const auto& t : part.triangles) {
        Triangle tri;
        tri.p0 = linear * t[0] + offset;
        tri.p1 = linear * t[mirrored ? 2 : 1] + offset;
        tri.p2 = linear * t[mirrored ? 1 : 2] + offset;
        s.triangles.push_back(tri);
      }
      // Huge scales overflow to infinite coordinates or areas, which would
      // make every later number infinite or NaN.
      // (NaN in the file itself is ValidateScene's to report.)
      bool file_finite = true, world_finite = true;
      for (const auto& t : part.triangles)
        file_finite &= t[0].allFinite() && t[1].allFinite() && t[2].allFinite();
      for (const Triangle& t : s.triangles)
        world_finite &=
            std::isfinite(t.AreaM2()) && t.p0.allFinite() && t.p1.allFinite() && t.p2.allFinite();
      if (file_finite && !world_finite) {
        problems_->Add(source,
                       "the node's world transform makes its geometry non-finite (an "
                       "infinite coordinate or area); check the scales of this node and "
                       "its parents");
        return;
      }
      const bool double_sided =
          part.gltf_material >= 0 && model_.materials[part.gltf_material].doubleSided;
      scene_.surfaces.push_back(std::move(s));
      if (double_sided) {
        const int front = static_cast<int>(scene_.surfaces.size()) - 1;
        Surface back = scene_.surfaces[front];
        back.name += kBackSideSuffix;
        back.source += " back side";
        back.triangles = ReversedWinding(back.triangles);
        back.back_side = true;
        back.twin = front;
        scene_.surfaces[front].twin = front + 1;
        scene_.surfaces.push_back(std::move(back));
      }
    }
  }

  void AddLight(int node_index, int light_index, const Mat4& world, const RadioptExtras& extras) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const tinygltf::Light& gl = model_.lights[light_index];
    Light l;
    l.name = !node.name.empty() ? node.name : gl.name;
    l.source = NodeLabel(node_index) + " (" + Label("light", light_index, gl.name) + ")";
    l.gltf_node = node_index;
    l.gltf_light = light_index;
    bool ok = true;
    if (l.name.empty()) {
      problems_->Add(l.source, "a light node needs a name (name the node or its light)");
      ok = false;
    }
    if (gl.type == "directional") {
      problems_->Add(l.source, "directional lights are not supported yet (daylight is planned)");
      return;
    }
    if (gl.type != "point" && gl.type != "spot") {
      problems_->Add(l.source, "unknown light type '" + gl.type +
                                   "' (radiopt reads point and "
                                   "spot lights)");
      return;
    }
    l.type = gl.type == "spot" ? LightType::kSpot : LightType::kPoint;
    l.position_m = world.block<3, 1>(0, 3);
    const Vec3 axis = world.block<3, 3>(0, 0) * Vec3(0, 0, -1);
    if (axis.norm() > 1e-12) {
      l.direction = axis.normalized();
    } else if (l.type == LightType::kSpot) {
      problems_->Add(l.source, "the node's transform collapses its -Z axis (zero scale)");
      ok = false;
    }
    if (!gl.color.empty()) {
      if (gl.color.size() != 3) {
        problems_->Add(l.source, "colour needs 3 numbers");
        ok = false;
      } else {
        const Rgb c(gl.color[0], gl.color[1], gl.color[2]);
        const double y = Luminance(c);
        if (!(y > 0.0) || !c.allFinite()) {
          problems_->Add(l.source, "colour (" + FormatNumber(c[0]) + " " + FormatNumber(c[1]) +
                                       " " + FormatNumber(c[2]) +
                                       ") has zero luminance; a light needs Y > 0");
          ok = false;
        } else {
          l.color = c / y;
        }
      }
    }
    const double intensity_cd = gl.intensity;
    if (!(intensity_cd >= 0.0) || !std::isfinite(intensity_cd)) {
      problems_->Add(l.source,
                     "intensity " + FormatNumber(intensity_cd) + " cd must be finite and >= 0");
      ok = false;
    }
    if (l.type == LightType::kPoint) {
      l.exponent = 0.0;
      l.flux_lm = 4.0 * kPi * intensity_cd;
    } else if (extras.exponent) {
      l.exponent = *extras.exponent;
      if (!(l.exponent >= 0.0) || !std::isfinite(l.exponent)) {
        problems_->Add(l.source, "extras.radiopt.exponent " + FormatNumber(l.exponent) +
                                     " must be finite and >= 0");
        ok = false;
      }
      l.flux_lm = 2.0 * kPi * intensity_cd / (l.exponent + 1.0);
    } else {
      const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
      if (!(inner >= 0.0 && inner < outer && outer <= kPi / 2)) {
        problems_->Add(l.source, "cone angles inner " + FormatNumber(inner) + " and outer " +
                                     FormatNumber(outer) +
                                     " rad must satisfy 0 <= inner < outer <= pi/2");
        ok = false;
      } else {
        // cos^n falls to one half of the on-axis intensity at the cone's mid
        // angle (see the header).
        const double half_angle_rad = 0.5 * (inner + outer);
        l.exponent = std::log(0.5) / std::log(std::cos(half_angle_rad));
        l.flux_lm = 2.0 * kPi * intensity_cd / (l.exponent + 1.0);
      }
    }
    if (extras.efficacy_lm_per_w) l.luminous_efficacy_lm_per_w = *extras.efficacy_lm_per_w;
    if (extras.photometry && ok) ok = MakePhotometric(*extras.photometry, world, extras, &l);
    if (ok) scene_.lights.push_back(std::move(l));
  }

  // Turns light `l` into a photometric luminaire whose table comes from
  // `file` (README "Luminaire photometry"): nadir along the node's −Z, C0
  // along its +X, glTF `intensity` a multiplier of the file's candela.
  bool MakePhotometric(const std::string& file, const Mat4& world, const RadioptExtras& extras,
                       Light* l) {
    const tinygltf::Light& gl = model_.lights[l->gltf_light];
    const std::string where = std::string("extras.radiopt.") + kKeyPhotometry;
    if (extras.exponent) {
      problems_->Add(l->source, "extras.radiopt.exponent and " + where +
                                    " exclude each other (the file gives the distribution)");
      return false;
    }
    const Mat3 linear = world.block<3, 3>(0, 0);
    const Vec3 nadir = linear * Vec3(0, 0, -1), c0 = linear * Vec3(1, 0, 0);
    if (!(nadir.norm() > 1e-12) || !(c0.norm() > 1e-12)) {
      problems_->Add(l->source, "the node's transform collapses its -Z or +X axis (zero scale)");
      return false;
    }
    auto cached = photometry_.find(file);
    if (cached == photometry_.end()) {
      StatusOr<std::string> path = file_system_.ResolveBesideGltf(file);
      StatusOr<PhotometricTable> table =
          path.ok() ? ReadPhotometryFile(*path) : StatusOr<PhotometricTable>(path.status());
      if (!table.ok()) {
        problems_->Add(l->source, where + ": " + table.status().message());
        return false;
      }
      if (!(table->flux_lm > 0.0)) {
        problems_->Add(l->source, where + " '" + file + "' has no light (integrated flux 0 lm)");
        return false;
      }
      cached =
          photometry_.emplace(file, std::make_shared<const PhotometricTable>(*std::move(table)))
              .first;
    }
    const PhotometricTable& table = *cached->second;
    const double multiplier = gl.intensity;  // tinygltf: 1 when absent.
    l->direction = nadir.normalized();
    Vec3 c90;
    PhotometricFrame(l->direction, c0.normalized(), &l->photometry_c0, &c90);
    const double dimming = extras.dimming.value_or(1.0);
    if (!(dimming >= 0.0 && dimming <= 1.0)) {
      problems_->Add(l->source,
                     "extras.radiopt.dimming " + FormatNumber(dimming) + " must be within [0, 1]");
      return false;
    }
    if (table.input_power_w > 0.0 && extras.efficacy_lm_per_w) {
      problems_->Add(l->source, std::string("extras.radiopt.") + kKeyEfficacy + " and " + where +
                                    " '" + file +
                                    "' (which gives the input power) exclude "
                                    "each other");
      return false;
    }
    SetLightPhotometry(l, cached->second, file, multiplier, dimming);
    return true;
  }

  void AddCamera(int node_index, const Mat4& world) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const int ci = node.camera;
    if (ci < 0 || ci >= static_cast<int>(model_.cameras.size())) {
      problems_->Add(NodeLabel(node_index),
                     "camera " + std::to_string(ci) + " does not exist (the file has " +
                         std::to_string(model_.cameras.size()) + " cameras)");
      return;
    }
    const tinygltf::Camera& gc = model_.cameras[ci];
    Camera c;
    c.name = !node.name.empty() ? node.name : gc.name;
    if (c.name.empty()) c.name = "camera " + std::to_string(ci);
    c.source = NodeLabel(node_index) + " (" + Label("camera", ci, gc.name) + ")";
    if (gc.type == "orthographic") {
      problems_->Add(c.source, "orthographic cameras are not supported");
      return;
    }
    if (gc.type != "perspective") {
      problems_->Add(c.source, "unknown camera type '" + gc.type + "'");
      return;
    }
    const Mat3 linear = world.block<3, 3>(0, 0);
    c.position_m = world.block<3, 1>(0, 3);
    const Vec3 forward = linear * Vec3(0, 0, -1);
    Vec3 up = linear * Vec3(0, 1, 0);
    if (!(forward.norm() > 1e-12)) {
      problems_->Add(c.source, "the node's transform collapses its -Z axis (zero scale)");
      return;
    }
    c.forward = forward.normalized();
    up -= up.dot(c.forward) * c.forward;  // Gram-Schmidt: a sheared node still gets a frame.
    if (!(up.norm() > 1e-12)) {
      problems_->Add(c.source, "the node's +Y axis is parallel to its -Z axis");
      return;
    }
    c.up = up.normalized();
    c.yfov_rad = gc.perspective.yfov;
    c.aspect_ratio = gc.perspective.aspectRatio;
    scene_.cameras.push_back(std::move(c));
  }

  const tinygltf::Model& model_;
  const GltfReadOptions& options_;
  Problems* problems_;
  // Photometry files are read once each, beside the glTF.
  GltfFileSystem file_system_;
  std::map<std::string, std::shared_ptr<const PhotometricTable>> photometry_;
  Scene scene_;
  int default_material_ = -1;
  std::vector<std::optional<MeshGeometry>> meshes_;
  std::map<std::string, int> base_names_;  // Surface base name -> first node.
  std::map<int, Rgb> texture_means_;       // By image index.
};

}  // namespace

StatusOr<Scene> ReadGltfScene(const std::string& path, const GltfReadOptions& options) {
  Problems problems(path);
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) return NotFoundError(path + ": file not found");
  if (!std::filesystem::is_regular_file(st))
    return InvalidArgumentError(path + ": not a regular file");
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  const std::vector<unsigned char> bytes(text->begin(), text->end());

  tinygltf::Model model;
  if (!LoadModel(path, bytes, &model, &problems)) return problems.ToStatus();

  Scene scene =
      Reader(model, options, &problems, std::filesystem::path(path).parent_path().string()).Read();
  // ValidateScene's checks (names unique, reflectance in [0, 1], finite
  // vertices, positive areas, ...) join the reader's own into one error.
  problems.AddLinesOf(ValidateScene(scene, path));
  RADIOPT_RETURN_IF_ERROR(problems.ToStatus());
  if (options.clip_coplanar_overlaps) {
    for (const std::string& note : ClipCoplanarOverlaps(&scene))
      scene.warnings.push_back("coplanar overlap: " + note);
  }
  return scene;
}

}  // namespace radiopt
