// Runs the radiopt_scene_info binary as a user would: on the default scene,
// on every file of the bad-input corpus, and with bad command lines.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(RADIOPT_TOOLS_DIR) + "/radiopt_scene_info";
const std::string kTestdata = RADIOPT_TESTDATA_DIR;

struct ToolRun {
  int exit_code = -1;  // -1: did not exit normally (crashed).
  std::string out, err;
};

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Arguments are single-quoted for the shell; none of ours contains a quote.
ToolRun RunTool(const std::vector<std::string>& args) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / "radiopt_scene_info_tool_test";
  fs::create_directories(dir);
  const fs::path out = dir / ("out" + std::to_string(counter) + ".txt");
  const fs::path err = dir / ("err" + std::to_string(counter++) + ".txt");
  std::string command = "'" + kTool + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  command += " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(command.c_str());
  ToolRun run;
  if (status != -1 && WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  run.out = Slurp(out);
  run.err = Slurp(err);
  return run;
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
