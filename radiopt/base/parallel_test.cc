#include "radiopt/base/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <vector>

namespace radiopt {
namespace {

TEST(ParallelFor, CoversEveryIndexOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    for (int n : {0, 1, 63, 64, 1000, 12345}) {
      std::vector<int> hits(n, 0);
      ParallelFor(
          n, threads,
          [&](int begin, int end) {
            for (int i = begin; i < end; ++i) ++hits[i];
          },
          /*min_chunk=*/8);
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << "n " << n << " threads " << threads;
    }
  }
}

TEST(ParallelFor, NestedCallsRunInlineAndStillCoverEverything) {
  std::atomic<long long> sum{0};
  ParallelFor(
      64, 2,
      [&](int begin, int end) {
        for (int i = begin; i < end; ++i) {
          ParallelFor(
              100, 2,
              [&](int b, int e) {
                for (int k = b; k < e; ++k) sum += k;
              },
              1);
        }
      },
      1);
  EXPECT_EQ(sum.load(), 64LL * 4950);
}

TEST(ParallelFor, ManySmallJobsInARow) {
  // What a solver does: thousands of short sweeps.
  std::vector<double> out(5000);
  for (int rep = 0; rep < 2000; ++rep) {
    ParallelFor(
        5000, 2,
        [&](int begin, int end) {
          for (int i = begin; i < end; ++i) out[i] = rep + i;
        },
        256);
  }
  EXPECT_EQ(out[4999], 1999 + 4999);
}

}  // namespace
}  // namespace radiopt
