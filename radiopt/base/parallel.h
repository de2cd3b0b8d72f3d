// ParallelFor: chunked loops on a persistent thread pool (base/).
//
// radiopt's parallel loops write disjoint outputs, and each index's work
// depends only on the index, so results are bit-identical for any thread
// count. The pool's threads are started once and reused: a gathering sweep
// is ~0.1 ms of work, less than starting a thread.
//
//   ParallelFor(n, options.threads, [&](int begin, int end) {
//     for (int i = begin; i < end; ++i) out[i] = Work(i);
//   });
//
// `threads` <= 1 runs inline on the caller's thread. A ParallelFor called
// from inside another (or while the pool serves another caller) runs inline
// too. Thread safety: `body` is called concurrently on disjoint ranges.
#ifndef RADIOPT_BASE_PARALLEL_H_
#define RADIOPT_BASE_PARALLEL_H_

#include <algorithm>
#include <functional>
#include <thread>

namespace radiopt {

// Number of hardware threads (at least 1).
inline int HardwareThreads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

namespace internal {
// Runs chunk(c) for every c in [0, chunks) on the caller plus up to
// `helpers` pool threads. Returns false (having run nothing) when the pool
// is busy or the caller is a pool thread; the caller then runs inline.
bool RunOnPool(int chunks, int helpers, const std::function<void(int)>& chunk);
}  // namespace internal

// Calls body(begin, end) over [0, n) split into chunks of at least
// `min_chunk` indices, on up to `threads` threads.
template <typename Body>
void ParallelFor(int n, int threads, Body&& body, int min_chunk = 64) {
  if (n <= 0) return;
  const int max_useful = std::max(1, n / std::max(1, min_chunk));
  const int workers = std::min(std::max(1, threads), max_useful);
  if (workers > 1) {
    // More chunks than threads balances uneven work; the partition depends
    // only on (n, workers).
    const int chunks = workers * 8;
    auto run_chunk = [&](int c) {
      const int begin = static_cast<int>(static_cast<long long>(n) * c / chunks);
      const int end = static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks);
      if (begin < end) body(begin, end);
    };
    if (internal::RunOnPool(chunks, workers - 1, run_chunk)) return;
  }
  body(0, n);
}

}  // namespace radiopt

#endif  // RADIOPT_BASE_PARALLEL_H_
