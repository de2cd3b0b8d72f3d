// Wall-clock phase timing for summaries (base/).
#ifndef RADIOPT_BASE_TIMING_H_
#define RADIOPT_BASE_TIMING_H_

#include <chrono>

namespace radiopt {

// Seconds of steady-clock time since `start`.
inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace radiopt

#endif  // RADIOPT_BASE_TIMING_H_
