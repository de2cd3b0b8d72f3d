// Test kit of the optimiser tests (optimize/internal/): the 1-D reference
// minimiser that known-answer optimisations are checked against.
#ifndef RADIOPT_OPTIMIZE_INTERNAL_UNIT_INTERVAL_SEARCH_H_
#define RADIOPT_OPTIMIZE_INTERNAL_UNIT_INTERVAL_SEARCH_H_

#include <algorithm>
#include <cmath>
#include <functional>

namespace radiopt {
namespace testing_internal {

// Minimises f on [0, 1]: a dense scan of `samples` + 1 points (so a
// non-convex f finds its best bracket), then golden section on that bracket
// until it is narrower than `tolerance`.
inline double MinimiseOnUnitInterval(const std::function<double(double)>& f, int samples = 400,
                                     double tolerance = 1e-12) {
  int best = 0;
  double best_value = f(0.0);
  for (int i = 1; i <= samples; ++i) {
    const double v = f(static_cast<double>(i) / samples);
    if (v < best_value) {
      best_value = v;
      best = i;
    }
  }
  double lo = std::max(0, best - 1) / static_cast<double>(samples);
  double hi = std::min(samples, best + 1) / static_cast<double>(samples);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = hi - g * (hi - lo), c = lo + g * (hi - lo);
  double fa = f(a), fc = f(c);
  while (hi - lo > tolerance) {
    if (fa < fc) {
      hi = c;
      c = a;
      fc = fa;
      a = hi - g * (hi - lo);
      fa = f(a);
    } else {
      lo = a;
      a = c;
      fa = fc;
      c = lo + g * (hi - lo);
      fc = f(c);
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace testing_internal
}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_INTERNAL_UNIT_INTERVAL_SEARCH_H_
