#include "radiopt/base/progress.h"

#include <unistd.h>

#include <chrono>

namespace radiopt {

std::string FormatProgress(const ProgressUpdate& update) {
  std::string line = update.phase + " " + std::to_string(update.step);
  if (update.steps > 0) line += "/" + std::to_string(update.steps);
  if (!update.detail.empty()) line += "  " + update.detail;
  return line;
}

ProgressPrinter::ProgressPrinter(std::FILE* out, const Options& options)
    : out_(out), options_(options) {}

ProgressPrinter::~ProgressPrinter() { Finish(); }

bool ProgressPrinter::StderrIsTerminal() { return ::isatty(::fileno(stderr)) != 0; }

double ProgressPrinter::Now() const {
  if (options_.clock_s) return options_.clock_s();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void ProgressPrinter::Update(const ProgressUpdate& update) {
  if (options_.quiet) return;
  const double now = Now();
  bool print = update.done;
  if (update.phase != phase_) {
    // A new phase: close the previous one and always show the start.
    Finish();
    phase_ = update.phase;
    print = true;
  }
  const double interval = options_.terminal ? options_.tty_interval_s : options_.log_interval_s;
  if (!print && now - last_print_s_ < interval) {
    pending_ = true;
    pending_update_ = update;
    return;
  }
  last_print_s_ = now;
  Print(update);
  // The same name may run again later (a second solve): a new phase then.
  if (update.done) Finish();
}

void ProgressPrinter::Print(const ProgressUpdate& update) {
  pending_ = false;
  const std::string line = FormatProgress(update);
  if (options_.terminal) {
    // Carriage return, the new text, then clear whatever a longer previous
    // line left to the right.
    std::fprintf(out_, "\r%s\x1b[K", line.c_str());
    line_open_ = true;
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
}

void ProgressPrinter::Message(const std::string& line) {
  if (options_.quiet) return;
  Finish();
  std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

void ProgressPrinter::Finish() {
  if (pending_) Print(pending_update_);
  phase_.clear();
  if (!line_open_) return;
  std::fputc('\n', out_);
  std::fflush(out_);
  line_open_ = false;
}

ProgressCallback ProgressPrinter::Callback() {
  return [this](const ProgressUpdate& update) { Update(update); };
}

}  // namespace radiopt
