// Error metrics of the benchmark harness (bench/): the numbers behind the
// "error" columns of bench.json and the README's headline tables.
//
// Every accuracy error is a relative L1 norm of weighted means,
//
//   e = Σ_i w_i |x_i − x_ref,i| / Σ_i w_i |x_ref,i|,
//
// with w_i a surface's area (m²) and x_i one of its area-weighted means
// (radiosity lm/m², illuminance lux). It is NaN when the reference is all
// zeros (nothing to be relative to). The functions below pick the terms:
// self-convergence (radiosity Y per surface), the SPLASH-2 peer's per-polygon
// RGB, and the closed forms of testdata/manifest.json's "analytic" blocks.
//
//   std::vector<SurfaceMeans> run = ..., converged = ...;
//   double e = SelfConvergedError(run, converged);   // 0.0055 = 0.55 %
//
// Pure functions of their inputs; thread-safe.
#ifndef RADIOPT_BENCH_METRICS_H_
#define RADIOPT_BENCH_METRICS_H_

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <vector>

namespace radiopt {

// One surface's area-weighted means, as a run of the accuracy suites
// measures them.
struct SurfaceMeans {
  std::string name;
  double area_m2 = 0.0;
  std::array<double, 3> radiosity_rgb{0.0, 0.0, 0.0};  // lm/m² per channel.
  double radiosity_y = 0.0;                            // lm/m², luminance-weighted.
  double illuminance_y = 0.0;                          // lux.
};

// One term of a relative L1 norm: weight, value, reference.
struct ErrorTerm {
  double weight = 0.0;
  double value = 0.0;
  double reference = 0.0;
};

// Σ w |x − x_ref| / Σ w |x_ref|; NaN when Σ w |x_ref| is 0 (or no terms).
double RelativeL1(const std::vector<ErrorTerm>& terms);

// Self-convergence: each surface of `run` that `reference` also has, weight
// its area in `run`, value its mean radiosity Y. Surfaces missing from the
// reference are left out.
double SelfConvergedError(const std::vector<SurfaceMeans>& run,
                          const std::vector<SurfaceMeans>& reference);

// The peer's answer for one polygon (SPLASH-2's per_polygon entries).
struct PeerPolygon {
  double area_m2 = 0.0;
  std::array<double, 3> radiosity_rgb{0.0, 0.0, 0.0};
};

// Which of the peer's numbers an error compares.
enum class PeerChannel {
  kRed,
  kGreen,
  kBlue,
  kRgbSummed,  // R, G and B terms in one sum: the peer README's error column.
  kY,          // Rec. 709 luminance of each side, one term per polygon.
};

// Area-weighted (peer's area) relative L1 over the polygons the peer reports
// that `run` has by name; surfaces the peer omits are left out.
double PeerError(const std::map<std::string, PeerPolygon>& peer,
                 const std::vector<SurfaceMeans>& run, PeerChannel channel);

// Closed forms (manifest "analytic" blocks), each as a relative L1:
// every surface's radiosity Y against one value (furnace: B = E / (1 − ρ)),
double UniformRadiosityError(const std::vector<SurfaceMeans>& run, double radiosity_lm_per_m2);
// the area-weighted mean illuminance of all surfaces against one value
// (one term, weight 1),
double MeanIlluminanceError(const std::vector<SurfaceMeans>& run, double illuminance_lux);
// one named surface's mean illuminance against one value (NaN if absent),
double SurfaceIlluminanceError(const std::vector<SurfaceMeans>& run, const std::string& surface,
                               double illuminance_lux);
// and a named surface's received flux (mean illuminance × area) against an
// interval [min_lm, max_lm]: its distance from the interval / max_lm (0
// inside; min = max for a single value).
double ReceivedFluxError(const std::vector<SurfaceMeans>& run, const std::string& surface,
                         double min_lm, double max_lm);

// Gradient comparison, CheckGradient's measure (objective/gradient_check.h):
// max_j |g_j − r_j| / max(|g_j|, |r_j|, 1e-4 max_k |r_k|); 0 for equal
// vectors. g and r must have the same size.
double MaxRelativeError(const Eigen::VectorXd& g, const Eigen::VectorXd& r);

// A point of a sweep: total time and error of one run.
struct TimedError {
  double total_s = 0.0;
  double error = 0.0;  // NaN when there is no reference.
  double setting = 0.0;
};

// The fastest run whose error is at most `max_error` (e.g. 0.01 for the
// README's "time to 1 %"); the index into `runs`, or -1 if none is. Runs
// with a NaN error or time never qualify.
int FastestWithin(const std::vector<TimedError>& runs, double max_error);

// A power law y = c x^k fitted by least squares on log-log (the scaling
// suite's "fitted exponent"): minimises Σ (ln y_i − ln c − k ln x_i)² over
// the points with x, y > 0 and finite. ok is false (k, c NaN) with fewer
// than two such points or when all their x are equal.
struct PowerLawFit {
  bool ok = false;
  double exponent = 0.0;     // k.
  double coefficient = 0.0;  // c, in y's unit per x's unit^k.
  int points = 0;            // Points used.
};
PowerLawFit FitPowerLaw(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace radiopt

#endif  // RADIOPT_BENCH_METRICS_H_
