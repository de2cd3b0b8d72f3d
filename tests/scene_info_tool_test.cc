// Runs the radiopt_scene_info binary as a user would: on the default scene,
// on every file of the bad-input corpus, and with bad command lines.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;

const std::string kTool = radiopt_testing::ToolPath("radiopt_scene_info");
const std::string kTestdata = RADIOPT_TESTDATA_DIR;

using radiopt_testing::ToolRun;

ToolRun RunTool(const std::vector<std::string>& args) {
  return radiopt_testing::RunTool(kTool, args);
}

TEST(SceneInfoTool, DescribesTheDefaultScene) {
  ASSERT_TRUE(fs::exists(kTool)) << kTool;
  const ToolRun run = RunTool({});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("conference_room.gltf"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("DeskTop"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("Spot1"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("totals:"), std::string::npos) << run.out;
  EXPECT_TRUE(run.err.empty()) << run.err;
}

TEST(SceneInfoTool, ReadsAGlb) {
  const ToolRun run = RunTool({"--scene=" + kTestdata + "/analytic/spot_over_floor.glb"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("spot"), std::string::npos) << run.out;
}

// Every corpus file: exit 1 (not a crash), and stderr names the file.
TEST(SceneInfoTool, RejectsEveryBadFile) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kTestdata + "/bad")) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    const ToolRun run = RunTool({"--scene=" + entry.path().string()});
    EXPECT_EQ(run.exit_code, 1) << name << " (-1 means it crashed)\nstderr: " << run.err;
    EXPECT_NE(run.err.find(name + ": "), std::string::npos)
        << name << ": stderr does not name the file:\n"
        << run.err;
    EXPECT_TRUE(run.out.empty()) << name << ": printed a summary for a bad file:\n" << run.out;
  }
  EXPECT_GE(files, 18);
}

TEST(SceneInfoTool, MissingFile) {
  const ToolRun run = RunTool({"--scene=" + kTestdata + "/no_such_scene.gltf"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("no_such_scene.gltf: file not found"), std::string::npos) << run.err;
}

TEST(SceneInfoTool, EmptySceneFlagIsAUsageError) {
  const ToolRun run = RunTool({"--scene="});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--scene"), std::string::npos) << run.err;
}

TEST(SceneInfoTool, PositionalArgumentIsAUsageError) {
  const ToolRun run = RunTool({kTestdata + "/default/conference_room.gltf"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--scene"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("conference_room.gltf"), std::string::npos) << run.err;
}

}  // namespace
