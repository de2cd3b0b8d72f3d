#include "radiopt/bench/child_process.h"

#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

namespace radiopt {

double ProcStatusMiB(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::atof(line.c_str() + key.size() + 1) / 1024.0;
  }
  return -1.0;
}

double LoadAverage1() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

namespace {

// The child's message: memory first (three numbers on one line), then the output.
std::string ChildMessage(const ChildMemory& m, const std::string& output) {
  char header[96];
  std::snprintf(header, sizeof header, "%.17g %.17g %d\n", m.peak_rss_mib, m.baseline_rss_mib,
                m.peak_rss_is_per_run ? 1 : 0);
  return header + output;
}

}  // namespace

ChildResult RunInChild(const std::function<std::string()>& work, int max_seconds,
                       int64_t max_memory_mib) {
  ChildResult result;
  std::cout.flush();
  std::cerr.flush();
  int fds[2];
  if (pipe(fds) != 0) {
    result.message = "pipe() failed";
    return result;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    result.message = "fork() failed";
    return result;
  }
  if (pid == 0) {
    close(fds[0]);
    alarm(static_cast<unsigned>(max_seconds));
    if (max_memory_mib > 0) {
      const rlim_t bytes = static_cast<rlim_t>(max_memory_mib) << 20;
      const rlimit limit{bytes, bytes};
      (void)setrlimit(RLIMIT_AS, &limit);
    }
    // "5" resets VmHWM to the current RSS, so the peak is this run's, on top
    // of the scene the parent had already loaded.
    ChildMemory memory;
    {
      std::ofstream clear("/proc/self/clear_refs");
      clear << "5";
      clear.flush();
      memory.peak_rss_is_per_run = clear.good();
    }
    memory.baseline_rss_mib = ProcStatusMiB("VmRSS");
    const std::string output = work();
    memory.peak_rss_mib = ProcStatusMiB("VmHWM");
    const std::string text = ChildMessage(memory, output);
    size_t written = 0;
    while (written < text.size()) {
      const ssize_t n = write(fds[1], text.data() + written, text.size() - written);
      if (n <= 0) break;
      written += static_cast<size_t>(n);
    }
    close(fds[1]);
    _exit(written == text.size() ? 0 : 3);
  }
  close(fds[1]);
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      text.append(buffer, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    result.message = sig == SIGALRM
                         ? "timed out after --max_run_seconds=" + std::to_string(max_seconds)
                         : "child killed by signal " + std::to_string(sig) +
                               (max_memory_mib > 0 && sig == SIGABRT
                                    ? " (an allocation beyond the memory cap of " +
                                          std::to_string(max_memory_mib) + " MiB?)"
                                    : "");
    return result;
  }
  const size_t newline = text.find('\n');
  int per_run = 0;
  if (WEXITSTATUS(status) != 0 || newline == std::string::npos ||
      std::sscanf(text.c_str(), "%lf %lf %d", &result.memory.peak_rss_mib,
                  &result.memory.baseline_rss_mib, &per_run) != 3) {
    result.message =
        "child exited with status " + std::to_string(WEXITSTATUS(status)) + " and no result";
    return result;
  }
  result.memory.peak_rss_is_per_run = per_run != 0;
  result.ok = true;
  result.output = text.substr(newline + 1);
  return result;
}

}  // namespace radiopt
