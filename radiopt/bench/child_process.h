// Runs one benchmark configuration in a forked child process (bench/), so
// that its peak resident memory belongs to that run alone and a crash or a
// timeout fails one row, not the harness.
//
// The child resets its VmHWM (`echo 5 > /proc/self/clear_refs`, Linux >= 4.0)
// before the work and reports it afterwards; the work's result crosses the
// pipe as text (bench passes JSON).
//
//   ChildResult r = RunInChild([&] { return Measure().dump(); }, 600);
//   if (!r.ok) LOG(INFO) << r.message;  // "timed out after ...", "child killed by signal 11"
//
// Linux only (fork, /proc). Not thread-safe: call from one thread.
#ifndef RADIOPT_BENCH_CHILD_PROCESS_H_
#define RADIOPT_BENCH_CHILD_PROCESS_H_

#include <cstdint>
#include <functional>
#include <string>

namespace radiopt {

struct ChildMemory {
  double peak_rss_mib = -1.0;        // VmHWM at the end of the work.
  double baseline_rss_mib = -1.0;    // VmRSS at its start (the harness and its scene).
  bool peak_rss_is_per_run = false;  // The VmHWM reset worked.
};

struct ChildResult {
  bool ok = false;
  std::string message;  // Why not, when !ok.
  std::string output;   // What the work returned, when ok.
  ChildMemory memory;
};

// Runs `work` in a child killed after `max_seconds` (SIGALRM). With
// max_memory_mib > 0 the child's address space is capped there
// (RLIMIT_AS), so a run that would exhaust the machine fails its row
// instead (an allocation failure aborts it; the message says so).
ChildResult RunInChild(const std::function<std::string()>& work, int max_seconds,
                       int64_t max_memory_mib = 0);

// /proc/self/status value of `key` ("VmHWM", "VmRSS") in MiB; -1 if absent.
double ProcStatusMiB(const std::string& key);
// The 1-minute load average; -1 if unreadable.
double LoadAverage1();

}  // namespace radiopt

#endif  // RADIOPT_BENCH_CHILD_PROCESS_H_
