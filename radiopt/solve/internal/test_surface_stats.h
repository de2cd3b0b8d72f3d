// Test kit for solve/ tests: one surface's statistics by name, as the
// analytic and stability tests look them up. Not installed.
#ifndef RADIOPT_SOLVE_INTERNAL_TEST_SURFACE_STATS_H_
#define RADIOPT_SOLVE_INTERNAL_TEST_SURFACE_STATS_H_

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "radiopt/solve/surface_statistics.h"

namespace radiopt {

// The entry of `all` named `name`; a test failure (and the first entry) if
// there is none, so a renamed surface fails the test instead of crashing.
inline const SurfaceStatistics& Stats(const std::vector<SurfaceStatistics>& all,
                                      const std::string& name) {
  for (const SurfaceStatistics& s : all)
    if (s.name == name) return s;
  ADD_FAILURE() << "no surface " << name;
  return all.front();
}

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_INTERNAL_TEST_SURFACE_STATS_H_
