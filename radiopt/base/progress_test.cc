// ProgressPrinter on a fake stream (an in-memory FILE*) with a fake clock:
// in-place rewriting on a terminal, throttled plain lines otherwise, and
// silence with quiet.
#include "radiopt/base/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace radiopt {
namespace {

// An open_memstream stream whose text can be read back at any time.
class FakeStream {
 public:
  FakeStream() : file_(open_memstream(&buffer_, &size_)) {}
  ~FakeStream() {
    std::fclose(file_);
    std::free(buffer_);
  }
  std::FILE* file() { return file_; }
  std::string text() {
    std::fflush(file_);
    return std::string(buffer_, size_);
  }

 private:
  char* buffer_ = nullptr;
  size_t size_ = 0;
  std::FILE* file_;
};

ProgressPrinter::Options WithClock(bool terminal, const double* now_s) {
  ProgressPrinter::Options options;
  options.terminal = terminal;
  options.clock_s = [now_s] { return *now_s; };
  return options;
}

ProgressUpdate Step(const std::string& phase, int step, int steps, const std::string& detail,
                    bool done = false) {
  ProgressUpdate u;
  u.phase = phase;
  u.step = step;
  u.steps = steps;
  u.detail = detail;
  u.done = done;
  return u;
}

TEST(FormatProgress, PhaseStepStepsAndDetail) {
  EXPECT_EQ(FormatProgress(Step("refinement", 3, 7, "12 leaves")), "refinement 3/7  12 leaves");
  EXPECT_EQ(FormatProgress(Step("solve", 2, 0, "")), "solve 2");
}

TEST(ProgressPrinter, TerminalRewritesOneLineInPlaceAndEndsItWhenThePhaseEnds) {
  FakeStream stream;
  double now = 0.0;
  {
    ProgressPrinter printer(stream.file(), WithClock(/*terminal=*/true, &now));
    printer.Update(Step("refinement", 1, 3, "long detail text"));
    now = 1.0;
    printer.Update(Step("refinement", 2, 3, "short"));
    now = 2.0;
    printer.Update(Step("refinement", 3, 3, "end", /*done=*/true));
    now = 3.0;
    printer.Update(Step("solve", 0, 1, "going"));
    // The destructor ends the open "solve" line.
  }
  EXPECT_EQ(stream.text(),
            "\rrefinement 1/3  long detail text\x1b[K"
            "\rrefinement 2/3  short\x1b[K"
            "\rrefinement 3/3  end\x1b[K\n"
            "\rsolve 0/1  going\x1b[K\n");
}

TEST(ProgressPrinter, TerminalThrottlesRedrawsButAlwaysDrawsTheLastUpdate) {
  FakeStream stream;
  double now = 0.0;
  ProgressPrinter::Options options = WithClock(true, &now);
  options.tty_interval_s = 0.1;
  ProgressPrinter printer(stream.file(), options);
  printer.Update(Step("influence factors", 1, 3, "a"));  // First: drawn.
  now = 0.05;
  printer.Update(Step("influence factors", 2, 3, "b"));  // Too soon: skipped.
  now = 0.06;
  printer.Update(Step("influence factors", 3, 3, "c", true));  // Done: drawn.
  EXPECT_EQ(stream.text(), "\rinfluence factors 1/3  a\x1b[K\rinfluence factors 3/3  c\x1b[K\n");
}

TEST(ProgressPrinter, PlainModePrintsLinesThrottledPerPhaseKeepingFirstAndLast) {
  FakeStream stream;
  double now = 0.0;
  ProgressPrinter::Options options = WithClock(/*terminal=*/false, &now);
  options.log_interval_s = 1.0;
  ProgressPrinter printer(stream.file(), options);
  // Ten updates 0.25 s apart: the first, then one per second, then the last.
  for (int i = 1; i <= 10; ++i) {
    now = 0.25 * (i - 1);
    printer.Update(Step("BFGS iteration", i, 10, "x", i == 10));
  }
  printer.Message("summary line");
  const std::string text = stream.text();
  EXPECT_EQ(text,
            "BFGS iteration 1/10  x\n"   // t = 0
            "BFGS iteration 5/10  x\n"   // t = 1.0
            "BFGS iteration 9/10  x\n"   // t = 2.0
            "BFGS iteration 10/10  x\n"  // t = 2.25, done
            "summary line\n");
  EXPECT_EQ(text.find('\r'), std::string::npos) << "carriage return in a log";
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << "escape sequence in a log";
}

TEST(ProgressPrinter, ThrottledLastUpdateIsShownWhenThePhaseEnds) {
  for (bool terminal : {false, true}) {
    FakeStream stream;
    double now = 0.0;
    ProgressPrinter printer(stream.file(), WithClock(terminal, &now));
    printer.Update(Step("BFGS iteration", 0, 5, "a"));
    now = 0.01;
    printer.Update(Step("BFGS iteration", 1, 5, "b"));  // Held back.
    now = 0.02;
    printer.Update(Step("BFGS iteration", 2, 5, "c"));  // Held back, newest.
    printer.Finish();  // No done update came (the optimiser stopped).
    now = 0.03;
    printer.Update(Step("refinement", 1, 7, "d", true));
    const std::string want =
        terminal ? "\rBFGS iteration 0/5  a\x1b[K\rBFGS iteration 2/5  c\x1b[K\n"
                   "\rrefinement 1/7  d\x1b[K\n"
                 : "BFGS iteration 0/5  a\nBFGS iteration 2/5  c\nrefinement 1/7  d\n";
    EXPECT_EQ(stream.text(), want) << (terminal ? "terminal" : "plain");
  }
}

TEST(ProgressPrinter, PhaseChangeShowsTheOldPhasesHeldBackUpdate) {
  FakeStream stream;
  double now = 0.0;
  ProgressPrinter printer(stream.file(), WithClock(false, &now));
  printer.Update(Step("refinement", 1, 7, "a"));
  printer.Update(Step("refinement", 2, 7, "b"));  // Held back.
  printer.Update(Step("solve", 0, 1, "c"));
  EXPECT_EQ(stream.text(), "refinement 1/7  a\nrefinement 2/7  b\nsolve 0/1  c\n");
}

TEST(ProgressPrinter, APhaseThatRunsAgainStartsAfresh) {
  FakeStream stream;
  double now = 0.0;
  ProgressPrinter printer(stream.file(), WithClock(false, &now));
  printer.Update(Step("solve", 1, 1, "first", true));
  now = 0.1;  // Within the interval, but a new run of the phase.
  printer.Update(Step("solve", 0, 1, "second"));
  EXPECT_EQ(stream.text(), "solve 1/1  first\nsolve 0/1  second\n");
}

TEST(ProgressPrinter, MessageEndsAnOpenTerminalLineFirst) {
  FakeStream stream;
  double now = 0.0;
  ProgressPrinter printer(stream.file(), WithClock(true, &now));
  printer.Update(Step("refinement", 1, 7, "x"));
  printer.Message("42 variables");
  printer.Finish();  // Nothing open: prints nothing.
  EXPECT_EQ(stream.text(), "\rrefinement 1/7  x\x1b[K\n42 variables\n");
}

TEST(ProgressPrinter, QuietPrintsNothing) {
  FakeStream stream;
  double now = 0.0;
  for (bool terminal : {true, false}) {
    ProgressPrinter::Options options = WithClock(terminal, &now);
    options.quiet = true;
    ProgressPrinter printer(stream.file(), options);
    printer.Update(Step("refinement", 1, 2, "x"));
    printer.Update(Step("refinement", 2, 2, "y", true));
    printer.Message("m");
    printer.Callback()(Step("solve", 1, 1, "z", true));
  }
  EXPECT_EQ(stream.text(), "");
}

TEST(ProgressPrinter, CallbackForwardsToUpdate) {
  FakeStream stream;
  double now = 0.0;
  ProgressPrinter printer(stream.file(), WithClock(false, &now));
  const ProgressCallback callback = printer.Callback();
  callback(Step("shadow rays", 1, 2, "Spot1"));
  EXPECT_EQ(stream.text(), "shadow rays 1/2  Spot1\n");
}

}  // namespace
}  // namespace radiopt
