// Runs a radiopt tool binary as a user would and captures what it printed.
#ifndef RADIOPT_TESTS_TOOL_RUNNER_H_
#define RADIOPT_TESTS_TOOL_RUNNER_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace radiopt_testing {

struct ToolRun {
  int exit_code = -1;  // -1: did not exit normally (crashed).
  std::string out, err;
};

inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Path of tool `name` in the build tree.
inline std::string ToolPath(const std::string& name) {
  return std::string(RADIOPT_TOOLS_DIR) + "/" + name;
}

// Arguments are single-quoted for the shell; none of ours contains a quote.
inline ToolRun RunTool(const std::string& tool, const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  static int counter = 0;
  // ctest runs each test in its own process, possibly in parallel: the pid
  // keeps their files apart.
  const std::string stem =
      (fs::temp_directory_path() /
       ("radiopt_tool_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
          .string();
  const fs::path out = stem + ".out", err = stem + ".err";
  std::string command = "'" + tool + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  command += " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(command.c_str());
  ToolRun run;
  if (status != -1 && WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  run.out = Slurp(out);
  run.err = Slurp(err);
  fs::remove(out);
  fs::remove(err);
  return run;
}

}  // namespace radiopt_testing

#endif  // RADIOPT_TESTS_TOOL_RUNNER_H_
