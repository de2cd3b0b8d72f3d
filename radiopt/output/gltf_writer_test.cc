#include "radiopt/output/gltf_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "radiopt/base/file_util.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kDefaultScene =
    std::string(RADIOPT_TESTDATA_DIR) + "/default/conference_room.gltf";

// A fresh, empty folder per test.
std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("radiopt_gltf_writer_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

double RelativeError(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}

// What DesignSpace::Apply does to a freed surface: it gets a material of
// its own (here appended with no glTF index, the case the writer must
// resolve by appending a glTF material).
Material& SplitMaterial(Scene* scene, const std::string& surface) {
  const int s = scene->FindSurface(surface);
  EXPECT_GE(s, 0) << surface;
  Material copy = scene->materials[scene->surfaces[s].material];
  copy.gltf_material = -1;
  copy.name = surface;
  scene->materials.push_back(copy);
  scene->surfaces[s].material = static_cast<int>(scene->materials.size()) - 1;
  return scene->materials.back();
}

// Every parameter the optimiser can change, surface by surface and light by
// light, plus the geometry the writer must not touch.
void ExpectSameScene(const Scene& expected, const Scene& actual) {
  ASSERT_EQ(actual.surfaces.size(), expected.surfaces.size());
  ASSERT_EQ(actual.lights.size(), expected.lights.size());
  for (size_t i = 0; i < expected.surfaces.size(); ++i) {
    const Surface& e = expected.surfaces[i];
    const Surface& a = actual.surfaces[i];
    ASSERT_EQ(a.name, e.name);
    const Material& em = expected.materials[e.material];
    const Material& am = actual.materials[a.material];
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(RelativeError(am.reflectance[k], em.reflectance[k]), 1e-12)
          << e.name << " reflectance channel " << k << ": " << am.reflectance[k] << " vs "
          << em.reflectance[k];
      EXPECT_LE(
          RelativeError(am.emission_luminance_cd_per_m2[k], em.emission_luminance_cd_per_m2[k]),
          1e-12)
          << e.name << " luminance channel " << k << ": " << am.emission_luminance_cd_per_m2[k]
          << " vs " << em.emission_luminance_cd_per_m2[k];
    }
    ASSERT_EQ(a.triangles.size(), e.triangles.size()) << e.name;
    double worst_m = 0.0;
    for (size_t t = 0; t < e.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        worst_m = std::max(worst_m, (a.triangles[t].vertex(k) - e.triangles[t].vertex(k)).norm());
    EXPECT_LE(worst_m, 1e-12) << e.name << ": geometry moved";
  }
  for (size_t i = 0; i < expected.lights.size(); ++i) {
    const Light& e = expected.lights[i];
    const Light& a = actual.lights[i];
    ASSERT_EQ(a.name, e.name);
    EXPECT_EQ(a.type, e.type) << e.name;
    EXPECT_LE(RelativeError(a.flux_lm, e.flux_lm), 1e-12)
        << e.name << " flux " << a.flux_lm << " vs " << e.flux_lm;
    EXPECT_LE((a.position_m - e.position_m).norm(), 1e-12) << e.name << ": the light moved";
    if (e.type == LightType::kSpot) {
      EXPECT_LE((a.direction - e.direction.normalized()).norm(), 1e-9)
          << e.name << " direction " << a.direction.transpose() << " vs "
          << e.direction.transpose();
      EXPECT_LE(RelativeError(a.exponent, e.exponent), 1e-12)
          << e.name << " exponent " << a.exponent << " vs " << e.exponent;
    }
    EXPECT_EQ(a.luminous_efficacy_lm_per_w.has_value(), e.luminous_efficacy_lm_per_w.has_value())
        << e.name;
  }
}

TEST(GltfWriter, ReaderFillsGltfIndices) {
  StatusOr<Scene> scene = ReadGltfScene(kDefaultScene);
  ASSERT_TRUE(scene.ok()) << scene.status();
  const Surface& desk = scene->surfaces[scene->FindSurface("DeskTop")];
  EXPECT_EQ(desk.gltf_node, 8) << "DeskTop is node 8 of the default scene";
  EXPECT_EQ(scene->materials[desk.material].gltf_material, 3) << "material 3 'Wood'";
  const Light& spot3 = scene->lights[scene->FindLight("Spot3")];
  EXPECT_EQ(spot3.gltf_node, 26);
  EXPECT_EQ(spot3.gltf_light, 2);
}

TEST(GltfWriter, DefaultSceneRoundTripsEveryChangedParameter) {
  StatusOr<std::string> input_before = ReadFileToString(kDefaultScene);
  ASSERT_TRUE(input_before.ok());
  StatusOr<Scene> original = ReadGltfScene(kDefaultScene);
  ASSERT_TRUE(original.ok()) << original.status();
  Scene optimized = *original;

  // Lights: flux, aim and beam.
  Light& spot1 = optimized.lights[optimized.FindLight("Spot1")];
  spot1.flux_lm = 1234.5;
  spot1.exponent = 22.25;
  spot1.direction = Vec3(0.3, -0.9, 0.2).normalized();
  Light& spot2 = optimized.lights[optimized.FindLight("Spot2")];
  spot2.direction = Vec3(0.9, -0.3, -0.3).normalized();
  spot2.flux_lm = 0.0;
  Light& spot3 = optimized.lights[optimized.FindLight("Spot3")];
  spot3.direction = -spot3.direction;  // Straight up from straight-ish down: a half turn.
  spot3.exponent = 1.0;
  // Emission of a panel, split from nothing shared (its own material).
  SplitMaterial(&optimized, "CeilingLight1").emission_luminance_cd_per_m2 =
      Rgb(2000.0, 1900.0, 1800.0);
  // A panel switched off in place (its material is not shared).
  optimized.materials[optimized.surfaces[optimized.FindSurface("CeilingLight2")].material]
      .emission_luminance_cd_per_m2 = Rgb::Zero();
  // Reflectance of one wall out of the four that share "WallPaint".
  SplitMaterial(&optimized, "WallNorth").reflectance = Rgb(0.8, 0.75, 0.675);
  // And a dim panel below 1 cd/m² (strength < 1).
  optimized.materials[optimized.surfaces[optimized.FindSurface("CeilingLight4")].material]
      .emission_luminance_cd_per_m2 = Rgb::Constant(0.25);

  const std::string dir = TempDir("default");
  const std::string out = dir + "/conference_room_optimized.gltf";
  Status status = WriteOptimizedGltf(kDefaultScene, optimized, out);
  ASSERT_TRUE(status.ok()) << status;

  StatusOr<Scene> reread = ReadGltfScene(out);
  ASSERT_TRUE(reread.ok()) << reread.status();
  ExpectSameScene(optimized, *reread);
  // The other walls keep the paint.
  const Material& south =
      reread->materials[reread->surfaces[reread->FindSurface("WallSouth")].material];
  EXPECT_NEAR(south.reflectance[0], 0.64, 1e-15);

  // Self-contained, and the input untouched.
  StatusOr<std::string> text = ReadFileToString(out);
  ASSERT_TRUE(text.ok());
  const json j = json::parse(*text);
  for (const json& b : j["buffers"])
    EXPECT_EQ(b["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
  bool strength_used = false;
  for (const json& e : j["extensionsUsed"]) strength_used |= e == "KHR_materials_emissive_strength";
  EXPECT_TRUE(strength_used);
  EXPECT_EQ(j["materials"].size(), 14u)
      << "13 + one for WallNorth; CeilingLight1's split copy reuses its unshared slot";
  StatusOr<std::string> input_after = ReadFileToString(kDefaultScene);
  ASSERT_TRUE(input_after.ok());
  EXPECT_TRUE(*input_after == *input_before) << "the input file changed";
  fs::remove_all(dir);
}

TEST(GltfWriter, UnchangedSceneKeepsItsValues) {
  StatusOr<Scene> original = ReadGltfScene(kDefaultScene);
  ASSERT_TRUE(original.ok()) << original.status();
  const std::string dir = TempDir("unchanged");
  const std::string out = dir + "/same.glb";
  ASSERT_TRUE(WriteOptimizedGltf(kDefaultScene, *original, out).ok());
  StatusOr<Scene> reread = ReadGltfScene(out);
  ASSERT_TRUE(reread.ok()) << reread.status();
  ExpectSameScene(*original, *reread);
  fs::remove_all(dir);
}

// A scene whose lights sit under rotated, non-uniformly scaled parents, one
// of them given by a `matrix` and one by a sheared matrix, with a mesh
// shared by two nodes. Buffers are external (nested.bin) and must be inlined.
std::string WriteNestedScene(const std::string& dir) {
  const float positions[] = {-1, 0, 1, 1, 0, 1, 1, 0, -1, -1, 0, -1};
  const uint16_t indices[] = {0, 1, 2, 0, 2, 3};
  std::string bin(sizeof positions + sizeof indices, '\0');
  std::memcpy(bin.data(), positions, sizeof positions);
  std::memcpy(bin.data() + sizeof positions, indices, sizeof indices);
  EXPECT_TRUE(WriteFileAtomically(dir + "/nested.bin", bin).ok());

  auto quat = [](double angle, Vec3 axis) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis.normalized()));
    return json::array({q.x(), q.y(), q.z(), q.w()});
  };
  // A rotation × positive scale as a column-major matrix.
  Eigen::Matrix4d trs = Eigen::Matrix4d::Identity();
  trs.block<3, 3>(0, 0) =
      Eigen::AngleAxisd(0.7, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix() *
      Vec3(1.5, 0.5, 2.0).asDiagonal();
  trs.block<3, 1>(0, 3) = Vec3(0.3, -0.2, 0.4);
  Eigen::Matrix4d shear = Eigen::Matrix4d::Identity();
  shear(0, 1) = 0.4;
  shear(2, 0) = -0.3;
  shear.block<3, 1>(0, 3) = Vec3(-0.5, 0.1, 0.2);
  auto matrix = [](const Eigen::Matrix4d& m) {
    json a = json::array();
    for (int k = 0; k < 16; ++k) a.push_back(m.data()[k]);
    return a;
  };
  json spot_extras = {{"radiopt", {{"exponent", 12.0}, {"luminous_efficacy_lm_per_w", 90.0}}}};
  json gltf = {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"KHR_lights_punctual"}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 5}}}}},
      {"nodes",
       {{{"name", "Root"},
         {"children", {1}},
         {"rotation", quat(0.6, Vec3(1, 1, 0))},
         {"scale", {1.0, 2.0, 0.5}},
         {"translation", {0.5, 3.0, -1.0}}},
        {{"name", "Arm"},
         {"children", {2, 3, 4}},
         {"rotation", quat(1.2, Vec3(0, 1, 0.3))},
         {"translation", {0.2, 0.1, 0.3}}},
        {{"name", "SpotTRS"},
         {"rotation", quat(-0.9, Vec3(1, 0.2, 0))},
         {"scale", {1.0, 1.0, 3.0}},
         {"extras", spot_extras},
         {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
        {{"name", "SpotMatrix"},
         {"matrix", matrix(trs)},
         {"extras", spot_extras},
         {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}},
        {{"name", "SpotShear"},
         {"matrix", matrix(shear)},
         {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}},
        {{"name", "Floors"}, {"children", {6, 7, 8}}, {"translation", {0.0, -1.0, 0.0}}},
        {{"name", "FloorA"}, {"mesh", 0}},
        {{"name", "FloorB"}, {"mesh", 0}, {"translation", {3.0, 0.0, 0.0}}},
        {{"name", "Bulb"},
         {"translation", {0.0, 2.0, 0.0}},
         {"extensions", {{"KHR_lights_punctual", {{"light", 3}}}}}}}},
      {"meshes",
       {{{"name", "floor_mesh"},
         {"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}}}}}},
      {"materials",
       {{{"name", "Grey"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.4, 0.5, 0.6, 1.0}}}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {-1, 0, -1}},
         {"max", {1, 0, 1}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", sizeof positions}},
        {{"buffer", 0}, {"byteOffset", sizeof positions}, {"byteLength", sizeof indices}}}},
      {"buffers", {{{"uri", "nested.bin"}, {"byteLength", bin.size()}}}},
      {"extensions",
       {{"KHR_lights_punctual",
         {{"lights",
           {{{"type", "spot"}, {"intensity", 500.0}, {"spot", {{"outerConeAngle", 0.7}}}},
            {{"type", "spot"}, {"intensity", 800.0}, {"spot", {{"outerConeAngle", 0.7}}}},
            {{"type", "spot"},
             {"intensity", 300.0},
             {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}},
            {{"type", "point"}, {"intensity", 100.0}}}}}}}}};
  const std::string path = dir + "/nested.gltf";
  EXPECT_TRUE(WriteFileAtomically(path, gltf.dump(1)).ok());
  return path;
}

TEST(GltfWriter, AimsLightsUnderNestedRotatedParents) {
  const std::string dir = TempDir("nested");
  const std::string input = WriteNestedScene(dir);
  StatusOr<Scene> original = ReadGltfScene(input);
  ASSERT_TRUE(original.ok()) << original.status();
  ASSERT_EQ(original->lights.size(), 4u);
  StatusOr<std::string> input_before = ReadFileToString(input);
  ASSERT_TRUE(input_before.ok());

  Scene optimized = *original;
  const Vec3 directions[] = {Vec3(0.1, -1, 0.2), Vec3(-0.7, -0.2, 0.5), Vec3(0.3, 0.4, -0.8)};
  const char* spots[] = {"SpotTRS", "SpotMatrix", "SpotShear"};
  for (int k = 0; k < 3; ++k) {
    Light& l = optimized.lights[optimized.FindLight(spots[k])];
    ASSERT_EQ(l.type, LightType::kSpot) << spots[k];
    l.direction = directions[k].normalized();
    l.flux_lm *= 1.5 + k;
    l.exponent += 3.5 * (k + 1);
  }
  optimized.lights[optimized.FindLight("Bulb")].flux_lm = 4321.0;
  // FloorB shares its mesh with FloorA: the writer must clone it.
  SplitMaterial(&optimized, "FloorB").reflectance = Rgb(0.1, 0.2, 0.3);

  for (const char* name : {"out.gltf", "out.glb"}) {
    const std::string out = dir + "/" + name;
    Status status = WriteOptimizedGltf(input, optimized, out);
    ASSERT_TRUE(status.ok()) << status;
    StatusOr<Scene> reread = ReadGltfScene(out);
    ASSERT_TRUE(reread.ok()) << name << ": " << reread.status();
    SCOPED_TRACE(name);
    ExpectSameScene(optimized, *reread);
    const Material& a = reread->materials[reread->surfaces[reread->FindSurface("FloorA")].material];
    EXPECT_NEAR(a.reflectance[2], 0.6, 1e-15) << "FloorA keeps the shared material";
  }
  // The TRS spot stays TRS; the matrix spot becomes TRS; the sheared one
  // keeps its matrix; the shared mesh was cloned, not changed.
  StatusOr<std::string> text = ReadFileToString(dir + "/out.gltf");
  ASSERT_TRUE(text.ok());
  const json j = json::parse(*text);
  EXPECT_FALSE(j["nodes"][2].contains("matrix"));
  EXPECT_EQ(j["nodes"][2]["scale"], json({1.0, 1.0, 3.0}));
  EXPECT_FALSE(j["nodes"][3].contains("matrix"));
  EXPECT_TRUE(j["nodes"][3].contains("rotation"));
  EXPECT_TRUE(j["nodes"][4].contains("matrix"));
  EXPECT_EQ(j["meshes"].size(), 2u);
  EXPECT_EQ(j["nodes"][6]["mesh"], 0);
  EXPECT_EQ(j["nodes"][7]["mesh"], 1);
  EXPECT_EQ(j["nodes"][2]["extras"]["radiopt"]["luminous_efficacy_lm_per_w"], 90.0)
      << "other extras are kept";
  StatusOr<std::string> input_after = ReadFileToString(input);
  ASSERT_TRUE(input_after.ok());
  EXPECT_TRUE(*input_after == *input_before) << "the input file changed";
  fs::remove_all(dir);
}

TEST(GltfWriter, RefusesToOverwriteTheInputOrAMismatchedScene) {
  StatusOr<Scene> scene = ReadGltfScene(kDefaultScene);
  ASSERT_TRUE(scene.ok()) << scene.status();
  Status same = WriteOptimizedGltf(kDefaultScene, *scene, kDefaultScene);
  EXPECT_EQ(same.code(), StatusCode::kInvalidArgument) << same;
  EXPECT_NE(same.message().find("never overwrites"), std::string::npos) << same;

  const std::string dir = TempDir("errors");
  Status ext = WriteOptimizedGltf(kDefaultScene, *scene, dir + "/out.obj");
  EXPECT_EQ(ext.code(), StatusCode::kInvalidArgument) << ext;

  Scene renamed = *scene;
  renamed.surfaces[renamed.FindSurface("DeskTop")].name = "Desk";
  Status mismatch = WriteOptimizedGltf(kDefaultScene, renamed, dir + "/out.gltf");
  EXPECT_EQ(mismatch.code(), StatusCode::kInvalidArgument) << mismatch;
  EXPECT_NE(mismatch.message().find("conference_room.gltf: the scene does not match the file: "
                                    "surface 'Desk': node 8 'DeskTop' names another surface"),
            std::string::npos)
      << mismatch;
  EXPECT_FALSE(fs::exists(dir + "/out.gltf"));

  Status missing = WriteOptimizedGltf(dir + "/missing.gltf", *scene, dir + "/out.gltf");
  EXPECT_EQ(missing.code(), StatusCode::kNotFound) << missing;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radiopt
