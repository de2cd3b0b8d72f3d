// ParallelFor: static-chunked loops over std::thread (base/).
//
// radiopt's parallel loops write disjoint outputs, and each chunk's work is
// fixed by (n, threads) alone, so results are bit-identical for any thread
// count as long as each index's computation does not depend on others.
//
//   ParallelFor(n, options.threads, [&](int begin, int end) {
//     for (int i = begin; i < end; ++i) out[i] = Work(i);
//   });
//
// `threads` <= 1 runs inline on the caller's thread. Thread safety: `body`
// is called concurrently on disjoint ranges.
#ifndef RADIOPT_BASE_PARALLEL_H_
#define RADIOPT_BASE_PARALLEL_H_

#include <algorithm>
#include <thread>
#include <vector>

namespace radiopt {

// Number of hardware threads (at least 1).
inline int HardwareThreads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// Calls body(begin, end) over [0, n) split into chunks of at least
// `min_chunk` indices, on up to `threads` threads.
template <typename Body>
void ParallelFor(int n, int threads, Body&& body, int min_chunk = 64) {
  if (n <= 0) return;
  const int max_useful = std::max(1, n / std::max(1, min_chunk));
  const int workers = std::min(std::max(1, threads), max_useful);
  if (workers == 1) {
    body(0, n);
    return;
  }
  // More chunks than threads balances uneven work; chunks are claimed in a
  // fixed interleaved order, so the partition never depends on timing.
  const int chunks = workers * 8;
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  auto run = [&](int worker) {
    for (int c = worker; c < chunks; c += workers) {
      const int begin = static_cast<int>(static_cast<long long>(n) * c / chunks);
      const int end = static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks);
      if (begin < end) body(begin, end);
    }
  };
  for (int w = 1; w < workers; ++w) pool.emplace_back(run, w);
  run(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace radiopt

#endif  // RADIOPT_BASE_PARALLEL_H_
