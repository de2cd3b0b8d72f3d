// Hardening checks (README "Hardening"): radiopt_optimize under real signals
// and the inputs the fuzzers once crashed on.
//
// * SIGINT (Ctrl-C) during the optimisation stops it at the end of the
//   current iteration; the tool still writes report.json with the best design
//   so far (outcome "cancelled", objective no worse than the start) and exits 0.
// * SIGKILL mid-run leaves no report.json, solution.json or optimized.gltf at
//   all: outputs are only ever renamed into place whole (base/file_util.h).
// * Neither run changes the input files (compared byte for byte through a
//   hash taken before and after).
// * Every file in testdata/fuzz/regressions/<reader>/ (an input a fuzzer
//   once crashed on) is read through the library and fails cleanly: an
//   InvalidArgument or NotFound whose every message line starts with the
//   file's path; or, if valid, reads (and a points file's normals are unit).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "radiopt/optimize/goals.h"
#include "radiopt/output/points_file.h"
#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/scene/gltf_reader.h"
#include "tests/fuzz/goals_fuzz_scene.h"
#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using radiopt_testing::Slurp;

const std::string kTool = radiopt_testing::ToolPath("radiopt_optimize");
const std::string kTestdata = RADIOPT_TESTDATA_DIR;
const std::string kScene = kTestdata + "/default/conference_room.gltf";
const std::string kSceneBin = kTestdata + "/default/conference_room.bin";
// Spots with free aim and exponent: the optimisation runs many iterations.
const std::string kGoals = kTestdata + "/goals/default.json";
// Bounds the run if a signal never arrives (it is sent after iteration 1).
constexpr int kMaxIterations = 60;
// Generous: the sanitizer build runs the tool several times slower.
constexpr double kTimeoutS = 600;

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("radiopt_hardening_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

size_t HashInputs() {
  return std::hash<std::string>()(Slurp(kScene) + '\0' + Slurp(kSceneBin) + '\0' + Slurp(kGoals));
}

struct SignalledRun {
  bool saw_iteration = false;  // A progress line of iteration >= 1 appeared.
  bool timed_out = false;
  int wait_status = 0;
  std::string err;
};

// The BFGS iteration a progress line reports ("BFGS iteration 3/200  ..."
// from base/progress.h, or the older "iter   3  objective ..."), else -1.
int IterationOfProgressLine(const std::string& line) {
  int iteration = -1;
  const size_t at = line.find("iteration ");
  if (at != std::string::npos && std::sscanf(line.c_str() + at, "iteration %d", &iteration) == 1)
    return iteration;
  if (std::sscanf(line.c_str(), "iter %d", &iteration) == 1) return iteration;
  return -1;
}

// Starts radiopt_optimize on the default scene (coarse refinement, one
// thread, no images: the run is about signals, not light) and sends `signal`
// once its progress on stderr reports a completed BFGS iteration.
SignalledRun RunAndSignal(const std::string& out, int signal) {
  SignalledRun run;
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return run;
  const std::vector<std::string> args = {
      kTool,          "--scene=" + kScene,   "--goals=" + kGoals,
      "--out=" + out, "--bf_threshold=0.01", "--min_element_area=0.05",
      "--threads=1",  "--images=false",      "--max_iterations=" + std::to_string(kMaxIterations)};
  // Built before fork(): the child only calls async-signal-safe functions.
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_RDWR);
    ::dup2(null_fd, STDIN_FILENO);
    ::dup2(null_fd, STDOUT_FILENO);
    ::close(pipe_fds[0]);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  const auto start = std::chrono::steady_clock::now();
  bool signalled = false;
  std::string pending;
  for (;;) {
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed_s > kTimeoutS) {
      run.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p = {pipe_fds[0], POLLIN, 0};
    if (::poll(&p, 1, 1000) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(pipe_fds[0], buf, sizeof buf);
    if (n <= 0) break;  // EOF: the tool exited.
    run.err.append(buf, static_cast<size_t>(n));
    pending.append(buf, static_cast<size_t>(n));
    for (size_t eol; (eol = pending.find('\n')) != std::string::npos; pending.erase(0, eol + 1)) {
      if (IterationOfProgressLine(pending.substr(0, eol)) >= 1) run.saw_iteration = true;
    }
    if (run.saw_iteration && !signalled) {
      ::kill(pid, signal);
      signalled = true;
    }
  }
  ::close(pipe_fds[0]);
  ::waitpid(pid, &run.wait_status, 0);
  return run;
}

TEST(OptimizeTool, SigintStopsAfterTheIterationAndWritesTheBestSoFar) {
  ASSERT_TRUE(fs::exists(kTool)) << kTool;
  const size_t inputs_before = HashInputs();
  const std::string out = TempDir("sigint");
  const SignalledRun run = RunAndSignal(out, SIGINT);
  ASSERT_FALSE(run.timed_out) << "no exit within " << kTimeoutS << " s\n" << run.err;
  ASSERT_TRUE(run.saw_iteration) << "never reported an iteration:\n" << run.err;
  ASSERT_TRUE(WIFEXITED(run.wait_status))
      << "killed by signal " << WTERMSIG(run.wait_status) << "\n"
      << run.err;
  EXPECT_EQ(WEXITSTATUS(run.wait_status), 0) << run.err;

  const json report = json::parse(Slurp(out + "/report.json"), nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << out << "/report.json is missing or not JSON";
  const std::string termination = report.value("termination", "");
  EXPECT_EQ(termination.rfind("cancelled", 0), 0u) << "termination: " << termination;
  const int iterations = report.value("iterations", -1);
  EXPECT_GE(iterations, 1);
  EXPECT_LT(iterations, kMaxIterations) << "ran to the end instead of stopping";
  const double initial = report["objective"]["initial"].get<double>();
  const double final = report["objective"]["final"].get<double>();
  // The best design so far is never worse than the start (only rounding in
  // the re-evaluation).
  EXPECT_LE(final, initial * (1 + 1e-12)) << "initial " << initial << ", final " << final;
  EXPECT_TRUE(fs::exists(out + "/solution.json"));
  EXPECT_TRUE(fs::exists(out + "/optimized.gltf"));
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos)
        << "temporary file left behind: " << entry.path();
  EXPECT_EQ(HashInputs(), inputs_before) << "an input file changed";
  fs::remove_all(out);
}

TEST(OptimizeTool, SigkillMidRunLeavesNoPartialOutput) {
  ASSERT_TRUE(fs::exists(kTool)) << kTool;
  const size_t inputs_before = HashInputs();
  const std::string out = TempDir("sigkill");
  const SignalledRun run = RunAndSignal(out, SIGKILL);
  ASSERT_FALSE(run.timed_out) << run.err;
  ASSERT_TRUE(run.saw_iteration) << "never reported an iteration:\n" << run.err;
  ASSERT_TRUE(WIFSIGNALED(run.wait_status) && WTERMSIG(run.wait_status) == SIGKILL)
      << "the tool finished before the kill arrived:\n"
      << run.err;
  for (const char* name : {"report.json", "solution.json", "optimized.gltf"})
    EXPECT_FALSE(fs::exists(out + "/" + name)) << name << " written by a killed run";
  EXPECT_EQ(HashInputs(), inputs_before) << "an input file changed";
  fs::remove_all(out);
}

// The lines of a failed read must all name the file.
void ExpectCleanError(const radiopt::Status& status, const std::string& path) {
  if (status.ok()) return;
  EXPECT_TRUE(status.code() == radiopt::StatusCode::kInvalidArgument ||
              status.code() == radiopt::StatusCode::kNotFound)
      << path << ": " << status.ToString();
  EXPECT_FALSE(status.message().empty()) << path;
  std::istringstream lines(status.message());
  for (std::string line; std::getline(lines, line);)
    EXPECT_EQ(line.rfind(path + ":", 0), 0u) << "line does not name the file: " << line;
}

TEST(FuzzRegressions, EveryKeptCrashInputFailsCleanly) {
  const fs::path root = kTestdata + "/fuzz/regressions";
  const radiopt::Scene goals_scene = radiopt_fuzz::GoalsFuzzScene();
  int files = 0;
  for (const char* reader : {"gltf", "goals", "points", "photometry"}) {
    if (!fs::is_directory(root / reader)) continue;
    for (const auto& entry : fs::directory_iterator(root / reader)) {
      const std::string path = entry.path().string();
      SCOPED_TRACE(path);
      ++files;
      if (std::string(reader) == "gltf") {
        ExpectCleanError(radiopt::ReadGltfScene(path).status(), path);
      } else if (std::string(reader) == "goals") {
        ExpectCleanError(radiopt::ReadGoalsFile(path, goals_scene).status(), path);
      } else if (std::string(reader) == "photometry") {
        ExpectCleanError(radiopt::ReadPhotometryFile(path).status(), path);
      } else {
        const auto points = radiopt::ReadPointsFile(path);
        ExpectCleanError(points.status(), path);
        if (!points.ok()) continue;
        for (const radiopt::CalculationPoint& p : *points)
          EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12) << p.name << ": normal " << p.normal.transpose();
      }
    }
  }
  std::printf("replayed %d kept fuzzer input(s) from %s\n", files, root.c_str());
}

}  // namespace
