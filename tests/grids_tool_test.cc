// radiopt_solve --grids and radiopt_optimize with grid goals, run as a user
// would: the EN 12464-1 office of testdata/ and broken grids files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using radiopt_testing::RunTool;
using radiopt_testing::ToolRun;

const std::string kSolve = radiopt_testing::ToolPath("radiopt_solve");
const std::string kOptimize = radiopt_testing::ToolPath("radiopt_optimize");
const std::string kTestdata = RADIOPT_TESTDATA_DIR;
const std::string kOffice = kTestdata + "/office/en12464_office.gltf";
const std::string kGrids = kTestdata + "/office/en12464_office_grids.json";

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("radiopt_grids_tool_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

TEST(GridsTool, SolveWritesGridStatisticsAndPictures) {
  const std::string out = TempDir("solve");
  const ToolRun run = RunTool(kSolve, {"--scene=" + kOffice, "--grids=" + kGrids, "--out=" + out,
                                       "--threads=2", "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(out + "/solution.json");
  ASSERT_TRUE(in);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["grids"].size(), 7u);
  const nlohmann::json& task = j["grids"][0];
  EXPECT_EQ(task["name"], "Task");
  EXPECT_EQ(task["type"], "horizontal");
  EXPECT_EQ(task["nx"], 6);
  EXPECT_EQ(task["nz"], 3);
  EXPECT_EQ(task["points"], 18);
  ASSERT_EQ(task["values"].size(), 18u);
  // The statistics are those of the values written beside them.
  double sum = 0.0, lowest = 1e300, highest = 0.0;
  for (const auto& v : task["values"]) {
    const double e = v["illuminance_lux"].get<double>();
    sum += e;
    lowest = std::min(lowest, e);
    highest = std::max(highest, e);
    EXPECT_LE(v["direct_illuminance_lux"].get<double>(), e);
  }
  EXPECT_NEAR(task["mean_lux"].get<double>(), sum / 18.0, 1e-9 * sum);
  EXPECT_EQ(task["min_lux"].get<double>(), lowest);
  EXPECT_EQ(task["max_lux"].get<double>(), highest);
  EXPECT_NEAR(task["u0"].get<double>(), lowest / (sum / 18.0), 1e-12);
  // Four 4400 lm panels in a 17.3 m² office: several hundred lux on the desk.
  EXPECT_GT(task["mean_lux"].get<double>(), 400.0);
  EXPECT_LT(task["mean_lux"].get<double>(), 1500.0);
  for (const char* name : {"Task", "Surround", "Wall_x0", "Ceiling"}) {
    const std::string bytes = radiopt_testing::Slurp(out + "/grid_" + name + ".png");
    ASSERT_GT(bytes.size(), 8u) << name;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << name;
  }
  EXPECT_NE(run.err.find("grid Task: 18 points"), std::string::npos) << run.err;
  fs::remove_all(out);
}

TEST(GridsTool, BadGridsFileExitsOneNamingFileAndKey) {
  const std::string out = TempDir("bad");
  fs::create_directories(out);
  const std::string grids = out + "/grids.json";
  std::ofstream(grids) << R"({"grids": [{"name": "T", "rectangle": {"min": [0, 0], "max": [1, 1]},
      "spacing_m": 0}, {"name": "W", "type": "vertical", "surface": "Office_wal_x0"}]})";
  ToolRun run = RunTool(kSolve, {"--scene=" + kOffice, "--grids=" + grids, "--out=" + out + "/o"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(grids + ": grids[0].spacing_m: must be a number > 0"), std::string::npos)
      << run.err;
  std::ofstream(grids)
      << R"({"grids": [{"name": "W", "type": "vertical", "surface": "Office_wal_x0"}]})";
  run = RunTool(kSolve, {"--scene=" + kOffice, "--grids=" + grids, "--out=" + out + "/o"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(grids + ": grids[0] 'W': no surface named 'Office_wal_x0'"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(out + "/o/solution.json"));
  run = RunTool(kSolve,
                {"--scene=" + kOffice, "--grids=" + out + "/missing.json", "--out=" + out + "/o"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("missing.json"), std::string::npos) << run.err;
  fs::remove_all(out);
}

TEST(GridsTool, OptimizeReportsGridGoalsFromTheFreshSolve) {
  const std::string out = TempDir("optimize");
  const ToolRun run = RunTool(
      kOptimize, {"--scene=" + kOffice, "--goals=" + kTestdata + "/goals/en12464_office.json",
                  "--out=" + out, "--threads=2", "--quiet", "--images=false"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(out + "/report.json");
  ASSERT_TRUE(in);
  const nlohmann::json r = nlohmann::json::parse(in);
  ASSERT_EQ(r["grid_goals"].size(), 9u);
  for (const auto& g : r["grid_goals"]) {
    EXPECT_TRUE(g["satisfied"].get<bool>()) << g.dump();
    // The fresh solve agrees with the optimiser's model to 0.5 %.
    EXPECT_NEAR(g["achieved"].get<double>(), g["model"].get<double>(),
                5e-3 * g["model"].get<double>())
        << g.dump();
  }
  EXPECT_EQ(r["grid_goals"][1]["quantity"], "uniformity");
  EXPECT_GE(r["grid_goals"][1]["u0"].get<double>(), 0.6);
  EXPECT_LT(r["power_density_w_per_m2"]["final"].get<double>(),
            r["power_density_w_per_m2"]["initial"].get<double>());
  std::ifstream solution(out + "/solution.json");
  const nlohmann::json s = nlohmann::json::parse(solution);
  EXPECT_EQ(s["grids"].size(), 7u);
  fs::remove_all(out);
}

}  // namespace
