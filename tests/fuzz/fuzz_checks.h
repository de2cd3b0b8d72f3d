// Oracles shared by the libFuzzer targets in tests/fuzz/.
//
// Besides "does not crash" (ASan, UBSan, LeakSanitizer), a reader must fail
// cleanly: a non-OK status carries a message whose every line starts with the
// context it was given (the file name), as radiopt's readers promise. A
// broken promise aborts, so libFuzzer keeps the input as a crash.
//
// Thread safety: stateless; the fuzzers are single-threaded.
#ifndef RADIOPT_TESTS_FUZZ_FUZZ_CHECKS_H_
#define RADIOPT_TESTS_FUZZ_FUZZ_CHECKS_H_

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "radiopt/base/status.h"

namespace radiopt_fuzz {

[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "radiopt fuzz oracle: %s\n", what.c_str());
  std::abort();
}

// Aborts unless `status` is a clean reader error: a documented code
// (InvalidArgument or NotFound) and a message whose lines all start with
// `context` + ":".
inline void CheckCleanError(const radiopt::Status& status, const std::string& context) {
  if (status.ok()) return;
  if (status.code() != radiopt::StatusCode::kInvalidArgument &&
      status.code() != radiopt::StatusCode::kNotFound)
    Fail("unexpected status code for '" + context + "': " + status.ToString());
  if (status.message().empty()) Fail("empty error message for '" + context + "'");
  std::istringstream lines{std::string(status.message())};
  for (std::string line; std::getline(lines, line);) {
    if (line.compare(0, context.size() + 1, context + ":") != 0)
      Fail("error line does not start with '" + context + ":': " + line);
  }
}

}  // namespace radiopt_fuzz

#endif  // RADIOPT_TESTS_FUZZ_FUZZ_CHECKS_H_
