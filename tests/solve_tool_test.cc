// Runs radiopt_solve as a user would: the default scene with calculation
// points, bad flags, bad points files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using radiopt_testing::RunTool;
using radiopt_testing::ToolRun;

const std::string kTool = radiopt_testing::ToolPath("radiopt_solve");
const std::string kTestdata = RADIOPT_TESTDATA_DIR;

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("radiopt_solve_tool_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(SolveTool, WritesSolutionForTheDefaultSceneWithPoints) {
  const std::string out = TempDir("default");
  fs::create_directories(out);
  const std::string points = out + "/points.json";
  WriteText(points, R"({"points": [
      {"name": "DeskCentre", "position": [0, 0.75, 0], "normal": [0, 1, 0]},
      {"name": "MidAir", "position": [0, 1.5, 0], "normal": [0, 1, 0]}]})");
  const ToolRun run = RunTool(kTool, {"--out=" + out, "--points=" + points, "--threads=2"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(out + "/solution.json");
  ASSERT_TRUE(in) << "no solution.json";
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["surfaces"].size(), 21u);
  bool found_desk = false;
  for (const auto& s : j["surfaces"]) {
    EXPECT_GT(s["area_m2"].get<double>(), 0.0);
    EXPECT_LE(s["min_illuminance_lux"].get<double>(),
              s["mean_illuminance_lux"].get<double>() + 1e-9);
    EXPECT_GE(s["max_illuminance_lux"].get<double>(),
              s["mean_illuminance_lux"].get<double>() - 1e-9);
    if (s["name"] == "DeskTop") {
      found_desk = true;
      // Four 3000 lm panels and a 1000 lm spot over a 6 x 4 m room: some
      // hundreds of lux on the desk.
      EXPECT_GT(s["mean_illuminance_lux"].get<double>(), 100.0);
      EXPECT_LT(s["mean_illuminance_lux"].get<double>(), 2000.0);
    }
  }
  EXPECT_TRUE(found_desk);
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][0]["name"], "DeskCentre");
  EXPECT_GT(j["points"][0]["illuminance_lux"].get<double>(), 0.0);
  // A closed room absorbs what it emits (within the solver's accuracy).
  const double emitted = j["totals"]["emitted_flux_lm"].get<double>();
  EXPECT_NEAR(emitted, 14400.0, 1e-3);
  EXPECT_NEAR(j["totals"]["absorbed_flux_lm"].get<double>(), emitted, 0.03 * emitted);
  // The pictures: PNG signature and a glTF binary header.
  for (const char* png : {"/render.png", "/falsecolor.png"}) {
    const std::string bytes = radiopt_testing::Slurp(out + png);
    ASSERT_GT(bytes.size(), 8u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  EXPECT_EQ(radiopt_testing::Slurp(out + "/baked.glb").substr(0, 4), "glTF");
  fs::remove_all(out);
}

// stderr is a file here, not a terminal: progress comes as plain lines (no
// carriage returns or escape sequences), one phase after another, and
// --quiet silences it while the summary line stays.
TEST(SolveTool, ProgressIsPlainLinesInALogAndQuietSilencesIt) {
  const std::string out = TempDir("progress");
  const std::string scene = kTestdata + "/analytic/lamp_box.gltf";
  const ToolRun run = RunTool(kTool, {"--scene=" + scene, "--out=" + out, "--noimages"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const size_t refinement = run.err.find("refinement 1/7  ");
  const size_t solve_done = run.err.find("solve 1/1  ");
  EXPECT_NE(refinement, std::string::npos) << run.err;
  EXPECT_NE(solve_done, std::string::npos) << run.err;
  EXPECT_LT(refinement, solve_done) << "phases out of order:\n" << run.err;
  EXPECT_EQ(run.err.find('\r'), std::string::npos) << "carriage return in a log";
  EXPECT_EQ(run.err.find('\x1b'), std::string::npos) << "escape sequence in a log";

  const ToolRun quiet =
      RunTool(kTool, {"--scene=" + scene, "--out=" + out, "--noimages", "--quiet"});
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("refinement"), std::string::npos) << quiet.err;
  EXPECT_EQ(quiet.err.find("solve "), std::string::npos) << quiet.err;
  EXPECT_NE(quiet.err.find("converged"), std::string::npos) << "summary missing:\n" << quiet.err;
  fs::remove_all(out);
}

TEST(SolveTool, BadFlagsExitTwoNamingTheFlag) {
  for (const std::string& flag :
       {std::string("--bf_threshold=0"), std::string("--bf_threshold=2"),
        std::string("--visibility_samples=0"), std::string("--quadrature_points=13"),
        std::string("--tolerance=-1"), std::string("--threads=-3"),
        std::string("--min_element_area=0"), std::string("--max_refinement_passes=1000"),
        std::string("--cluster_source_error_factor=1.5"),
        std::string("--near_occluder_bf_factor=1.5")}) {
    const ToolRun run = RunTool(kTool, {flag, "--out=" + TempDir("badflag")});
    EXPECT_EQ(run.exit_code, 2) << flag;
    const std::string name = flag.substr(0, flag.find('='));
    EXPECT_NE(run.err.find(name), std::string::npos) << run.err;
  }
  EXPECT_EQ(RunTool(kTool, {"stray"}).exit_code, 2);
}

TEST(SolveTool, BadInputsExitOneAndWriteNothing) {
  const std::string out = TempDir("badinput");
  fs::create_directories(out);
  const std::string points = out + "/points.json";
  WriteText(points, R"({"points": [{"name": "A", "position": [0, 1], "normal": [0, 1, 0]}]})");
  ToolRun run = RunTool(kTool, {"--out=" + out, "--points=" + points});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(points), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out + "/solution.json"));

  run = RunTool(kTool, {"--out=" + out, "--scene=" + kTestdata + "/bad/nan_vertex.gltf"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("nan_vertex.gltf"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out + "/solution.json"));
  fs::remove_all(out);
}

// Every real-exporter fixture solves with a plausible energy
// balance and no warning, or fails naming the file, element and what to do;
// an inside-out room is solved but said to be inside out.
TEST(SolveTool, ExporterFixturesSolveOrFailClearly) {
  const std::string out = TempDir("exporters");
  // (The small exporters/ files have no light: reader tests only.)
  for (const char* file :
       {"blender/office.glb", "blender/office_inward.glb", "blender/office_chairs.glb"}) {
    SCOPED_TRACE(file);
    fs::remove_all(out);
    const ToolRun run = RunTool(kTool, {"--out=" + out, "--scene=" + kTestdata + "/" + file});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
    std::ifstream in(out + "/solution.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& e = j.at("energy");
    const double emitted = e.at("emitted_flux_lm");
    EXPECT_GT(emitted, 0.0);
    EXPECT_NEAR(e.at("absorbed_front_lm").get<double>() + e.at("absorbed_back_lm").get<double>() +
                    e.at("escaped_lm").get<double>(),
                emitted, 0.02 * emitted);
    EXPECT_TRUE(j.at("warnings").empty()) << j.at("warnings");
  }
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"blender/draco_required.gltf", "export it again without compression"},
      {"exporters/meshopt_required.gltf", "export it again without compression"},
      {"exporters/unknown_required_extension.gltf",
       "requires extension KHR_materials_transmission"},
      {"exporters/buffer_outside_folder.gltf", "is outside the glTF's folder"},
      {"exporters/huge_scale.gltf", "node 0 'Floor'"},
      {"exporters/emissive_strength_1e300.gltf", "material 1 'Blinding'"}};
  for (const auto& [file, part] : refused) {
    SCOPED_TRACE(file);
    fs::remove_all(out);
    const ToolRun run = RunTool(kTool, {"--out=" + out, "--scene=" + kTestdata + "/" + file});
    EXPECT_EQ(run.exit_code, 1);
    EXPECT_NE(run.err.find(file), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(part), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(out + "/solution.json"));
  }
  fs::remove_all(out);
  const ToolRun run =
      RunTool(kTool, {"--out=" + out, "--scene=" + kTestdata + "/exporters/inside_out_room.gltf"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("warning: 100.0 % of the emitted flux"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("'Room' (100.0 %): is the mesh inside out? set doubleSided or flip its "
                         "normals"),
            std::string::npos)
      << run.err;
  std::ifstream in(out + "/solution.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("warnings").size(), 1u);
  EXPECT_EQ(j.at("energy").at("back_faces")[0].at("surface"), "Room");
  fs::remove_all(out);
}

}  // namespace
