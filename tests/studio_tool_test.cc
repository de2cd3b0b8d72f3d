// radiopt_studio's command line: bad flags and bad inputs are refused before
// anything listens, with the messages the other tools print. (The server
// itself is tested in radiopt/studio/studio_test.cc and, in a browser, by
// web/test/studio_browser_test.mjs.)
#include <gtest/gtest.h>

#include <string>

#include "tests/tool_runner.h"

namespace {

using radiopt_testing::RunTool;
using radiopt_testing::ToolPath;
using radiopt_testing::ToolRun;

const std::string kTool = ToolPath("radiopt_studio");

TEST(StudioTool, BadFlagsExitTwoNamingTheFlag) {
  const ToolRun port = RunTool(kTool, {"--port=70000"});
  EXPECT_EQ(port.exit_code, 2);
  EXPECT_NE(port.err.find("--port=70000 must be in 0..65535"), std::string::npos) << port.err;
  for (const std::string flag : {"--rounds=0", "--rounds=11"}) {
    const ToolRun rounds = RunTool(kTool, {flag});
    EXPECT_EQ(rounds.exit_code, 2) << flag;
    EXPECT_NE(rounds.err.find(flag + " must be in 1..10"), std::string::npos) << rounds.err;
  }
  const ToolRun unknown = RunTool(kTool, {"--prot=80"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--prot"), std::string::npos) << unknown.err;
  const ToolRun empty = RunTool(kTool, {"--host="});
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("must not be empty"), std::string::npos) << empty.err;
}

TEST(StudioTool, BadSceneOrGoalsExitOneWithTheReadersMessage) {
  const ToolRun scene = RunTool(kTool, {"--scene=/nonexistent/room.gltf", "--port=0"});
  EXPECT_EQ(scene.exit_code, 1);
  EXPECT_NE(scene.err.find("/nonexistent/room.gltf"), std::string::npos) << scene.err;
  const std::string bad_goals = RADIOPT_TESTDATA_DIR "/goals/bad/unknown_surface.json";
  const ToolRun goals = RunTool(kTool, {"--goals=" + bad_goals, "--port=0"});
  EXPECT_EQ(goals.exit_code, 1);
  EXPECT_NE(goals.err.find(bad_goals + ": "), std::string::npos) << goals.err;
  EXPECT_EQ(goals.out.find("serving"), std::string::npos) << "nothing listens";
}

}  // namespace
