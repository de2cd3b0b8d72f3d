// radiopt_batch as a user runs it: plan, run on the local pool, merge, job
// scripts, and its errors (README "Batches").
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using radiopt_testing::RunTool;
using radiopt_testing::Slurp;
using radiopt_testing::ToolPath;
using radiopt_testing::ToolRun;

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("radiopt_batch_tool_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir.string();
}

// A product axis with the real radiopt_optimize (2 iterations each): every
// task runs on its own scene copy, its report names the product, its
// optimized.gltf reads back from the task folder with that product, and the
// same product by hand (the scene copy given to radiopt_optimize) gives the
// same design.
TEST(BatchTool, ProductTasksRunOnTheirProductAndMatchRadioptOptimize) {
  const std::string dir = TempDir("products");
  fs::create_directories(dir);
  const std::string manifest = dir + "/products.json";
  std::ofstream(manifest)
      << R"({"scenes": [")" RADIOPT_TESTDATA_DIR
         R"(/photometry/conference_room_deko.gltf"], "goals": [")" RADIOPT_TESTDATA_DIR
         R"(/photometry/deko_goals.json"], "photometry": {"Downlight1,Downlight2": [")" RADIOPT_TESTDATA_DIR
         R"(/photometry/DekoLight_acrux_565315.ldt", ")" RADIOPT_TESTDATA_DIR
         R"(/photometry/RAB_7_tilt_file.ies"]}, "max_iterations": 2, "images": false})";
  const std::string batch = ToolPath("radiopt_batch");
  const std::string out = dir + "/batch";
  ToolRun plan = RunTool(batch, {"plan", "--manifest=" + manifest, "--out=" + out});
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  ToolRun run = RunTool(batch, {"run", "--out=" + out, "--jobs=2", "--threads=1"});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const char* products[] = {"DekoLight_acrux_565315.ldt", "RAB_7_tilt_file.ies"};
  for (int i = 0; i < 2; ++i) {
    const std::string task = out + "/tasks/" + std::to_string(i);
    const json report = json::parse(Slurp(task + "/report.json"));
    ASSERT_EQ(report["batch"]["notes"].size(), 1u);
    EXPECT_NE(report["batch"]["notes"][0].get<std::string>().find(products[i]), std::string::npos);
    ToolRun info = RunTool(ToolPath("radiopt_scene_info"), {"--scene=" + task + "/optimized.gltf"});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find(std::string("file products/0/") + products[i]), std::string::npos)
        << info.out;
    EXPECT_NE(info.out.find("file DekoLight_acrux_565315.ldt"), std::string::npos)  // Downlight3.
        << info.out;
  }
  EXPECT_NE(Slurp(out + "/tasks/1/optimized.gltf").find("products/0/RAB_7_tilt_file.ies"),
            std::string::npos);
  const std::string by_hand = dir + "/by_hand";
  ToolRun single = RunTool(
      ToolPath("radiopt_optimize"),
      {"--scene=" + out + "/tasks/1/scene.gltf", "--goals=" + out + "/tasks/1/goals.json",
       "--out=" + by_hand, "--max_iterations=2", "--threads=1", "--images=false", "--quiet"});
  ASSERT_EQ(single.exit_code, 0) << single.err;
  const json alone = json::parse(Slurp(by_hand + "/report.json"));
  const json report = json::parse(Slurp(out + "/tasks/1/report.json"));
  EXPECT_EQ(alone["objective"]["final"], report["objective"]["final"]);
  EXPECT_EQ(alone["variables"], report["variables"]);
  ToolRun merge = RunTool(batch, {"merge", "--out=" + out, "--plot=false"});
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_NE(merge.out.find("photometry 'Downlight1,Downlight2': best product"), std::string::npos)
      << merge.out;
  const json summary = json::parse(Slurp(out + "/summary.json"));
  ASSERT_EQ(summary["products"].size(), 1u);
  EXPECT_EQ(summary["products"][0]["products"].size(), 2u);
  fs::remove_all(dir);
}

TEST(BatchTool, CroppedRoomsRunLocallyAndMatchRadioptOptimize) {
  const std::string dir = TempDir("rooms");
  const std::string batch = ToolPath("radiopt_batch");
  ToolRun plan = RunTool(
      batch, {"plan", "--manifest=" RADIOPT_TESTDATA_DIR "/batch/lamp_rooms.json", "--out=" + dir});
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_NE(plan.out.find("2 tasks"), std::string::npos) << plan.out;
  ToolRun run = RunTool(batch, {"run", "--out=" + dir, "--jobs=2", "--threads=1"});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("task 0: done"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("task 1: done"), std::string::npos) << run.out;
  for (const char* file :
       {"report.json", "solution.json", "optimized.gltf", "log.txt", "goals.json", "task.json"})
    EXPECT_TRUE(fs::exists(dir + "/tasks/0/" + std::string(file))) << file;
  const json report = json::parse(Slurp(dir + "/tasks/0/report.json"));
  ASSERT_EQ(report["batch"]["notes"].size(), 1u);
  EXPECT_NE(report["batch"]["notes"][0].get<std::string>().find("ignored"), std::string::npos);
  // The west half keeps half the floor: 2 m² of the box's 4.
  const json solution = json::parse(Slurp(dir + "/tasks/0/solution.json"));
  for (const json& surface : solution["surfaces"])
    if (surface["name"] == "Floor") EXPECT_NEAR(surface["area_m2"].get<double>(), 2.0, 1e-9);

  // The same task by hand gives the same design.
  const std::string by_hand = dir + "/by_hand";
  ToolRun single =
      RunTool(ToolPath("radiopt_optimize"),
              {"--scene=" RADIOPT_TESTDATA_DIR "/analytic/lamp_box.gltf",
               "--goals=" RADIOPT_TESTDATA_DIR "/batch/lamp_goals.json", "--out=" + by_hand,
               "--crop_box=-1,0,-1,0,2,1", "--threads=1", "--images=false", "--quiet"});
  ASSERT_EQ(single.exit_code, 0) << single.err;
  const json alone = json::parse(Slurp(by_hand + "/report.json"));
  EXPECT_EQ(alone["objective"]["final"], report["objective"]["final"]);
  EXPECT_EQ(alone["variables"], report["variables"]);

  // Running again does nothing; merge lists both and draws the front.
  ToolRun again = RunTool(batch, {"run", "--out=" + dir});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, "");
  ToolRun one = RunTool(batch, {"run", "--out=" + dir, "--task=1"});
  EXPECT_EQ(one.out, "task 1: skipped (already done)\n");
  ToolRun merge = RunTool(batch, {"merge", "--out=" + dir});
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  const json summary = json::parse(Slurp(dir + "/summary.json"));
  EXPECT_EQ(summary["counts"]["done"], 2);
  EXPECT_EQ(summary["tasks"][1]["inputs"]["room"]["name"], "whole");
  EXPECT_TRUE(fs::exists(dir + "/summary.csv"));
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0)
    EXPECT_GT(fs::file_size(dir + "/pareto.png"), 1000u);

  ToolRun slurm = RunTool(batch, {"slurm", "--out=" + dir, "--max_parallel=3"});
  ASSERT_EQ(slurm.exit_code, 0) << slurm.err;
  EXPECT_NE(Slurp(dir + "/radiopt_batch.sbatch").find("#SBATCH --array=0-1%3"), std::string::npos);
  ToolRun k8s = RunTool(batch, {"k8s", "--out=" + dir, "--image=registry.example/radiopt:1"});
  ASSERT_EQ(k8s.exit_code, 0) << k8s.err;
  const std::string yaml = Slurp(dir + "/radiopt_batch.k8s.yaml");
  EXPECT_NE(yaml.find("completionMode: Indexed"), std::string::npos);
  EXPECT_NE(yaml.find("completions: 2"), std::string::npos);
  fs::remove_all(dir);
}

TEST(BatchTool, BadInputsExitWithMessagesNamingWhatIsWrong) {
  const std::string dir = TempDir("bad");
  const std::string batch = ToolPath("radiopt_batch");
  ToolRun none = RunTool(batch, {});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("sub-command"), std::string::npos);
  EXPECT_EQ(RunTool(batch, {"explode", "--out=" + dir}).exit_code, 2);
  ToolRun unplanned = RunTool(batch, {"run", "--out=" + dir});
  EXPECT_EQ(unplanned.exit_code, 1);
  EXPECT_NE(unplanned.err.find("run radiopt_batch plan first"), std::string::npos) << unplanned.err;
  ToolRun missing = RunTool(batch, {"plan", "--manifest=" + dir + "/nope.json", "--out=" + dir});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.json"), std::string::npos);
  ToolRun plan = RunTool(
      batch, {"plan", "--manifest=" RADIOPT_TESTDATA_DIR "/batch/lamp_sweep.json", "--out=" + dir});
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  ToolRun out_of_range = RunTool(batch, {"run", "--out=" + dir, "--task=6"});
  EXPECT_EQ(out_of_range.exit_code, 2);
  EXPECT_NE(out_of_range.err.find("--task=6"), std::string::npos) << out_of_range.err;
  fs::remove_all(dir);
}

}  // namespace
