// The benchmark harness's speed and accuracy targets (bench/), read from a
// file (bench/targets.json) instead of being compiled in, so that changing a
// target is a data change the results and the README can cite.
//
//   {
//     "accuracy": {"max_relative_error": 0.01},
//     "optimizer": {
//       "targets": [{"name": "emission-only converges in < 1 s", "design": "linear",
//                    "min_variables": 0, "limit_s": 1.0}, ...],
//       "none": "none (mixed with fewer than 8 variables)"},
//     "truth": {"max_l1_relative": 0.01, "max_surface_relative": 0.05,
//               "max_energy_difference": 0.003, "max_point_rms_relative": 0.01,
//               "max_point_abs_relative": 0.03}
//   }
//
// accuracy.max_relative_error (in (0, 1)) is the error a sweep's
// "time_to_1pct_s" looks for. An optimiser target applies to a run whose
// design space is "linear" (emissions and fluxes only) or "nonlinear" and has
// at least min_variables variables; the first that applies is the run's
// target, `none` names the verdict when none does. A target holds when Ceres
// reported convergence and the time is below limit_s (seconds, > 0). An
// optional iteration_limit_s (seconds, > 0) bounds the optimisation phase's
// wall time per BFGS iteration, converged or not.
//
// truth (optional; these defaults without it) is what the truth suite holds
// radiopt to against the reference tracer: the area-weighted L1 error, the
// largest error of a surface with >= 1 % of the area, |absorbed/emitted of
// radiopt − of the reference|, and the calculation points' RMS and largest
// relative error; all in (0, 1).
//
// scaling (optional; without it the scaling suite judges nothing) is what
// the scaling suite holds the clustered runs to:
//   "scaling": {"targets": [{"name": "100 000 triangles in <= 60 s and <= 4 GB",
//                            "triangles": 100000, "max_total_s": 60,
//                            "max_peak_rss_mib": 4096}, ...],
//               "max_links_exponent": 1.2}
// A size target applies to the smallest clustered row with at least
// `triangles` input triangles (an integer >= 1); it holds when that row
// finished with RadiositySummary::total_time_s <= max_total_s (> 0) and
// peak RSS <= max_peak_rss_mib (> 0). max_links_exponent (> 0) bounds the
// fitted exponent of links against input triangles.
//
// studio (optional; without it nothing judges the studio) is what the studio
// latency bench (web/bench/studio_latency.mjs, which reads this file itself)
// holds the page to:
//   "studio": {"max_latency_ms_median": 100}
// the median over a run's iterations of the time from an iteration's end on
// the server to its colours on the browser's screen, in milliseconds (> 0).
//
// Every other key is required and an unknown key is an error naming the
// file and the key. Values; thread-safe.
#ifndef RADIOPT_BENCH_TARGETS_H_
#define RADIOPT_BENCH_TARGETS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "radiopt/base/status.h"

namespace radiopt {

struct OptimizerSpeedTarget {
  std::string name;
  bool linear = false;             // Applies to linear ("linear") or other ("nonlinear") designs.
  int min_variables = 0;           // >= 0.
  double limit_s = 0.0;            // > 0.
  double iteration_limit_s = 0.0;  // > 0; 0: no per-iteration target.
};

struct TruthTargets {
  double max_l1_relative = 0.01;
  double max_surface_relative = 0.05;
  double max_energy_difference = 0.003;
  double max_point_rms_relative = 0.01;
  double max_point_abs_relative = 0.03;
};

struct ScalingSizeTarget {
  std::string name;
  int64_t triangles = 0;
  double max_total_s = 0.0;
  double max_peak_rss_mib = 0.0;
};

struct ScalingTargets {
  std::vector<ScalingSizeTarget> sizes;
  double max_links_exponent = 0.0;  // 0: no "scaling" block in the file.
};

struct StudioTargets {
  double max_latency_ms_median = 0.0;  // 0: no "studio" block in the file.
};

struct BenchTargets {
  double max_relative_error = 0.01;
  TruthTargets truth;
  ScalingTargets scaling;
  StudioTargets studio;
  std::vector<OptimizerSpeedTarget> optimizer;
  std::string no_optimizer_target;
};

// Parses the text of a targets file; `source` names it in messages.
StatusOr<BenchTargets> ParseTargets(const std::string& text, const std::string& source);
StatusOr<BenchTargets> ReadTargetsFile(const std::string& path);

// What the optimiser suite measured of one run, and the verdict on it.
struct OptimizerTimes {
  bool linear = false;
  int variables = 0;
  bool converged = false;
  double optimizer_s = 0.0;           // Optimisation phase, set-up excluded.
  double total_s = 0.0;               // Set-up + optimisation.
  double time_per_iteration_s = 0.0;  // optimizer_s / iterations.
};
struct TargetVerdict {
  std::string name;
  bool applies = false;  // False: `name` is BenchTargets::no_optimizer_target.
  double limit_s = 0.0;
  bool holds_optimizer_phase = false;
  bool holds_including_setup = false;
  double iteration_limit_s = 0.0;  // 0: the target has none.
  bool holds_per_iteration = false;
};
TargetVerdict JudgeOptimizerRun(const BenchTargets& targets, const OptimizerTimes& run);

// One clustered row of the scaling suite, as its targets read it.
struct ScalingPoint {
  int64_t triangles = 0;
  bool finished = false;  // False: failed or hit the time limit.
  double total_s = 0.0;
  double peak_rss_mib = 0.0;
};
// "holds", "FAILS" or "not measured" (no row that large, or fewer than two
// points for the exponent), with the row judged and why.
struct ScalingVerdict {
  std::string name;
  std::string verdict;
  int64_t row_triangles = 0;  // 0: none.
  std::string detail;         // "41.2 s, 2 310 MiB", "timed out", "exponent 1.07".
};
// The size targets in file order, then the links exponent (NaN: not fitted).
std::vector<ScalingVerdict> JudgeScaling(const ScalingTargets& targets,
                                         const std::vector<ScalingPoint>& clustered,
                                         double links_exponent);

}  // namespace radiopt

#endif  // RADIOPT_BENCH_TARGETS_H_
