// Runs radiopt_reference as a user would: the lamp box (a closed room lit
// by an emitting tile) traced and compared with radiopt_solve's answer, a
// solution of another scene, and bad flags.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using radiopt_testing::RunTool;
using radiopt_testing::ToolPath;
using radiopt_testing::ToolRun;

const std::string kTestdata = RADIOPT_TESTDATA_DIR;

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("radiopt_reference_tool_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

TEST(ReferenceTool, TracesAndComparesWithTheEngine) {
  const std::string out = TempDir("lamp_box");
  const std::string scene = kTestdata + "/analytic/lamp_box.gltf";
  const ToolRun solve =
      RunTool(ToolPath("radiopt_solve"),
              {"--scene=" + scene, "--out=" + out + "/solve", "--images=false", "--quiet"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const ToolRun run = RunTool(ToolPath("radiopt_reference"),
                              {"--scene=" + scene, "--compare=" + out + "/solve/solution.json",
                               "--out=" + out, "--photons=400000", "--threads=2"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("radiopt vs reference: area-weighted L1"), std::string::npos) << run.out;
  std::ifstream in(out + "/reference.json");
  ASSERT_TRUE(in) << "no reference.json";
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["photons"], 400000);
  // A closed room: what is emitted is absorbed (to the tracer's noise).
  const double emitted = j["energy"]["emitted_lm"].get<double>();
  EXPECT_GT(emitted, 0.0);
  EXPECT_NEAR(j["energy"]["absorbed_front_lm"].get<double>(), emitted, 0.005 * emitted);
  EXPECT_EQ(j["energy"]["escaped_lm"].get<double>(), 0.0);
  // The engine is exact to the bench's measured ~1e-7 on this room, so the
  // comparison measures the reference's noise, which is small.
  const double l1 = j["comparison"]["l1_relative"].get<double>();
  const double noise = j["comparison"]["reference_standard_error_relative"].get<double>();
  EXPECT_GT(noise, 0.0);
  EXPECT_LT(l1, 4.0 * noise + 2e-3) << "radiopt and the reference disagree on the lamp box";
  for (const auto& s : j["surfaces"]) {
    ASSERT_TRUE(s.contains("engine_lux")) << s.dump();
    EXPECT_GE(s["standard_error_lux"].get<double>(), 0.0);
  }
}

// Points from a points.json: traced, written, compared by name with the
// solution's points; a solution without them is refused naming the point.
TEST(ReferenceTool, TracesCalculationPointsAndComparesThem) {
  const std::string out = TempDir("points");
  fs::create_directories(out);
  const std::string scene = kTestdata + "/analytic/lamp_box.gltf";
  const std::string points = out + "/points.json";
  std::ofstream(points) << R"({"points": [
    {"name": "floor middle", "position": [0.0, 0.0, 0.0], "normal": [0, 1, 0]},
    {"name": "wall", "position": [-1.0, 1.0, 0.3], "normal": [1, 0, 0]}]})";
  const ToolRun solve =
      RunTool(ToolPath("radiopt_solve"), {"--scene=" + scene, "--points=" + points,
                                          "--out=" + out + "/solve", "--images=false", "--quiet"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const ToolRun run = RunTool(
      ToolPath("radiopt_reference"),
      {"--scene=" + scene, "--points=" + points, "--compare=" + out + "/solve/solution.json",
       "--out=" + out, "--photons=1000", "--paths_per_point=64000", "--threads=2"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("radiopt points vs reference: RMS"), std::string::npos) << run.out;
  std::ifstream in(out + "/reference.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][0]["name"], "floor middle");
  EXPECT_EQ(j["point_comparison"]["compared"], 2);
  for (const auto& p : j["points"]) {
    const double t = p["illuminance_lux"].get<double>(), e = p["engine_lux"].get<double>();
    const double sigma = p["standard_error_lux"].get<double>();
    EXPECT_GT(sigma, 0.0);
    // The lamp box is one of radiopt's exact cases (surfaces to ~1e-7).
    EXPECT_NEAR(e, t, 4.0 * sigma + 0.02 * t) << p.dump();
  }

  const ToolRun no_points =
      RunTool(ToolPath("radiopt_solve"),
              {"--scene=" + scene, "--out=" + out + "/bare", "--images=false", "--quiet"});
  ASSERT_EQ(no_points.exit_code, 0) << no_points.err;
  const ToolRun refused =
      RunTool(ToolPath("radiopt_reference"),
              {"--scene=" + scene, "--points=" + points, "--compare=" + out + "/bare/solution.json",
               "--out=" + out + "/refused", "--photons=1000", "--paths_per_point=1000"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("no point named 'floor middle'"), std::string::npos) << refused.err;
}

TEST(ReferenceTool, ASolutionOfAnotherSceneIsRefusedNamingTheSurface) {
  const std::string out = TempDir("mismatch");
  const ToolRun solve =
      RunTool(ToolPath("radiopt_solve"), {"--scene=" + kTestdata + "/analytic/furnace_box.gltf",
                                          "--out=" + out + "/solve", "--images=false", "--quiet"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const ToolRun run =
      RunTool(ToolPath("radiopt_reference"),
              {"--scene=" + kTestdata + "/analytic/lamp_box.gltf",
               "--compare=" + out + "/solve/solution.json", "--out=" + out, "--photons=1000"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("solution.json: no surface named"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out + "/reference.json")) << "nothing is written on failure";
}

TEST(ReferenceTool, BadFlagsExitTwo) {
  for (const std::string& flag :
       {"--batches=1", "--photons=3", "--threads=-1", "--out=", "--paths_per_point=3"}) {
    const ToolRun run = RunTool(ToolPath("radiopt_reference"), {flag});
    EXPECT_EQ(run.exit_code, 2) << flag << ": " << run.err;
    EXPECT_EQ(run.err.rfind("radiopt_reference: ", 0), 0u) << run.err;
  }
}

}  // namespace
