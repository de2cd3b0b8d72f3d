// Photometric luminaires in glTF scenes: node extras
// {"radiopt": {"photometry": "file.ies"}} on a KHR_lights_punctual node
// (README "Luminaire photometry"), read from testdata/photometry/ and from
// variants of its example written to a temporary folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kPhotometryDir = std::string(RADIOPT_TESTDATA_DIR) + "/photometry/";
const std::string kExample = kPhotometryDir + "conference_room_deko.gltf";
const char kLdt[] = "DekoLight_acrux_565315.ldt";

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// A temporary folder holding a variant of the example and the photometry files.
class Variant {
 public:
  explicit Variant(const std::string& name)
      : dir_(fs::temp_directory_path() /
             ("radiopt_photometric_light_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* f : {kLdt, "RAB_3.ies"}) fs::copy_file(kPhotometryDir + f, dir_ / f);
    gltf_ = ReadJson(kExample);
  }
  ~Variant() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  json& gltf() { return gltf_; }
  // The node of the first light.
  json& light_node() {
    for (json& n : gltf_["nodes"])
      if (n.contains("extensions") && n["extensions"].contains("KHR_lights_punctual")) return n;
    return gltf_["nodes"][0];
  }
  StatusOr<Scene> Read() {
    path_ = (dir_ / "room.gltf").string();
    std::ofstream(path_) << gltf_.dump();
    return ReadGltfScene(path_);
  }
  const std::string& path() const { return path_; }
  std::string dir() const { return dir_.string(); }

 private:
  fs::path dir_;
  json gltf_;
  std::string path_;
};

TEST(PhotometricGltf, ExampleReadsThreeDownlights) {
  StatusOr<Scene> scene = ReadGltfScene(kExample);
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<PhotometricTable> table = ReadPhotometryFile(kPhotometryDir + kLdt);
  ASSERT_TRUE(table.ok()) << table.status();
  ASSERT_EQ(scene->lights.size(), 3u);
  for (const Light& l : scene->lights) {
    EXPECT_EQ(l.type, LightType::kPhotometric) << l.name;
    ASSERT_TRUE(l.photometry) << l.name;
    EXPECT_EQ(l.photometry_file, kLdt);
    EXPECT_NEAR(l.flux_lm, table->flux_lm, 1e-9 * table->flux_lm);
    EXPECT_NEAR(l.rated_power_w, 6.9, 1e-12);
    ASSERT_TRUE(l.luminous_efficacy_lm_per_w.has_value());
    EXPECT_NEAR(l.flux_lm / *l.luminous_efficacy_lm_per_w, 6.9, 1e-9);  // Watts.
    EXPECT_NEAR(l.direction.norm(), 1.0, 1e-12);
    EXPECT_NEAR(l.photometry_c0.norm(), 1.0, 1e-12);
    EXPECT_NEAR(l.photometry_c0.dot(l.direction), 0.0, 1e-12);
    EXPECT_NEAR(l.OnAxisIntensityCd(), table->IntensityCd(0.0, 0.0), 1e-9);
  }
  // Downlight1 hangs straight down with its node +X along world +X.
  const Light& first = scene->lights[scene->FindLight("Downlight1")];
  EXPECT_NEAR((first.direction - Vec3(0, -1, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((first.photometry_c0 - Vec3(1, 0, 0)).norm(), 0.0, 1e-9);
  // C90 is node +Y = world −Z for this node (rotation −90° about X): a
  // direction 30° off the nadir in that plane gets the table's C = 90 value.
  const Vec3 toward(0, -std::cos(kPi / 6), -std::sin(kPi / 6));
  EXPECT_NEAR(first.IntensityTowardCd(toward), table->IntensityCd(90.0, 30.0), 1e-9);
}

TEST(PhotometricGltf, IntensityIsAMultiplierAndFrameFollowsTheNode) {
  Variant v("multiplier");
  v.gltf()["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 0.5;
  json& node = v.light_node();
  // The parent 'LightingTrack' turns 30° about Y; the node's own rotation
  // Ry(60°) Rx(−90°) then gives world Ry(90°) Rx(−90°): nadir −Y, node +X to
  // world −Z.
  const Eigen::Quaterniond q =
      Eigen::AngleAxisd(kPi / 3, Vec3::UnitY()) * Eigen::AngleAxisd(-kPi / 2, Vec3::UnitX());
  node["rotation"] = {q.x(), q.y(), q.z(), q.w()};
  StatusOr<Scene> scene = v.Read();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const Light& l = scene->lights[scene->FindLight("Downlight1")];
  ASSERT_TRUE(l.photometry);
  EXPECT_NEAR(l.flux_lm, 0.5 * l.photometry->flux_lm, 1e-9);
  EXPECT_NEAR(l.rated_power_w, 0.5 * 6.9, 1e-12);
  EXPECT_NEAR((l.direction - Vec3(0, -1, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((l.photometry_c0 - Vec3(0, 0, -1)).norm(), 0.0, 1e-9);
}

// An IES tilt table (RAB_7 with the made-up table of make_tilt_files.py:
// 0/30/60/90° -> 1/0.9/0.75/0.6) scales the luminaire by its factor at the
// aim's angle from straight down, whether the table is in the file
// (TILT=INCLUDE) or in a tilt file beside it; the glTF multiplier stays
// what the node says.
TEST(PhotometricGltf, TiltTableScalesByTheAimsAngleFromDown) {
  const std::shared_ptr<const PhotometricTable> untilted = [] {
    StatusOr<PhotometricTable> t = ReadPhotometryFile(kPhotometryDir + "RAB_7.ies");
    EXPECT_TRUE(t.ok()) << t.status();
    return std::make_shared<const PhotometricTable>(*t);
  }();
  struct Case {
    double tilt_deg;
    double factor;
  };
  for (const char* file : {"RAB_7_tilt_include.ies", "RAB_7_tilt_file.ies"}) {
    for (const Case& c : {Case{0.0, 1.0}, Case{45.0, 0.825}, Case{70.0, 0.7}, Case{120.0, 0.6}}) {
      Variant v(std::string("tilt_") + std::to_string(static_cast<int>(c.tilt_deg)));
      for (const char* f : {"RAB_7_tilt_include.ies", "RAB_7_tilt_file.ies", "RAB_7_tilt.tlt"})
        fs::copy_file(kPhotometryDir + f, fs::path(v.dir()) / f);
      v.gltf()["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = 0.5;
      json& node = v.light_node();
      node["extras"]["radiopt"]["photometry"] = file;
      // Rx(θ − 90°) turns the node's −Z to θ from straight down (the parent
      // turns about Y only, which keeps that angle).
      const Eigen::Quaterniond q(
          Eigen::AngleAxisd((c.tilt_deg - 90.0) * kPi / 180.0, Vec3::UnitX()));
      node["rotation"] = {q.x(), q.y(), q.z(), q.w()};
      StatusOr<Scene> scene = v.Read();
      ASSERT_TRUE(scene.ok()) << file << ": " << scene.status();
      const Light& l = scene->lights[scene->FindLight("Downlight1")];
      ASSERT_TRUE(l.photometry);
      ASSERT_FALSE(l.photometry->tilt.empty()) << file;
      EXPECT_NEAR(std::acos(-l.direction.y()) * 180.0 / kPi, c.tilt_deg, 1e-9);
      EXPECT_NEAR(l.photometry_tilt_factor, c.factor, 1e-12) << file << " at " << c.tilt_deg;
      // The candela values are RAB_7's, so the table's flux is the same and
      // only the factor changes the light.
      EXPECT_NEAR(l.photometry->flux_lm, untilted->flux_lm, 1e-9);
      EXPECT_NEAR(l.rated_flux_lm, 0.5 * c.factor * untilted->flux_lm, 1e-9);
      EXPECT_NEAR(l.flux_lm, l.rated_flux_lm, 1e-12);
      EXPECT_NEAR(l.IntensityTowardCd(l.direction), 0.5 * c.factor * untilted->IntensityCd(0, 0),
                  1e-9);
      EXPECT_NEAR(PhotometricMultiplier(l), 0.5, 1e-12);
      // Power does not follow the tilt (the lamp draws the same), efficacy does.
      EXPECT_NEAR(l.rated_power_w, 0.5 * untilted->input_power_w, 1e-12);
      ASSERT_TRUE(l.luminous_efficacy_lm_per_w);
      EXPECT_NEAR(*l.luminous_efficacy_lm_per_w,
                  c.factor * untilted->flux_lm / untilted->input_power_w, 1e-9);
    }
  }
}

// Each broken variant: one problem, naming the glTF, the node and the cause.
TEST(PhotometricGltf, BadReferencesNameTheNodeAndTheFile) {
  struct Case {
    const char* name;
    json photometry;
    const char* extra_key;  // Added beside "photometry" (or "").
    const char* expected;   // Part of the message.
    StatusCode code;
  };
  const Case cases[] = {
      {"missing", "no_such.ies", "", "extras.radiopt.photometry: 'no_such.ies' not found",
       StatusCode::kInvalidArgument},
      {"escape", "../RAB_3.ies", "", "must be a relative path inside the glTF's folder",
       StatusCode::kInvalidArgument},
      {"absolute", kPhotometryDir + "RAB_3.ies", "",
       "must be a relative path inside the glTF's folder", StatusCode::kInvalidArgument},
      {"not_string", 7, "", "extras.radiopt.photometry must be a file name",
       StatusCode::kInvalidArgument},
      {"extension", "room.gltf", "", "must end in .ies (IES LM-63) or .ldt",
       StatusCode::kInvalidArgument},
      {"exponent", kLdt, "exponent", "extras.radiopt.exponent and extras.radiopt.photometry",
       StatusCode::kInvalidArgument},
      {"efficacy", kLdt, "luminous_efficacy_lm_per_w", "exclude each other",
       StatusCode::kInvalidArgument},
      {"dimming", kLdt, "dimming", "extras.radiopt.dimming 12 must be within [0, 1]",
       StatusCode::kInvalidArgument},
  };
  for (const Case& c : cases) {
    Variant v(c.name);
    json& node = v.light_node();
    node["extras"]["radiopt"]["photometry"] = c.photometry;
    if (std::string(c.extra_key) != "") node["extras"]["radiopt"][c.extra_key] = 12.0;
    StatusOr<Scene> scene = v.Read();
    ASSERT_FALSE(scene.ok()) << c.name;
    EXPECT_EQ(scene.status().code(), c.code) << c.name << ": " << scene.status();
    const std::string& m = scene.status().message();
    EXPECT_EQ(m.find('\n'), std::string::npos) << c.name << ": more than one problem:\n" << m;
    EXPECT_EQ(m.rfind(v.path() + ": node ", 0), 0u) << c.name << ": " << m;
    EXPECT_NE(m.find("'Downlight1'"), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.expected), std::string::npos) << c.name << ": " << m;
  }
  // A malformed photometry file: its own line-numbered message, inside the
  // glTF's (every line still starts with the glTF's path).
  Variant v("malformed");
  std::ofstream(v.dir() + "/broken.ies") << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 4 1 0 0 0\n";
  v.light_node()["extras"]["radiopt"]["photometry"] = "broken.ies";
  StatusOr<Scene> scene = v.Read();
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("broken.ies: line 3: unknown photometric type 4"),
            std::string::npos)
      << scene.status();
  EXPECT_EQ(scene.status().message().rfind(v.path() + ": ", 0), 0u) << scene.status();
}

}  // namespace
}  // namespace radiopt
