// Usage errors that gflags would report with its own exit code 1 — unknown
// flags, missing values, values of the wrong type — exit 2 from every tool
// with a message naming the tool and the flag, before any work
// (tools/flag_syntax.h); the syntax gflags accepts stays accepted.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/tool_runner.h"

namespace {

using radiopt_testing::RunTool;
using radiopt_testing::ToolPath;
using radiopt_testing::ToolRun;

struct UsageError {
  std::string tool;
  std::vector<std::string> args;
  std::string flag;  // Named in the message.
  std::string why;   // Also in the message.
};

TEST(FlagSyntax, EveryToolExitsTwoNamingTheFlag) {
  const std::vector<UsageError> cases = {
      {"radiopt_solve", {"--threads=abc"}, "--threads", "not a valid int32"},
      {"radiopt_solve", {"--bf_threshold=1e-4x"}, "--bf_threshold", "not a valid double"},
      {"radiopt_solve", {"--images=maybe"}, "--images", "not a valid bool"},
      {"radiopt_solve", {"--scene=x.gltf", "--tolerance"}, "--tolerance", "needs a value"},
      {"radiopt_solve", {"--no_such_flag=1"}, "--no_such_flag", "unknown flag"},
      {"radiopt_solve", {"-sceen=x.gltf"}, "--sceen", "unknown flag"},
      {"radiopt_solve", {"--noscene"}, "--noscene", "unknown flag"},  // Not a bool.
      {"radiopt_optimize", {"--max_iterations=1.5"}, "--max_iterations", "not a valid int32"},
      {"radiopt_optimize", {"--goal=x.json"}, "--goal", "unknown flag"},
      {"radiopt_scene_info", {"--scene"}, "--scene", "needs a value"},
      {"radiopt_scene_info", {"--verbose"}, "--verbose", "unknown flag"},
      {"radiopt_bench",
       {"--reference_visibility_samples=many"},
       "--reference_visibility_samples",
       "not a valid int32"},
      {"radiopt_bench", {"--suites=default"}, "--suites", "unknown flag"},
  };
  for (const UsageError& c : cases) {
    const ToolRun run = RunTool(ToolPath(c.tool), c.args);
    const std::string what = c.tool + " " + c.args[0];
    EXPECT_EQ(run.exit_code, 2) << what << "\nstderr: " << run.err;
    EXPECT_EQ(run.err.rfind(c.tool + ": ", 0), 0u) << what << ": " << run.err;
    EXPECT_NE(run.err.find(c.flag), std::string::npos) << what << ": " << run.err;
    EXPECT_NE(run.err.find(c.why), std::string::npos) << what << ": " << run.err;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << what << ": one line: " << run.err;
    EXPECT_TRUE(run.out.empty()) << what << ": " << run.out;
  }
}

TEST(FlagSyntax, GflagsSpellingsStayAccepted) {
  // "--flag value", "-flag=value", "--noflag" for a bool and "--" all parse.
  const std::string scene = std::string(RADIOPT_TESTDATA_DIR) + "/analytic/furnace_box.gltf";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--scene", scene}, std::vector<std::string>{"-scene=" + scene},
        std::vector<std::string>{"--scene=" + scene, "--nohelp"},
        std::vector<std::string>{"--scene=" + scene, "--"}}) {
    const ToolRun run = RunTool(ToolPath("radiopt_scene_info"), args);
    EXPECT_EQ(run.exit_code, 0) << args[0] << "\nstderr: " << run.err;
    EXPECT_NE(run.out.find("furnace_box.gltf"), std::string::npos) << run.out;
  }
}

}  // namespace
