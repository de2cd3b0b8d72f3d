// Helpers shared by the benchmark suites (bench/ only; not installed API).
#ifndef RADIOPT_BENCH_INTERNAL_BENCH_UTIL_H_
#define RADIOPT_BENCH_INTERNAL_BENCH_UTIL_H_

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/bench/bench.h"
#include "radiopt/bench/child_process.h"
#include "radiopt/bench/metrics.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace bench_internal {

// The swept settings, in the order of the settings plot's panels.
inline constexpr const char* kSweepParameters[] = {"bf_threshold", "min_element_area",
                                                   "visibility_samples", "solver_tolerance"};

std::vector<std::string> Split(const std::string& s, char sep);
// A whole finite number, nothing after it.
bool ParseDouble(const std::string& s, double* value);
// "path/to/room.gltf" -> "room".
std::string Stem(const std::string& path);
double SecondsSince(std::chrono::steady_clock::time_point start);
// CPU seconds used by this process so far, all threads.
double ProcessCpuSeconds();
// A value that could not be computed is NaN in the results (null in JSON).
double ValueOrNan(const StatusOr<double>& value);
// A JSON number, NaN when the key is absent, null or not a number.
double Number(const nlohmann::json& j, const char* key);
// One CSV cell: strings quoted when needed, booleans 1/0, doubles with 6 digits.
std::string CsvCell(const nlohmann::json& row, const std::string& key);
// `ok`, `message` and the child's memory as the rows of bench.json carry them.
nlohmann::json ChildJson(const ChildResult& child);
// ChildJson with the child's output (a JSON object) merged in;
// {"ok": false, "message": ...} when the child failed or wrote no object.
nlohmann::json ChildOutputJson(const ChildResult& child);

// Writes OUT/<name>.gp, which sets `variables` (gnuplot statements) and
// loads BENCH_DIR/plots/<script>, and runs gnuplot on it when available.
// A failure to write or plot is reported on `log`, not fatal.
void Plot(const BenchContext& context, const std::string& name, const std::string& script,
          const std::string& variables);
// A gnuplot string literal: 'text' with quotes doubled.
std::string GnuplotString(const std::string& text);

// The optimizer and gradient suites' scene; errors name --optimizer_scene.
StatusOr<Scene> ReadSceneFlag(const std::string& path);

// One SolveAndMeasure: the fastest of `repeat` solves.
struct SolveMeasurement {
  bool ok = false;
  std::string message;  // When !ok.
  std::string outcome;  // ToString(SolveOutcome) of the fastest solve.
  RadiositySummary summary;
  double wall_s = 0.0;
  std::vector<SurfaceMeans> surfaces;
  // Where the links go (TransportOperator::Census) and, of the element
  // links, those between two input triangles.
  LinkCensus census;
  int64_t input_pair_links = 0;
};

// Solves `repeat` times and keeps the fastest run's numbers and per-surface
// means. Runs in a child: its VmHWM was reset when it started.
SolveMeasurement SolveAndMeasure(const Scene& scene, const RadiosityOptions& options, int repeat);
nlohmann::json SurfacesJson(const std::vector<SurfaceMeans>& surfaces);
// The keys of bench.json's rows; also what crosses the child's pipe.
nlohmann::json MeasurementJson(const SolveMeasurement& m);
// The parent's side of the pipe: the row keys back into the typed result.
SolveMeasurement MeasurementFromJson(const nlohmann::json& j);

std::unique_ptr<Suite> MakeAccuracySuite();
std::unique_ptr<Suite> MakeOptimizerSuite();
std::unique_ptr<Suite> MakeGradientSuite();
std::unique_ptr<Suite> MakeTruthSuite();
std::unique_ptr<Suite> MakeScalingSuite();

}  // namespace bench_internal
}  // namespace radiopt

#endif  // RADIOPT_BENCH_INTERNAL_BENCH_UTIL_H_
