// The scene-level benchmark harness as a library (bench/, the stage after
// output/): suites of SolveRadiosity runs swept over accuracy settings,
// optimiser runs and a gradient study, with their outputs (bench.json,
// bench.csv, PNGs through gnuplot). tools/radiopt_bench maps its flags onto
// BenchOptions and calls MakeBenchPlan and RunBench; bench/README.md says
// what each suite measures and every output key.
//
//   BenchOptions options;                    // The flags' defaults.
//   options.suite = "analytic";
//   options.out = "/tmp/bench";
//   StatusOr<BenchPlan> plan = MakeBenchPlan(options);   // InvalidArgument: a bad option
//   Status done = RunBench(*plan, std::cout);            // Files, runs, outputs
//
// Suites (Suite below): "accuracy" covers the analytic, default, splash2 and
// large scene sets (one table, one loop); "optimizer" and "gradient" the
// optimiser; "truth" compares radiopt with the reference light tracer
// (reference/) on the default and SPLASH-2 rooms, the optimised designs and
// the EN 12464-1 office's grid points; "scaling" solves procedural
// buildings from ~1 k to >= 1 M input triangles, with clustering and
// without. Each accuracy, scaling and optimiser
// configuration runs in a forked child (child_process.h).
// The error metrics are in metrics.h, the targets in targets.h
// (bench/targets.json), the gnuplot scripts in bench/plots/.
//
// Library code: nothing here reads flags or exits; `log` gets the progress
// tables. A run that failed is a row saying so, not an error.
#ifndef RADIOPT_BENCH_BENCH_H_
#define RADIOPT_BENCH_BENCH_H_

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/bench/targets.h"
#include "radiopt/scene/procedural_scene.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

// Everything radiopt_bench's flags set, with the same names, meanings and
// defaults (the tool's --help and bench/README.md describe each). Lists are
// comma-separated text, as on the command line; MakeBenchPlan checks them.
struct BenchOptions {
  std::string suite = "analytic,default,splash2,large,optimizer,gradient";
  std::string out = "bench/results";
  std::string thresholds = "3e-3,1e-3,3e-4,1e-4,3e-5";
  std::string sweeps = "bf_threshold,min_element_area,visibility_samples,solver_tolerance";
  std::string min_element_areas = "3e-2,1e-2,3e-3,1e-3,3e-4";
  std::string visibility_samples = "1,4,16,36,64";
  std::string solver_tolerances = "1e-2,1e-3,1e-4,1e-5,1e-7";
  double reference_factor = 10.0;
  int reference_visibility_samples = 256;
  double reference_solver_tolerance = 1e-12;
  std::string large_floors = "1x1:1,2x2:1,4x3:1,4x3:2";
  double large_threshold = 1e-4;
  double large_min_element_area = 1e-3;  // m².
  double large_light_threshold = 2e-5;
  int large_repeat = 1;
  int threads = 1;
  int repeat = 3;
  int max_run_seconds = 600;
  std::string testdata_dir;  // radiopt's testdata folder; required.
  std::string peers_dir;     // Folder with splash2/room_reference_bf1.5e-4.json.
  std::string bench_dir;     // Folder with targets.json and plots/*.gp; required.
  bool plots = true;
  std::string optimizer_scene;  // Required with the optimizer or gradient suite.
  std::string optimizer_goals = "default,clear,private,emission_only";
  int optimizer_max_iterations = -1;
  int optimizer_threads = 0;  // 0 = all hardware threads.
  int optimizer_repeat = 1;
  std::string gradient_goals = "default";
  std::string gradient_tolerances = "1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10";
  double gradient_reference_tolerance = 1e-12;
  double gradient_step = 1e-5;
  int gradient_repeat = 3;
  int64_t truth_photons = 4'000'000;
  int64_t truth_paths_per_point = 16'384;
  std::string truth_goals = "default,clear,private";
  // The scaling suite (bench/README.md "Scaling").
  std::string scaling_sizes = "1k,3k,10k,30k,100k,300k,1M";
  double scaling_threshold = 1e-4;
  bool scaling_unclustered = true;
  int scaling_max_run_seconds = 600;
  int64_t scaling_max_memory_mib = 16384;
  int64_t scaling_accuracy_max_triangles = 10000;
  // RefinementOptions::cluster_source_error_factor of the clustered runs.
  double scaling_cluster_source_error_factor = 0.0;
};

// One size of the scaling suite's ladder: the spec as given and the
// building it names (ParseScalingSize).
struct ScalingSize {
  std::string spec;
  ProceduralBuildingOptions building;
  int64_t triangles = 0;  // BuildingTriangles(building).
};

// A --scaling_sizes entry: a triangle count with an optional k (10^3) or M
// (10^6) suffix ("1k", "2.5k", "1M", "1500"), the smallest building with at
// least that many (BuildingForTriangles); or an explicit layout
// "STOREYSxROOMSXxROOMSZ[:WORKSTATIONS[:SEGMENTS]]" ("2x4x3", "1x1x1:1:4")
// with the other fields at their defaults. InvalidArgument naming the entry.
StatusOr<ScalingSize> ParseScalingSize(const std::string& spec);

// Writes the building of `spec` (ParseScalingSize) as DIR/building.glb and
// DIR/goals.json for radiopt_optimize: the emission of the four luminaires
// of room S0_R0_0 free (exitance 0..20 000 lm/m²), minimum energy, and a calculation
// grid on that room's first desk (1 cm above its top) whose mean must reach
// 500 lx. Prints what it wrote to `log`. Errors: a bad spec
// (InvalidArgument) or a file that cannot be written.
Status WriteScalingScene(const std::string& spec, const std::string& dir, std::ostream& log);

// One swept setting: its values, coarsest first, and its self-converged
// reference value (finer than all of them).
struct SweepPlan {
  std::string parameter;  // bf_threshold, min_element_area, visibility_samples, solver_tolerance.
  std::vector<double> values;
  double reference_value = 0.0;
};

struct FloorPlan {
  int rooms_x = 0, rooms_z = 0, subdivision = 0;
};

// BenchOptions parsed and checked: what RunBench does.
struct BenchPlan {
  BenchOptions options;  // As given (bench.json's "flags" quote them).
  std::vector<std::string> suites;
  std::vector<double> thresholds;  // Coarsest first.
  std::vector<FloorPlan> floors;
  RadiosityOptions radiosity;  // Defaults with options.threads.
  std::vector<SweepPlan> sweeps;
  std::vector<std::string> optimizer_goals;  // Paths.
  std::string gradient_goals;                // Path.
  std::vector<double> gradient_tolerances;   // Loosest first.
  std::vector<std::string> truth_goals;      // Paths.
  std::vector<ScalingSize> scaling_sizes;    // Smallest first.
  int optimizer_threads = 1;                 // Resolved (0 -> hardware threads).

  bool Wants(const std::string& suite) const;
};

// InvalidArgument naming the option (as --name) and its value when one is
// out of range or a list does not parse.
StatusOr<BenchPlan> MakeBenchPlan(const BenchOptions& options);

// What every suite reads: the plan, the targets, where outputs go.
struct BenchContext {
  const BenchPlan* plan = nullptr;
  BenchTargets targets;
  bool have_gnuplot = false;  // options.plots and gnuplot on the PATH.
  std::ostream* log = nullptr;
};

// One suite of the harness. Load() reads every input (a bad scene or goals
// file is an error before anything runs); Run() measures, prints its table
// to context.log, writes its own files (CSV, .dat, PNG) under options.out
// and adds its part of bench.json to `doc`.
class Suite {
 public:
  virtual ~Suite() = default;
  virtual std::string name() const = 0;
  virtual Status Load(const BenchContext& context) = 0;
  virtual Status Run(const BenchContext& context, nlohmann::json* doc) = 0;
};

// The suites `plan` asks for, in the order they run.
std::vector<std::unique_ptr<Suite>> MakeSuites(const BenchPlan& plan);

// Loads every suite, makes options.out, runs them and writes bench.json
// (and bench.csv when there are accuracy runs). Errors: an input that
// cannot be read (NotFound / InvalidArgument) or an output that cannot be
// written.
Status RunBench(const BenchPlan& plan, std::ostream& log);

}  // namespace radiopt

#endif  // RADIOPT_BENCH_BENCH_H_
