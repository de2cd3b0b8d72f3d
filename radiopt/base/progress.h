// Progress of long phases (base/): refinement passes (solve/), influence
// factor set-up (objective/) and optimisation iterations (tools).
//
// Library code never prints. A stage that runs a long phase takes an
// optional ProgressCallback in its options and calls it with a
// ProgressUpdate after each step; the tools hand it a ProgressPrinter, which
// decides how the update looks:
//   * on a terminal (isatty(fileno(stderr))) one line per phase, rewritten in
//     place with "\r" + clear-to-end-of-line ("\x1b[K"), redrawn at most
//     every tty_interval_s, and ended with a newline when the phase ends;
//   * otherwise (a log file, a pipe) plain lines, one per update, but at most
//     one per log_interval_s per phase, so a log stays readable.
// Either way the first update of a phase is shown at once, and the phase's
// last update (done, or the newest one when the phase changes or Finish is
// called) is never lost to throttling.
// The printed line reads "<phase> <step>/<steps>  <detail>" ("/<steps>" only
// when steps > 0), e.g.
//   refinement 3/7  12922 leaves, 45079 links, 812 refined
//
//   ProgressPrinter::Options print_options;
//   print_options.terminal = ProgressPrinter::StderrIsTerminal();
//   ProgressPrinter printer(stderr, print_options);
//   RadiosityOptions options;
//   options.progress = printer.Callback();
//   SolveRadiosity(scene, options, &summary);
//   printer.Finish();
//
// Units: intervals in seconds of steady-clock time.
// Thread safety: a callback is called from the thread that runs the phase
// (never concurrently by radiopt); ProgressPrinter is not thread-safe. The
// printer does not own its stream, which must outlive it.
#ifndef RADIOPT_BASE_PROGRESS_H_
#define RADIOPT_BASE_PROGRESS_H_

#include <cstdio>
#include <functional>
#include <string>

namespace radiopt {

struct ProgressUpdate {
  // Short name of the phase: "refinement", "influence factors", ...
  std::string phase;
  // Steps completed, >= 0.
  int step = 0;
  // Total steps if known (for refinement an upper bound: it may stop
  // early, and its last update says so with done), else 0.
  int steps = 0;
  // A short free-form status: counts, residuals, times.
  std::string detail;
  // True on the phase's last update.
  bool done = false;
};

// Empty (the default in every options struct) = no progress reported.
using ProgressCallback = std::function<void(const ProgressUpdate&)>;

// "<phase> <step>/<steps>  <detail>" as described above.
std::string FormatProgress(const ProgressUpdate& update);

class ProgressPrinter {
 public:
  struct Options {
    // Terminal mode: rewrite one line in place. False: plain lines.
    bool terminal = false;
    // Print nothing at all (--quiet).
    bool quiet = false;
    // Terminal mode: least time between redraws of the line, >= 0.
    double tty_interval_s = 0.1;
    // Plain mode: least time between two lines of one phase, >= 0.
    double log_interval_s = 1.0;
    // Seconds on a monotonic clock; empty = std::chrono::steady_clock
    // (tests inject a fake one).
    std::function<double()> clock_s;
  };

  // `out` must not be null.
  ProgressPrinter(std::FILE* out, const Options& options);
  // Ends an open line.
  ~ProgressPrinter();
  ProgressPrinter(const ProgressPrinter&) = delete;
  ProgressPrinter& operator=(const ProgressPrinter&) = delete;

  // isatty(fileno(stderr)).
  static bool StderrIsTerminal();

  void Update(const ProgressUpdate& update);
  // A permanent message line (not throttled); Finish()es the running phase
  // first so the two never share a line.
  void Message(const std::string& line);
  // Ends the running phase: shows its newest update if throttling held it
  // back, and ends an open terminal line with a newline. The next update
  // starts a new phase even if its name is the same.
  void Finish();
  // A callback that forwards to Update; the printer must outlive it.
  ProgressCallback Callback();

 private:
  double Now() const;
  void Print(const ProgressUpdate& update);

  std::FILE* out_;
  Options options_;
  // The running phase ("" after a done update), whether its line is open
  // (terminal mode) and when it was last printed.
  std::string phase_;
  bool line_open_ = false;
  double last_print_s_ = 0.0;
  // The newest update that throttling held back, if any.
  bool pending_ = false;
  ProgressUpdate pending_update_;
};

}  // namespace radiopt

#endif  // RADIOPT_BASE_PROGRESS_H_
