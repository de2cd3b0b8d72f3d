// Every tool's --help shows the tool's own flags first, grouped, each with
// its type and default, and an example command; the logging library's flags
// stay under --helpfull (tools/tool_help.h).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/tool_runner.h"

namespace {

using radiopt_testing::RunTool;
using radiopt_testing::ToolPath;
using radiopt_testing::ToolRun;

struct HelpCase {
  std::string tool;
  std::vector<std::string> groups;  // Headings, in order.
  std::vector<std::string> flags;   // Some of the tool's flags, each shown with its default.
  std::string example_start = "";   // How an example starts after the tool's name; "" = " --".
};

TEST(ToolHelp, OwnFlagsGroupedWithDefaultsAndAnExample) {
  const std::vector<HelpCase> cases = {
      {"radiopt_scene_info", {"Input:"}, {"--scene (string, default"}},
      {"radiopt_solve",
       {"Inputs:", "Accuracy:", "Outputs:", "Machine:"},
       {"--bf_threshold (double, default 0.0001)", "--tolerance (double, default 1e-07)",
        "--visibility_samples (int32, default 16)", "--images (bool, default true)",
        "--threads (int32, default 0)"}},
      {"radiopt_optimize",
       {"Inputs:", "Optimiser and accuracy:", "Outputs:", "Machine:"},
       {"--goals (string, default", "--max_iterations (int32, default -1)",
        "--frames (string, default \"\")"}},
      {"radiopt_bench",
       {"Suites and outputs:", "Accuracy suites:", "Large suite:", "Optimizer suite:",
        "Gradient suite:", "Machine:"},
       {"--suite (string, default", "--repeat (int32, default 3)"}},
      {"radiopt_reference",
       {"Inputs:", "Accuracy:", "Outputs:", "Machine:"},
       {"--photons (int64, default 4000000)", "--compare (string, default \"\")"}},
      {"radiopt_studio",
       {"Inputs:", "Server:", "Optimiser and accuracy:", "Outputs:", "Machine:"},
       {"--port (int32, default 8080)", "--host (string, default \"127.0.0.1\")"}},
      {"radiopt_batch",
       {"Plan:", "Run:", "Merge:", "Cluster scripts:"},
       {"--manifest (string, default", "--task (int32, default -1)",
        "--max_parallel (int32, default 0)"},
       " plan --"},
  };
  for (const HelpCase& c : cases) {
    for (const std::string flag : {"--help", "-h", "--helpshort"}) {
      const ToolRun run = RunTool(ToolPath(c.tool), {flag});
      const std::string what = c.tool + " " + flag;
      EXPECT_EQ(run.exit_code, 0) << what << "\nstderr: " << run.err;
      EXPECT_EQ(run.out.rfind(c.tool + ": ", 0), 0u) << what << ": first line names the tool:\n"
                                                     << run.out;
      EXPECT_NE(run.out.find("\nUsage: " + c.tool), std::string::npos) << what << run.out;
      size_t previous = 0;
      for (const std::string& group : c.groups) {
        const size_t at = run.out.find("\n" + group + "\n");
        ASSERT_NE(at, std::string::npos) << what << ": no group " << group << "\n" << run.out;
        EXPECT_GT(at, previous) << what << ": group " << group << " out of order";
        previous = at;
      }
      for (const std::string& shown : c.flags)
        EXPECT_NE(run.out.find(shown), std::string::npos) << what << ": " << shown << "\n"
                                                          << run.out;
      EXPECT_NE(run.out.find("\nExample"), std::string::npos) << what;
      const std::string example_start = c.example_start.empty() ? " --" : c.example_start;
      EXPECT_NE(run.out.find("  " + c.tool + example_start), std::string::npos)
          << what << ": example";
      // Library flags are not in the short help, and nothing flags "not defined".
      EXPECT_EQ(run.out.find("log_dir"), std::string::npos) << what;
      EXPECT_EQ(run.out.find("logbufsecs"), std::string::npos) << what;
      EXPECT_EQ(run.out.find("not defined in this build"), std::string::npos) << what;
      EXPECT_EQ(run.out.find("Other flags:"), std::string::npos)
          << what << ": every flag of the tool belongs to a group\n"
          << run.out;
    }
  }
}

TEST(ToolHelp, HelpfullStillListsLibraryFlags) {
  const ToolRun run = RunTool(ToolPath("radiopt_solve"), {"--helpfull"});
  EXPECT_NE(run.out.find("log_dir"), std::string::npos) << run.out.substr(0, 400);
}

}  // namespace
