#include "radiopt/scene/gltf_reader.h"

#include <gtest/gtest.h>
#include <stb_image.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace radiopt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kTestdata = RADIOPT_TESTDATA_DIR;
const std::string kBad = kTestdata + "/bad/";

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// A fresh folder for the files one test writes, removed when the test ends.
class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("radiopt_gltf_reader_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScopedTempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

// ------------------------------------------------------------ Bad corpus.

// Every corpus file fails with `code` and one single problem (so the file is
// broken in exactly the one way it was made for) whose text has all `parts`.
void ExpectRejected(const std::string& file, StatusCode code,
                    const std::vector<std::string>& parts) {
  const std::string path = kBad + file;
  ASSERT_TRUE(fs::exists(path)) << path << " is missing; run testdata/bad/make_bad_files.py";
  const StatusOr<Scene> scene = ReadGltfScene(path);
  ASSERT_FALSE(scene.ok()) << file << " was accepted";
  EXPECT_EQ(scene.status().code(), code)
      << file << ": got " << StatusCodeToString(scene.status().code()) << ": "
      << scene.status().message();
  const std::string& message = scene.status().message();
  EXPECT_EQ(message.find('\n'), std::string::npos)
      << file << " should have exactly one problem, got:\n"
      << message;
  EXPECT_EQ(message.rfind(path, 0), 0u) << "message must start with the path: " << message;
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos)
        << file << ": message lacks \"" << part << "\":\n"
        << message;
}

constexpr StatusCode kInvalid = StatusCode::kInvalidArgument;

TEST(GltfBadCorpus, TruncatedJson) {
  ExpectRejected("truncated_json.gltf", kInvalid,
                 {"truncated_json.gltf: not valid JSON", "unexpected end of input"});
}
TEST(GltfBadCorpus, NotJson) {
  ExpectRejected("not_json.gltf", kInvalid, {"not_json.gltf: not valid JSON", "invalid literal"});
}
TEST(GltfBadCorpus, MissingExternalBuffer) {
  ExpectRejected("missing_buffer.gltf", StatusCode::kNotFound,
                 {"missing_buffer.gltf: external buffer file 'missing_buffer.bin' not found"});
}
TEST(GltfBadCorpus, BufferTooShortForView) {
  ExpectRejected("short_buffer.gltf", kInvalid,
                 {"short_buffer.gltf: accessor 0 'floor_positions' (POSITION of mesh 0 "
                  "'floor_mesh' primitive 0): buffer view 0 'positions_view' spans bytes [40, "
                  "88) but buffer 0 'floor_buffer' has only 60 bytes"});
}
TEST(GltfBadCorpus, AccessorOutOfRange) {
  ExpectRejected("accessor_out_of_range.gltf", kInvalid,
                 {"accessor_out_of_range.gltf: accessor 0 'floor_positions' (POSITION of mesh 0 "
                  "'floor_mesh' primitive 0): out of range",
                  "100 elements"});
}
TEST(GltfBadCorpus, IndexBeyondVertexCount) {
  ExpectRejected("index_out_of_range.gltf", kInvalid,
                 {"index_out_of_range.gltf: accessor 1 'floor_indices' (indices of mesh 0 "
                  "'floor_mesh' primitive 0): 1 index value(s) out of range, first 9 at "
                  "position 5, but POSITION has 4 vertices"});
}
TEST(GltfBadCorpus, LinesMode) {
  ExpectRejected("lines_mode.gltf", kInvalid,
                 {"lines_mode.gltf: mesh 0 'floor_mesh' primitive 0: mode 1 (LINES) is not "
                  "supported; only triangles (mode 4)"});
}
TEST(GltfBadCorpus, NanVertex) {
  ExpectRejected("nan_vertex.gltf", kInvalid,
                 {"nan_vertex.gltf: node 0 'Floor' (mesh 0 'floor_mesh'): 1 triangle(s) have NaN "
                  "or infinite vertices"});
}
TEST(GltfBadCorpus, ReflectanceBelowZero) {
  ExpectRejected("reflectance_negative.gltf", kInvalid,
                 {"reflectance_negative.gltf: material 0 'Grey': reflectance (-0.1",
                  "must be finite and within [0, 1]"});
}
TEST(GltfBadCorpus, ReflectanceAboveOne) {
  ExpectRejected("reflectance_above_one.gltf", kInvalid,
                 {"reflectance_above_one.gltf: material 0 'Grey': reflectance (", "1.25",
                  "must be finite and within [0, 1]"});
}
TEST(GltfBadCorpus, NegativeEmissiveStrength) {
  ExpectRejected("negative_emissive_strength.gltf", kInvalid,
                 {"negative_emissive_strength.gltf: material 0 'Grey': emissive strength -2 "
                  "must be finite and >= 0"});
}
TEST(GltfBadCorpus, DegenerateTriangles) {
  ExpectRejected("degenerate_triangles.gltf", kInvalid,
                 {"degenerate_triangles.gltf: node 0 'Floor' (mesh 0 'floor_mesh'): 2 "
                  "triangle(s) have zero area"});
}
TEST(GltfBadCorpus, UnknownLightType) {
  ExpectRejected("unknown_light_type.gltf", kInvalid,
                 {"unknown_light_type.gltf: node 1 'Panel' (light 0 'area_light'): unknown light "
                  "type 'area'"});
}
TEST(GltfBadCorpus, DirectionalLight) {
  ExpectRejected("directional_light.gltf", kInvalid,
                 {"directional_light.gltf: node 1 'Sun' (light 0 'sun'): directional lights are "
                  "not supported yet (daylight is planned)"});
}
TEST(GltfBadCorpus, MissingMaterial) {
  ExpectRejected("missing_material.gltf", kInvalid,
                 {"missing_material.gltf: mesh 0 'floor_mesh' primitive 0: material 5 does not "
                  "exist"});
}
TEST(GltfBadCorpus, UnknownExtrasKey) {
  ExpectRejected("unknown_extras_key.gltf", kInvalid,
                 {"unknown_extras_key.gltf: node 1 'Spot': unknown key 'exponnet' in "
                  "extras.radiopt"});
}
TEST(GltfBadCorpus, ExtrasRadioptNotObject) {
  ExpectRejected("extras_not_object.gltf", kInvalid,
                 {"extras_not_object.gltf: node 1 'Spot': extras.radiopt must be a JSON object"});
}
TEST(GltfBadCorpus, NegativeSpotExponent) {
  ExpectRejected("negative_spot_exponent.gltf", kInvalid,
                 {"negative_spot_exponent.gltf: node 1 'Spot' (light 0 'spot_light'): "
                  "extras.radiopt.exponent -3 must be finite and >= 0"});
}
TEST(GltfBadCorpus, ZeroLuminanceLightColour) {
  ExpectRejected("zero_luminance_light.gltf", kInvalid,
                 {"zero_luminance_light.gltf: node 1 'Spot' (light 0 'spot_light'): colour (0 0 "
                  "0) has zero luminance"});
}
TEST(GltfBadCorpus, TruncatedGlb) {
  ExpectRejected("truncated.glb", kInvalid,
                 {"truncated.glb: truncated .glb: the header declares 888 bytes but the file "
                  "has 858"});
}
TEST(GltfBadCorpus, NodeCycle) {
  ExpectRejected("node_cycle.gltf", kInvalid,
                 {"node_cycle.gltf: node 0 'Room': node cycle: node 0 'Room' -> node 1 'Floor' "
                  "-> node 0 'Room'"});
}
TEST(GltfBadCorpus, OrthographicCamera) {
  ExpectRejected("orthographic_camera.gltf", kInvalid,
                 {"orthographic_camera.gltf: node 1 'PlanCamera' (camera 0 'plan_view'): "
                  "orthographic cameras are not supported"});
}
TEST(GltfBadCorpus, PositionNotFloat) {
  ExpectRejected("position_not_float.gltf", kInvalid,
                 {"position_not_float.gltf: accessor 0 'floor_positions' (POSITION of mesh 0 "
                  "'floor_mesh' primitive 0): POSITION must be float VEC3"});
}

// Each file in testdata/bad has a test above, and the corpus is complete.
TEST(GltfBadCorpus, EveryFileHasATest) {
  const std::set<std::string> tested = {"truncated_json.gltf",
                                        "not_json.gltf",
                                        "missing_buffer.gltf",
                                        "short_buffer.gltf",
                                        "accessor_out_of_range.gltf",
                                        "index_out_of_range.gltf",
                                        "lines_mode.gltf",
                                        "nan_vertex.gltf",
                                        "reflectance_negative.gltf",
                                        "reflectance_above_one.gltf",
                                        "negative_emissive_strength.gltf",
                                        "degenerate_triangles.gltf",
                                        "unknown_light_type.gltf",
                                        "directional_light.gltf",
                                        "missing_material.gltf",
                                        "unknown_extras_key.gltf",
                                        "extras_not_object.gltf",
                                        "negative_spot_exponent.gltf",
                                        "zero_luminance_light.gltf",
                                        "truncated.glb",
                                        "node_cycle.gltf",
                                        "orthographic_camera.gltf",
                                        "position_not_float.gltf"};
  std::set<std::string> present;
  for (const auto& entry : fs::directory_iterator(kBad)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".gltf" || ext == ".glb") present.insert(entry.path().filename().string());
  }
  EXPECT_EQ(present, tested) << "testdata/bad and the tests above disagree";
  EXPECT_GE(present.size(), 18u);
}

TEST(GltfReader, MissingFileIsNotFound) {
  const StatusOr<Scene> scene = ReadGltfScene(kBad + "no_such_file.gltf");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kNotFound);
  EXPECT_NE(scene.status().message().find("no_such_file.gltf: file not found"), std::string::npos)
      << scene.status().message();
}

TEST(GltfReader, NeverModifiesInputs) {
  std::vector<std::string> paths = {kTestdata + "/default/conference_room.gltf",
                                    kTestdata + "/default/conference_room.bin"};
  for (const auto& entry : fs::directory_iterator(kBad)) paths.push_back(entry.path().string());
  std::vector<std::string> before;
  std::vector<fs::file_time_type> times;
  for (const std::string& p : paths) {
    before.push_back(ReadBytes(p));
    times.push_back(fs::last_write_time(p));
  }
  for (const std::string& p : paths) ReadGltfScene(p).status().IgnoreError();
  for (size_t i = 0; i < paths.size(); ++i) {
    EXPECT_EQ(ReadBytes(paths[i]), before[i]) << paths[i] << " changed";
    EXPECT_EQ(fs::last_write_time(paths[i]), times[i]) << paths[i] << " was written";
  }
}

// ------------------------------------------------------------ Round trip.

double Rel(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

// The manifest rounds every number to 9 significant digits ("units" says so),
// so a reference value r is only known to within half a unit in its 9th digit:
// 0.5e-8 |r| at most. This is the tightest bound a reader can meet (a relative
// 1e-9 is below the manifest's own rounding); a reader's real error is ~1e-15.
double NineDigitTolerance(double r) {
  if (r == 0.0) return 1e-12;
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(r))) - 8) + 1e-12;
}

Vec3 ToVec3(const json& j) { return Vec3(j.at(0), j.at(1), j.at(2)); }
Rgb ToRgb(const json& j) { return Rgb(j.at(0), j.at(1), j.at(2)); }

// The manifest (written by testdata/generate_testdata.py from the very data it
// wrote) is what a correct reader finds, in depth-first node order.
TEST(GltfReader, RoundTripsEveryManifestScene) {
  const std::string manifest_path = kTestdata + "/manifest.json";
  std::ifstream in(manifest_path);
  ASSERT_TRUE(in) << manifest_path << " is missing";
  const json manifest = json::parse(in);
  int read = 0;
  for (const json& entry : manifest.at("scenes")) {
    const std::string file = entry.at("file");
    const std::string path = kTestdata + "/" + file;
    if (!fs::exists(path) && file.rfind("peers/", 0) == 0) {
      std::cout << "skipping " << file << " (peer scene not present)\n";
      continue;
    }
    SCOPED_TRACE(file);
    // The manifest describes the files as written: no coplanar clipping
    // (the SPLASH-2 room's board lies inside its back wall).
    GltfReadOptions as_written;
    as_written.clip_coplanar_overlaps = false;
    const StatusOr<Scene> result = ReadGltfScene(path, as_written);
    ASSERT_TRUE(result.ok()) << result.status();
    const Scene& scene = *result;
    ++read;

    const json& surfaces = entry.at("surfaces");
    ASSERT_EQ(scene.surfaces.size(), surfaces.size());
    EXPECT_EQ(static_cast<size_t>(entry.at("surface_count")), scene.surfaces.size());
    EXPECT_EQ(static_cast<int>(entry.at("triangle_count")), scene.TriangleCount());
    EXPECT_NEAR(scene.TotalAreaM2(), entry.at("total_area_m2").get<double>(),
                NineDigitTolerance(entry.at("total_area_m2")));
    EXPECT_LE(Rel(scene.EmittedFluxLm(), entry.at("emitted_flux_lm")), 1e-6)
        << scene.EmittedFluxLm() << " lm vs " << entry.at("emitted_flux_lm");
    for (size_t i = 0; i < surfaces.size(); ++i) {
      const Surface& s = scene.surfaces[i];
      const json& e = surfaces[i];
      const Material& m = scene.materials[s.material];
      EXPECT_EQ(s.name, e.at("name").get<std::string>()) << "surface " << i;
      EXPECT_EQ(static_cast<int>(s.triangles.size()), e.at("triangles").get<int>()) << s.name;
      EXPECT_NEAR(s.AreaM2(), e.at("area_m2").get<double>(), NineDigitTolerance(e.at("area_m2")))
          << s.name;
      // The manifest holds 9 significant digits.
      EXPECT_LE((m.reflectance - ToRgb(e.at("reflectance"))).abs().maxCoeff(), 1e-9) << s.name;
      const Rgb emission = ToRgb(e.at("emission_luminance_cd_per_m2"));
      EXPECT_LE((m.emission_luminance_cd_per_m2 - emission).abs().maxCoeff(),
                1e-8 * std::max(1.0, emission.maxCoeff()))
          << s.name << ": " << m.emission_luminance_cd_per_m2.transpose();
      if (e.contains("area_weighted_normal_m2")) {
        Vec3 n = Vec3::Zero();
        for (const Triangle& t : s.triangles) n += 0.5 * t.ScaledNormal();
        EXPECT_LE((n - ToVec3(e.at("area_weighted_normal_m2"))).norm(), 1e-6)
            << s.name << " faces " << n.transpose() << " (winding)";
      }
    }

    const json& lights = entry.at("lights");
    ASSERT_EQ(scene.lights.size(), lights.size());
    for (size_t i = 0; i < lights.size(); ++i) {
      const Light& l = scene.lights[i];
      const json& e = lights[i];
      EXPECT_EQ(l.name, e.at("name").get<std::string>());
      EXPECT_EQ(ToString(l.type), e.at("type").get<std::string>()) << l.name;
      EXPECT_LE(Rel(l.flux_lm, e.at("flux_lm")), 1e-6) << l.name << ": " << l.flux_lm;
      EXPECT_LE(Rel(l.OnAxisIntensityCd(), e.at("intensity_cd")), 1e-6) << l.name;
      EXPECT_LE((l.position_m - ToVec3(e.at("position_m"))).norm(), 1e-6) << l.name;
      if (l.type == LightType::kSpot) {
        EXPECT_LE((l.direction - ToVec3(e.at("direction"))).norm(), 1e-6) << l.name;
        EXPECT_LE(std::abs(l.exponent - e.at("exponent").get<double>()), 1e-6) << l.name;
      }
      EXPECT_NEAR(Luminance(l.color), 1.0, 1e-12) << l.name;
      if (e.contains("luminous_efficacy_lm_per_w")) {
        ASSERT_TRUE(l.luminous_efficacy_lm_per_w.has_value()) << l.name;
        EXPECT_DOUBLE_EQ(*l.luminous_efficacy_lm_per_w,
                         e.at("luminous_efficacy_lm_per_w").get<double>());
      } else {
        EXPECT_FALSE(l.luminous_efficacy_lm_per_w.has_value()) << l.name;
      }
    }

    const json& cameras = entry.at("cameras");
    ASSERT_EQ(scene.cameras.size(), cameras.size());
    for (size_t i = 0; i < cameras.size(); ++i) {
      const Camera& c = scene.cameras[i];
      const json& e = cameras[i];
      EXPECT_EQ(c.name, e.at("name").get<std::string>());
      if (e.contains("position_m"))
        EXPECT_LE((c.position_m - ToVec3(e.at("position_m"))).norm(), 1e-6) << c.name;
      if (e.contains("forward"))
        EXPECT_LE((c.forward - ToVec3(e.at("forward"))).norm(), 1e-6) << c.name;
      if (e.contains("up")) EXPECT_LE((c.up - ToVec3(e.at("up"))).norm(), 1e-6) << c.name;
      if (e.contains("yfov_rad")) EXPECT_NEAR(c.yfov_rad, e.at("yfov_rad").get<double>(), 1e-9);
      if (e.contains("aspect_ratio"))
        EXPECT_NEAR(c.aspect_ratio, e.at("aspect_ratio").get<double>(), 1e-9);
    }
  }
  EXPECT_GE(read, 7) << "the manifest should list the analytic and default scenes";
}

// ------------------------------------------------------------ Tiny glTF.

std::string Base64(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// Builds a small glTF in memory: meshes of float positions (+ optional uint16
// indices) in one buffer, nodes as JSON.
class TinyGltf {
 public:
  TinyGltf() {
    doc_ = {{"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", json::array()}}}},
            {"nodes", json::array()},
            {"meshes", json::array()},
            {"materials", json::array()},
            {"accessors", json::array()},
            {"bufferViews", json::array()}};
  }

  int AddMaterial(const std::string& name, const Rgb& base_color) {
    doc_["materials"].push_back(
        {{"name", name},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", {base_color[0], base_color[1], base_color[2], 1.0}}}}});
    return static_cast<int>(doc_["materials"].size()) - 1;
  }

  // material < 0: the primitive has no material.
  int AddMesh(const std::string& name, const std::vector<Vec3>& positions,
              const std::vector<uint16_t> indices, int material) {
    json prim = {{"attributes", {{"POSITION", AddView(positions)}}}};
    if (!indices.empty()) prim["indices"] = AddView(indices);
    if (material >= 0) prim["material"] = material;
    doc_["meshes"].push_back({{"name", name}, {"primitives", {prim}}});
    return static_cast<int>(doc_["meshes"].size()) - 1;
  }

  // Adds a node; a root (listed in the scene) unless `parent` >= 0.
  int AddNode(json node, int parent = -1) {
    doc_["nodes"].push_back(std::move(node));
    const int index = static_cast<int>(doc_["nodes"].size()) - 1;
    if (parent < 0) {
      doc_["scenes"][0]["nodes"].push_back(index);
    } else {
      doc_["nodes"][parent]["children"].push_back(index);
    }
    return index;
  }

  void AddLights(const json& lights) {
    doc_["extensionsUsed"] = {"KHR_lights_punctual"};
    doc_["extensions"]["KHR_lights_punctual"]["lights"] = lights;
  }
  void AddCamera(const json& camera) { doc_["cameras"].push_back(camera); }

  enum class BufferIn { kBase64, kExternalFile, kGlbChunk };

  // Writes dir/name (+ dir/name.bin for an external buffer); returns the path.
  std::string Write(const std::string& dir, const std::string& name, BufferIn where) const {
    json doc = doc_;
    json buffer = {{"byteLength", bin_.size()}};
    if (where == BufferIn::kBase64) {
      buffer["uri"] = "data:application/octet-stream;base64," + Base64(bin_);
    } else if (where == BufferIn::kExternalFile) {
      buffer["uri"] = name + ".bin";
      WriteBytes(dir + "/" + name + ".bin", bin_);
    }
    doc["buffers"] = json::array({buffer});
    const std::string path = dir + "/" + name;
    const bool glb = name.size() > 4 && name.substr(name.size() - 4) == ".glb";
    if (!glb) {
      WriteBytes(path, doc.dump(1));
      return path;
    }
    std::string js = doc.dump();
    while (js.size() % 4) js += ' ';
    std::string bin = where == BufferIn::kGlbChunk ? bin_ : "";
    while (bin.size() % 4) bin += '\0';
    std::string out = "glTF";
    auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    const uint32_t total = 12 + 8 + js.size() + (bin.empty() ? 0 : 8 + bin.size());
    u32(2);
    u32(total);
    u32(static_cast<uint32_t>(js.size()));
    u32(0x4E4F534Au);
    out += js;
    if (!bin.empty()) {
      u32(static_cast<uint32_t>(bin.size()));
      u32(0x004E4942u);
      out += bin;
    }
    WriteBytes(path, out);
    return path;
  }

 private:
  int AddView(const std::vector<Vec3>& positions) {
    std::string bytes;
    for (const Vec3& p : positions)
      for (int k = 0; k < 3; ++k) {
        const float f = static_cast<float>(p[k]);
        bytes.append(reinterpret_cast<const char*>(&f), 4);
      }
    return AddAccessor(bytes, 5126, positions.size(), "VEC3");
  }
  int AddView(const std::vector<uint16_t>& indices) {
    std::string bytes(reinterpret_cast<const char*>(indices.data()), 2 * indices.size());
    return AddAccessor(bytes, 5123, indices.size(), "SCALAR");
  }
  int AddAccessor(std::string bytes, int component_type, size_t count, const char* type) {
    while (bin_.size() % 4) bin_ += '\0';
    doc_["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes.size()}});
    bin_ += bytes;
    doc_["accessors"].push_back({{"bufferView", doc_["bufferViews"].size() - 1},
                                 {"componentType", component_type},
                                 {"count", count},
                                 {"type", type}});
    return static_cast<int>(doc_["accessors"].size()) - 1;
  }

  json doc_;
  std::string bin_;
};

// Unit square at y = 0, counter-clockwise seen from +Y (its front faces +Y).
const std::vector<Vec3> kSquare = {{0, 0, 0}, {1, 0, 0}, {1, 0, -1}, {0, 0, -1}};
const std::vector<uint16_t> kSquareIndices = {0, 1, 2, 0, 2, 3};

void ExpectNear(const Vec3& got, const Vec3& want, double tol, const std::string& what) {
  EXPECT_LE((got - want).norm(), tol)
      << what << ": got " << got.transpose() << ", want " << want.transpose();
}

// Parent T(1,0,0) R_y(90°) S(2) over child T(0,1,0): world = Tp Rp Sp Tc v.
TEST(GltfReader, ComposesParentScaleRotationTranslation) {
  const ScopedTempDir tmp("transform");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  const int mesh = g.AddMesh("tri", {{0, 0, 0}, {1, 0, 0}, {0, 0, -1}}, {}, grey);
  const double s = std::sqrt(0.5);
  const int parent = g.AddNode({{"name", "Parent"},
                                {"translation", {1, 0, 0}},
                                {"rotation", {0, s, 0, s}},
                                {"scale", {2, 2, 2}}});
  g.AddNode({{"name", "Child"}, {"mesh", mesh}, {"translation", {0, 1, 0}}}, parent);
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "transform.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->surfaces.size(), 1u);
  const Surface& surface = scene->surfaces[0];
  EXPECT_EQ(surface.name, "Child");
  EXPECT_EQ(surface.source, "node 1 'Child' (mesh 0 'tri')");
  ASSERT_EQ(surface.triangles.size(), 1u);
  // R_y(90°) maps (x, y, z) to (z, y, -x).
  const Triangle& t = surface.triangles[0];
  ExpectNear(t.p0, Vec3(1, 2, 0), 1e-6, "p0");
  ExpectNear(t.p1, Vec3(1, 2, -2), 1e-6, "p1");
  ExpectNear(t.p2, Vec3(-1, 2, 0), 1e-6, "p2");
  EXPECT_NEAR(t.AreaM2(), 0.5 * 2 * 2, 1e-9);
  ExpectNear(t.Normal(), Vec3(0, 1, 0), 1e-9, "normal");
}

// The same transform given as a column-major matrix reads identically.
TEST(GltfReader, MatrixEqualsTrs) {
  const ScopedTempDir tmp("matrix");
  const std::string dir = tmp.path();
  const Eigen::Affine3d trs = Eigen::Translation3d(0.5, 2, -1) *
                              Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) *
                              Eigen::Scaling(1.5, 0.5, 2.0);
  const Eigen::Quaterniond q(trs.linear() * Eigen::Scaling(1 / 1.5, 1 / 0.5, 1 / 2.0));
  std::vector<double> m(trs.matrix().data(), trs.matrix().data() + 16);
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  const int mesh = g.AddMesh("square", kSquare, kSquareIndices, grey);
  g.AddNode({{"name", "ByTrs"},
             {"mesh", mesh},
             {"translation", {0.5, 2, -1}},
             {"rotation", {q.x(), q.y(), q.z(), q.w()}},
             {"scale", {1.5, 0.5, 2.0}}});
  g.AddNode({{"name", "ByMatrix"}, {"mesh", mesh}, {"matrix", m}});
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "matrix.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->surfaces.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const Triangle& a = scene->surfaces[0].triangles[i];
    const Triangle& b = scene->surfaces[1].triangles[i];
    for (int k = 0; k < 3; ++k) {
      ExpectNear(a.vertex(k), trs * kSquare[kSquareIndices[3 * i + k]], 1e-9, "TRS vertex");
      ExpectNear(b.vertex(k), a.vertex(k), 1e-9, "matrix vertex");
    }
  }
}

// A mirror (scale -1 in x) would turn the square's front to -Y; the reader
// swaps the winding so the front stays +Y.
TEST(GltfReader, NegativeDeterminantKeepsTheFront) {
  const ScopedTempDir tmp("mirror");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  const int mesh = g.AddMesh("square", kSquare, kSquareIndices, grey);
  g.AddNode({{"name", "Plain"}, {"mesh", mesh}});
  const int mirror = g.AddNode({{"name", "Mirror"}, {"scale", {-1, 1, 1}}});
  g.AddNode({{"name", "Mirrored"}, {"mesh", mesh}}, mirror);
  // Two mirrors cancel: no flip.
  const int twice = g.AddNode({{"name", "Twice"}, {"scale", {-1, 1, 1}}}, mirror);
  g.AddNode({{"name", "MirroredTwice"}, {"mesh", mesh}, {"translation", {0, 1, 0}}}, twice);
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "mirror.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->surfaces.size(), 3u);
  for (const Surface& s : scene->surfaces) {
    EXPECT_NEAR(s.AreaM2(), 1.0, 1e-9) << s.name;
    for (const Triangle& t : s.triangles) ExpectNear(t.Normal(), Vec3(0, 1, 0), 1e-9, s.name);
  }
  const Surface& mirrored = scene->surfaces[scene->FindSurface("Mirrored")];
  EXPECT_NEAR(mirrored.triangles[0].Centroid().x(), -2.0 / 3.0, 1e-9) << "x was not mirrored";
}

double FittedExponent(double inner, double outer) {
  return std::log(0.5) / std::log(std::cos(0.5 * (inner + outer)));
}

TEST(GltfReader, SpotExponentFittedToCone) {
  const ScopedTempDir tmp("spot_fit");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  g.AddNode({{"name", "Floor"}, {"mesh", g.AddMesh("square", kSquare, kSquareIndices, grey)}});
  g.AddLights({{{"name", "cone"},
                {"type", "spot"},
                {"intensity", 800.0},
                {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}},
               {{"name", "default_cone"},
                {"type", "spot"},
                {"intensity", 100.0},
                {"spot", json::object()}}});
  const double s = std::sqrt(0.5);
  // Rotation -90° about x turns -Z into -Y: the spots point down.
  g.AddNode({{"name", "Cone"},
             {"translation", {0, 3, 0}},
             {"rotation", {-s, 0, 0, s}},
             {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g.AddNode({{"name", "DefaultCone"},
             {"translation", {1, 3, 0}},
             {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "spot_fit.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->lights.size(), 2u);
  const Light& cone = scene->lights[0];
  EXPECT_EQ(cone.name, "Cone");
  EXPECT_EQ(cone.source, "node 1 'Cone' (light 0 'cone')");
  EXPECT_EQ(cone.type, LightType::kSpot);
  const double n = FittedExponent(0.1, 0.5);  // ≈ 7.5
  EXPECT_NEAR(cone.exponent, n, 1e-12);
  EXPECT_NEAR(cone.flux_lm, 2 * kPi * 800.0 / (n + 1), 1e-9);
  EXPECT_NEAR(cone.OnAxisIntensityCd(), 800.0, 1e-9) << "intensity is the on-axis candela";
  // The fitted beam is at half intensity half-way between the cone angles.
  EXPECT_NEAR(cone.IntensityCd(std::cos(0.3)), 400.0, 1e-9);
  ExpectNear(cone.direction, Vec3(0, -1, 0), 1e-12, "direction");
  ExpectNear(cone.position_m, Vec3(0, 3, 0), 1e-12, "position");
  // glTF's default cone (0, π/4): half angle π/8.
  const Light& def = scene->lights[1];
  EXPECT_NEAR(def.exponent, FittedExponent(0.0, kPi / 4), 1e-6);
  EXPECT_NEAR(def.IntensityCd(std::cos(kPi / 8)), 50.0, 1e-6);
  ExpectNear(def.direction, Vec3(0, 0, -1), 1e-12, "unrotated node aims along -Z");
}

TEST(GltfReader, SpotExponentFromExtrasAndPointLight) {
  const ScopedTempDir tmp("lights");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  g.AddNode({{"name", "Floor"}, {"mesh", g.AddMesh("square", kSquare, kSquareIndices, grey)}});
  g.AddLights({{{"type", "spot"},
                {"intensity", 1000.0},
                {"color", {1.0, 0.5, 0.25}},
                {"spot", {{"outerConeAngle", 0.3}}}},
               {{"name", "bulb"}, {"type", "point"}, {"intensity", 50.0}}});
  g.AddNode({{"name", "Spot"},
             {"translation", {0, 3, 0}},
             {"rotation", {-std::sqrt(0.5), 0, 0, std::sqrt(0.5)}},
             {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}},
             {"extras", {{"radiopt", {{"exponent", 20}, {"luminous_efficacy_lm_per_w", 90}}}}}});
  g.AddNode(
      {{"translation", {0, 2, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "lights.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->lights.size(), 2u);
  const Light& spot = scene->lights[0];
  EXPECT_DOUBLE_EQ(spot.exponent, 20.0) << "extras override the cone";
  EXPECT_NEAR(spot.flux_lm, 2 * kPi * 1000.0 / 21.0, 1e-9);
  ASSERT_TRUE(spot.luminous_efficacy_lm_per_w.has_value());
  EXPECT_DOUBLE_EQ(*spot.luminous_efficacy_lm_per_w, 90.0);
  EXPECT_NEAR(Luminance(spot.color), 1.0, 1e-12);
  EXPECT_NEAR(spot.color[1] / spot.color[0], 0.5, 1e-12) << "hue kept";
  const Light& bulb = scene->lights[1];
  EXPECT_EQ(bulb.name, "bulb") << "unnamed node falls back to the light's name";
  EXPECT_EQ(bulb.type, LightType::kPoint);
  EXPECT_NEAR(bulb.flux_lm, 4 * kPi * 50.0, 1e-9);
  EXPECT_FALSE(bulb.luminous_efficacy_lm_per_w.has_value());
}

TEST(GltfReader, MaterialsEmissionAndDefault) {
  const ScopedTempDir tmp("materials");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int lamp = g.AddMaterial("Lamp", Rgb(0.2, 0.3, 0.4));
  g.AddNode({{"name", "Lamp"}, {"mesh", g.AddMesh("lamp", kSquare, kSquareIndices, lamp)}});
  g.AddNode({{"name", "Plain"},
             {"mesh", g.AddMesh("plain", kSquare, kSquareIndices, -1)},
             {"translation", {0, 1, 0}}});
  std::string path = g.Write(dir, "materials.gltf", TinyGltf::BufferIn::kBase64);
  // Add emission by editing the JSON (the builder has no emissive helper).
  json doc = json::parse(ReadBytes(path));
  doc["materials"][0]["emissiveFactor"] = {1.0, 0.5, 0.25};
  doc["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = 40.0;
  WriteBytes(path, doc.dump());
  const StatusOr<Scene> scene = ReadGltfScene(path);
  ASSERT_TRUE(scene.ok()) << scene.status();
  const Material& m = scene->materials[scene->surfaces[0].material];
  EXPECT_EQ(m.source, "material 0 'Lamp'");
  EXPECT_LE((m.reflectance - Rgb(0.2, 0.3, 0.4)).abs().maxCoeff(), 1e-12);
  EXPECT_LE((m.emission_luminance_cd_per_m2 - Rgb(40, 20, 10)).abs().maxCoeff(), 1e-12);
  const Material& d = scene->materials[scene->surfaces[1].material];
  EXPECT_EQ(d.name, kDefaultMaterialName);
  EXPECT_LE((d.reflectance - Rgb::Constant(0.5)).abs().maxCoeff(), 0.0);
  EXPECT_FALSE(d.IsEmitter());
  EXPECT_NEAR(scene->EmittedFluxLm(), kPi * Luminance(Rgb(40, 20, 10)) * 1.0, 1e-9);
}

TEST(GltfReader, CameraFrame) {
  const ScopedTempDir tmp("camera");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  g.AddNode({{"name", "Floor"}, {"mesh", g.AddMesh("square", kSquare, kSquareIndices, grey)}});
  g.AddCamera({{"name", "cam"},
               {"type", "perspective"},
               {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"aspectRatio", 1.25}}}});
  // Yaw 90° about +Y: forward -Z turns to -X, up stays +Y.
  g.AddNode({{"name", "Eye"},
             {"camera", 0},
             {"translation", {3, 1.5, 0}},
             {"rotation", {0, std::sqrt(0.5), 0, std::sqrt(0.5)}}});
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "camera.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->cameras.size(), 1u);
  const Camera& c = scene->cameras[0];
  EXPECT_EQ(c.name, "Eye");
  ExpectNear(c.position_m, Vec3(3, 1.5, 0), 1e-12, "position");
  ExpectNear(c.forward, Vec3(-1, 0, 0), 1e-12, "forward");
  ExpectNear(c.up, Vec3(0, 1, 0), 1e-12, "up");
  EXPECT_DOUBLE_EQ(c.yfov_rad, 0.8);
  EXPECT_DOUBLE_EQ(c.aspect_ratio, 1.25);
}

// .gltf and .glb, with the buffer embedded (base64 / BIN chunk) or in an
// external .bin, all read to the same scene.
TEST(GltfReader, GlbAndGltfEmbeddedOrExternalAgree) {
  const ScopedTempDir tmp("containers");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb(0.3, 0.4, 0.5));
  const int mesh = g.AddMesh("square", kSquare, kSquareIndices, grey);
  g.AddNode({{"name", "Floor"}, {"mesh", mesh}, {"translation", {0, 0.5, 0}}});
  const std::vector<std::string> paths = {
      g.Write(dir, "embedded.gltf", TinyGltf::BufferIn::kBase64),
      g.Write(dir, "external.gltf", TinyGltf::BufferIn::kExternalFile),
      g.Write(dir, "embedded.glb", TinyGltf::BufferIn::kGlbChunk),
      g.Write(dir, "external.glb", TinyGltf::BufferIn::kExternalFile)};
  std::vector<Scene> scenes;
  for (const std::string& p : paths) {
    StatusOr<Scene> scene = ReadGltfScene(p);
    ASSERT_TRUE(scene.ok()) << p << ": " << scene.status();
    scenes.push_back(std::move(*scene));
  }
  for (size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE(paths[i]);
    ASSERT_EQ(scenes[i].surfaces.size(), 1u);
    const Surface& s = scenes[i].surfaces[0];
    EXPECT_EQ(s.name, "Floor");
    ASSERT_EQ(s.triangles.size(), 2u);
    for (size_t t = 0; t < 2; ++t)
      for (int k = 0; k < 3; ++k)
        ExpectNear(s.triangles[t].vertex(k), kSquare[kSquareIndices[3 * t + k]] + Vec3(0, 0.5, 0),
                   0.0, "vertex");
    EXPECT_LE((scenes[i].materials[s.material].reflectance - Rgb(0.3, 0.4, 0.5)).abs().maxCoeff(),
              1e-12);
  }
  // Without its .bin the external .glb is a missing file.
  fs::remove(dir + "/external.glb.bin");
  const StatusOr<Scene> missing = ReadGltfScene(dir + "/external.glb");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound) << missing.status();
}

TEST(GltfReader, NonIndexedGeometry) {
  const ScopedTempDir tmp("non_indexed");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Grey", Rgb::Constant(0.5));
  std::vector<Vec3> corners;
  for (uint16_t i : kSquareIndices) corners.push_back(kSquare[i]);
  g.AddNode({{"name", "Floor"}, {"mesh", g.AddMesh("soup", corners, {}, grey)}});
  const StatusOr<Scene> scene =
      ReadGltfScene(g.Write(dir, "soup.gltf", TinyGltf::BufferIn::kBase64));
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->TriangleCount(), 2);
  EXPECT_NEAR(scene->TotalAreaM2(), 1.0, 1e-12);
}

// Problems are collected, not reported one at a time.
TEST(GltfReader, ReportsEveryProblemAtOnce) {
  const ScopedTempDir tmp("many");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int bright = g.AddMaterial("TooBright", Rgb(1.5, 0.5, 0.5));
  const int mesh = g.AddMesh("square", kSquare, kSquareIndices, bright);
  g.AddNode({{"name", "A"}, {"mesh", mesh}});
  g.AddNode({{"name", "A"}, {"mesh", mesh}, {"extras", {{"radiopt", {{"colour", 1}}}}}});
  g.AddLights({{{"name", "sun"}, {"type", "directional"}}});
  g.AddNode({{"name", "Sun"}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  std::string path = g.Write(dir, "many.gltf", TinyGltf::BufferIn::kBase64);
  json doc = json::parse(ReadBytes(path));
  doc["meshes"][0]["primitives"].push_back(doc["meshes"][0]["primitives"][0]);
  doc["meshes"][0]["primitives"][1]["mode"] = 0;
  WriteBytes(path, doc.dump());
  const StatusOr<Scene> scene = ReadGltfScene(path);
  ASSERT_FALSE(scene.ok());
  const std::string& m = scene.status().message();
  for (const char* part :
       {"many.gltf: mesh 0 'square' primitive 1: mode 0 (POINTS) is not supported",
        "many.gltf: node 1 'A': unknown key 'colour' in extras.radiopt",
        "many.gltf: node 2 'Sun' (light 0 'sun'): directional lights are not supported",
        "many.gltf: material 0 'TooBright': reflectance"})
    EXPECT_NE(m.find(part), std::string::npos) << "missing \"" << part << "\" in:\n" << m;
}

TEST(GltfReader, RejectTexturesOption) {
  const ScopedTempDir tmp("textures");
  const std::string dir = tmp.path();
  TinyGltf g;
  const int grey = g.AddMaterial("Tiled", Rgb::Constant(0.5));
  g.AddNode({{"name", "Floor"}, {"mesh", g.AddMesh("square", kSquare, kSquareIndices, grey)}});
  std::string path = g.Write(dir, "textured.gltf", TinyGltf::BufferIn::kBase64);
  json doc = json::parse(ReadBytes(path));
  doc["images"] = {{{"uri", "tiles_not_there.png"}}};
  doc["textures"] = {{{"source", 0}}};
  doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  WriteBytes(path, doc.dump());
  // By default the texture counts (its mean colour), so a missing image is
  // an error naming it.
  const StatusOr<Scene> missing = ReadGltfScene(path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("image 0"), std::string::npos) << missing.status();
  EXPECT_NE(missing.status().message().find("tiles_not_there.png"), std::string::npos)
      << missing.status();
  GltfReadOptions options;
  options.reject_textures = true;
  const StatusOr<Scene> rejected = ReadGltfScene(path, options);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.status().message().find("material 0 'Tiled': has a texture"),
            std::string::npos)
      << rejected.status();
}

// ------------------------------------------------- Exporters: what real exporters write.

const std::string kExporters = kTestdata + "/exporters/";
const std::string kBlender = kTestdata + "/blender/";

std::vector<std::string> SurfaceNames(const Scene& scene) {
  std::vector<std::string> names;
  for (const Surface& s : scene.surfaces) names.push_back(s.name);
  return names;
}

bool HasWarning(const Scene& scene, const std::string& part) {
  for (const std::string& w : scene.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

void ExpectRefused(const std::string& path, const std::vector<std::string>& parts) {
  const StatusOr<Scene> scene = ReadGltfScene(path);
  ASSERT_FALSE(scene.ok()) << path << " was accepted";
  EXPECT_EQ(scene.status().message().rfind(path, 0), 0u) << scene.status();
  for (const std::string& part : parts)
    EXPECT_NE(scene.status().message().find(part), std::string::npos)
        << "lacks \"" << part << "\": " << scene.status();
}

TEST(GltfExporters, DuplicateNodeNamesGetUniqueStableNames) {
  const StatusOr<Scene> scene = ReadGltfScene(kExporters + "duplicate_node_names.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(SurfaceNames(*scene), (std::vector<std::string>{"Floor", "Floor (node 1)"}));
  EXPECT_TRUE(HasWarning(*scene, "node 1 'Floor': the name 'Floor' is already used by node 0"));
}

TEST(GltfExporters, NamelessNodeIsNamedByItsIndex) {
  const StatusOr<Scene> scene = ReadGltfScene(kExporters + "unnamed_mesh_node.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(SurfaceNames(*scene), (std::vector<std::string>{"node 0"}));
  EXPECT_TRUE(HasWarning(*scene, "node 0: the node and its mesh have no name"));
}

TEST(GltfExporters, EachMaterialOfAMeshIsOneSurface) {
  const StatusOr<Scene> scene = ReadGltfScene(kExporters + "mixed_materials.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(SurfaceNames(*scene), (std::vector<std::string>{"Floor/Grey", "Floor/Red"}));
  EXPECT_EQ(scene->materials[scene->surfaces[1].material].name, "Red");
  EXPECT_NEAR(scene->surfaces[1].AreaM2(), 1.0, 1e-9);
}

TEST(GltfExporters, QuantizedPositions) {
  const StatusOr<Scene> scene = ReadGltfScene(kExporters + "quantized_positions.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->surfaces.size(), 1u);
  EXPECT_NEAR(scene->surfaces[0].AreaM2(), 1.0, 1e-6);
  // Modelled facing -Y; the node's mirroring z scale keeps the front there.
  EXPECT_LT(scene->surfaces[0].triangles[0].Normal().y(), -0.999);
}

TEST(GltfExporters, GpuInstancesBecomeSurfaces) {
  const StatusOr<Scene> scene = ReadGltfScene(kExporters + "gpu_instanced.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(SurfaceNames(*scene), (std::vector<std::string>{"Floor[0]", "Floor[1]", "Floor[2]"}));
  EXPECT_NEAR(scene->surfaces[2].triangles[0].p0.x(), 4.0, 1e-9);
  EXPECT_NEAR(scene->TotalAreaM2(), 3.0, 1e-9);
}

TEST(GltfExporters, OptionalExtensionWarnsRequiredOneIsRefused) {
  const StatusOr<Scene> scene = ReadGltfScene(kExporters + "unknown_optional_extension.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->warnings,
            (std::vector<std::string>{"optional extension KHR_materials_transmission is not read "
                                      "by radiopt and is ignored"}));
  ExpectRefused(kExporters + "unknown_required_extension.gltf",
                {"requires extension KHR_materials_transmission"});
}

TEST(GltfExporters, CompressedMeshesAreRefusedSayingHowToExport) {
  ExpectRefused(
      kBlender + "draco_required.gltf",
      {"KHR_draco_mesh_compression", "export it again without compression", "Compression off"});
  ExpectRefused(kExporters + "meshopt_required.gltf",
                {"EXT_meshopt_compression", "export it again without compression"});
  // One message, not one per accessor.
  const StatusOr<Scene> draco = ReadGltfScene(kBlender + "draco_required.gltf");
  EXPECT_EQ(draco.status().message().find('\n'), std::string::npos) << draco.status();
}

TEST(GltfExporters, BuffersOutsideTheFolderAreNotRead) {
  ExpectRefused(kExporters + "buffer_outside_folder.gltf",
                {"'../../../../../../../../etc/passwd' is outside the glTF's folder"});
  ExpectRefused(kExporters + "buffer_absolute_path.gltf",
                {"'/etc/passwd' is outside the glTF's folder"});
}

TEST(GltfExporters, HugeScaleIsAnErrorNamingTheNode) {
  ExpectRefused(kExporters + "huge_scale.gltf",
                {"node 0 'Floor' (mesh 0 'floor_mesh'): the node's world transform makes its "
                 "geometry non-finite"});
}

TEST(GltfExporters, UndecodableTextureNamesTheImage) {
  ExpectRefused(kExporters + "undecodable_texture.gltf",
                {"image 0 'junk': cannot decode the texture", "radiopt reads PNG and JPEG"});
}

TEST(GltfExporters, AbsurdEmissionIsRefused) {
  ExpectRefused(kExporters + "emissive_strength_1e300.gltf",
                {"material 1 'Blinding': emission 1e+300 cd/m2 is beyond any real light source",
                 "check emissiveFactor and emissiveStrength"});
}

// The textured desk of the Blender office: reflectance = baseColorFactor
// (absent: 1) x the mean linear colour of desk_wood.png, computed here
// from the PNG itself.
TEST(GltfExporters, TexturedDeskReflectanceIsTheTextureMean) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load((kBlender + "desk_wood.png").c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr) << stbi_failure_reason();
  Rgb mean = Rgb::Zero();
  for (int i = 0; i < w * h; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double v = px[3 * i + c] / 255.0;
      mean[c] += v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    }
  }
  stbi_image_free(px);
  mean /= w * h;
  const StatusOr<Scene> scene = ReadGltfScene(kBlender + "office.glb");
  ASSERT_TRUE(scene.ok()) << scene.status();
  const int desk = scene->FindSurface("Desk");
  ASSERT_GE(desk, 0);
  const Rgb rho = scene->materials[scene->surfaces[desk].material].reflectance;
  EXPECT_LE((rho - mean).abs().maxCoeff(), 1e-12) << rho.transpose() << " vs " << mean.transpose();
  // Two wood tones, not Blender's factor 1 nor grey.
  EXPECT_GT(rho[0], rho[2] + 0.1);
  EXPECT_LT(rho.maxCoeff(), 0.7);
}

TEST(GltfExporters, BlenderChairsShareOneMesh) {
  const StatusOr<Scene> scene = ReadGltfScene(kBlender + "office_chairs.glb");
  ASSERT_TRUE(scene.ok()) << scene.status();
  for (const char* name : {"Chair", "Chair.001", "Chair.002", "Chair.003"})
    EXPECT_GE(scene->FindSurface(name), 0) << name;
}

}  // namespace
}  // namespace radiopt
