// radiopt_bench: the scene-level benchmark harness, a front end of the bench
// stage (radiopt/bench/bench.h): its flags are BenchOptions, one each, with
// the same names and defaults. Suites, references, error metrics and every
// output are described in bench/README.md; the speed and accuracy targets
// are bench/targets.json, the gnuplot scripts bench/plots/*.gp.
//
//   radiopt_bench                                   # every suite
//   radiopt_bench --suite=splash2 --repeat=1 --out=/tmp/bench
//   radiopt_bench --suite=optimizer --out=bench/results/optimizer
//   radiopt_bench --suite=scaling --out=bench/results/scaling
//   radiopt_bench --write_scaling_scene=100k --out=out/floor_100k   # glb + goals.json
//
// Exit codes: 0 done (also when some runs failed: their rows say so);
// 1 a scene, goals, targets or output file could not be read or written;
// 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <iostream>

#include "radiopt/bench/bench.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(suite, "analytic,default,splash2,large,optimizer,gradient",
              "Comma-separated suites: analytic, default, splash2, large, optimizer, gradient, "
              "truth (radiopt against the reference light tracer), scaling (procedural "
              "buildings of 1 k to 1 M triangles); the last two are not in the default list.");
DEFINE_string(out, "bench/results", "Output folder (created if missing).");
DEFINE_string(thresholds, "3e-3,1e-3,3e-4,1e-4,3e-5",
              "Comma-separated BF thresholds (fractions of the radiated flux), each in (0, 1).");
DEFINE_string(sweeps, "bf_threshold,min_element_area,visibility_samples,solver_tolerance",
              "Settings swept on the analytic, default and splash2 scenes (one at a time, the "
              "others at their defaults): bf_threshold, min_element_area, visibility_samples, "
              "solver_tolerance.");
DEFINE_string(min_element_areas, "3e-2,1e-2,3e-3,1e-3,3e-4",
              "Comma-separated RefinementOptions::min_element_area_m2 values of the "
              "min_element_area sweep, m^2, each > 0.");
DEFINE_string(visibility_samples, "1,4,16,36,64",
              "Comma-separated ray samples per element link of the visibility_samples sweep, "
              "each an integer in 1..4096.");
DEFINE_string(solver_tolerances, "1e-2,1e-3,1e-4,1e-5,1e-7",
              "Comma-separated RadiosityOptions::tolerance_relative values of the "
              "solver_tolerance sweep, each in (0, 1).");
DEFINE_double(reference_factor, 10.0,
              "Self-converged references of the bf_threshold and min_element_area sweeps run at "
              "the finest value divided by this; > 1.");
DEFINE_int32(reference_visibility_samples, 256,
             "Self-converged reference of the visibility_samples sweep; 1..65536 and more than "
             "every value of --visibility_samples.");
DEFINE_double(reference_solver_tolerance, 1e-12,
              "Self-converged reference of the solver_tolerance sweep; in (0, 1) and below "
              "every value of --solver_tolerances.");
DEFINE_string(large_floors, "1x1:1,2x2:1,4x3:1,4x3:2",
              "Procedural floors of the large suite, each ROOMSXxROOMSZ:SUBDIVISION.");
DEFINE_double(large_threshold, 1e-4, "BF threshold of the large suite; in (0, 1).");
DEFINE_double(large_min_element_area, 1e-3,
              "Smallest element area to split in the large suite, m^2; > 0.");
DEFINE_double(
    large_light_threshold, 2e-5,
    "Light-link oracle threshold of the large suite (fraction of emitted flux); in (0, 1).");
DEFINE_int32(large_repeat, 1,
             "Solves per configuration of the large suite (each takes seconds to minutes); "
             "1..100.");
DEFINE_int32(threads, 1, "Worker threads per solve; 1..1024.");
DEFINE_int32(repeat, 3, "Solves per configuration; the minimum time is reported; 1..100.");
DEFINE_int32(max_run_seconds, 600,
             "A configuration (all its repeats) still running after this is killed; 1..86400.");
DEFINE_string(testdata_dir, RADIOPT_TESTDATA_DIR, "radiopt's testdata folder.");
DEFINE_string(peers_dir, RADIOPT_TESTDATA_DIR "/peers",
              "Folder with splash2/room_reference_bf1.5e-4.json; missing files skip the "
              "peer comparison.");
DEFINE_string(bench_dir, RADIOPT_TESTDATA_DIR "/../bench",
              "Folder with the harness's targets.json and plots/*.gp (in an installed copy: "
              "share/radiopt/bench).");
DEFINE_bool(plots, true, "Write a PNG per scene with gnuplot when it is installed.");
DEFINE_string(optimizer_scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "Scene of the optimizer and gradient suites.");
DEFINE_string(optimizer_goals, "default,clear,private,emission_only",
              "Comma-separated goals files of the optimizer suite: a name N means "
              "TESTDATA/goals/N.json, anything with a '/' or ending in .json is a path.");
DEFINE_int32(optimizer_max_iterations, -1,
             "BFGS iterations of the optimizer suite; -1 = each goals file's "
             "solver.max_iterations; -1..100000.");
DEFINE_int32(optimizer_threads, 0,
             "Worker threads of the optimizer and gradient suites; 0 = all hardware threads "
             "(as radiopt_optimize); 0..1024.");
DEFINE_int32(optimizer_repeat, 1,
             "Runs per goals file (each from a fresh set-up); the fastest is reported; 1..20.");
DEFINE_string(gradient_goals, "default",
              "Goals file of the gradient suite (name or path, as above).");
DEFINE_string(gradient_tolerances, "1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10",
              "Comma-separated LightingModelOptions::influence_tolerance_relative values of the "
              "gradient suite, each in (0, 1).");
DEFINE_double(gradient_reference_tolerance, 1e-12,
              "The tightest influence tolerance, the gradient suite's reference; in (0, 1) and "
              "below every value of --gradient_tolerances.");
DEFINE_double(gradient_step, 1e-5,
              "Relative step of the central finite differences (CheckGradient); in (0, 0.25].");
DEFINE_int32(gradient_repeat, 3,
             "Timed gradient evaluations per tolerance and point (the minimum is reported); "
             "1..100.");

DEFINE_int64(truth_photons, 4000000,
             "Photons of the reference light tracer per scene of the truth suite; >= 1000.");
DEFINE_int64(truth_paths_per_point, 16384,
             "Reference paths per calculation point of the truth suite; >= 1000.");
DEFINE_string(truth_goals, "default,clear,private",
              "Comma-separated goals files whose optimised designs the truth suite checks (names "
              "or paths, as --optimizer_goals); empty: none.");

DEFINE_string(scaling_sizes, "1k,3k,10k,30k,100k,300k,1M",
              "Comma-separated building sizes of the scaling suite: a triangle count (1k, 2.5k, "
              "1M, 1500: the smallest building with at least that many) or "
              "STOREYSxROOMSXxROOMSZ[:WORKSTATIONS[:SEGMENTS]] (2x4x3, 1x1x1:1:4).");
DEFINE_double(scaling_threshold, 1e-4, "BF threshold of the scaling suite; in (0, 1).");
DEFINE_bool(scaling_unclustered, true,
            "Also run the unclustered algorithm (RefinementOptions::clustering = false) at each "
            "size, until one hits a limit.");
DEFINE_int32(scaling_max_run_seconds, 600,
             "A scaling run still going after this is killed and its row marked 'timed out'; "
             "1..86400.");
DEFINE_int64(scaling_max_memory_mib, 16384,
             "Address-space cap of each scaling run, MiB (a run beyond it fails its row); "
             "0 = none.");
DEFINE_int64(scaling_accuracy_max_triangles, 10000,
             "Sizes up to this many input triangles also get a reference run at "
             "--scaling_threshold / --reference_factor and an error column; 0 = none.");
DEFINE_double(scaling_cluster_source_error_factor,
              radiopt::RefinementOptions().cluster_source_error_factor,
              "Clustered runs of the scaling suite: non-flat clusters may send their mean where "
              "its error bound is within this fraction of the threshold, and receive where half "
              "the flux bound is "
              "(RefinementOptions::cluster_source_error_factor); 0 = flat clusters only; 0..1.");
DEFINE_string(write_scaling_scene, "",
              "Instead of benchmarking: write the building of this --scaling_sizes entry as "
              "--out/building.glb with --out/goals.json (one goal on room S0_R0_0's first desk, "
              "that room's luminaires free) for radiopt_optimize, then exit.");

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_bench",
    "the benchmark harness: error against time, sweeps, large scenes, optimiser and gradient "
    "suites (bench/README.md).",
    "radiopt_bench [--suite=analytic,default,splash2,large,optimizer,gradient] [--out=DIR] "
    "[suite flags]",
    {{"Suites and outputs", {"suite", "out", "plots", "testdata_dir", "peers_dir", "bench_dir"}},
     {"Accuracy suites",
      {"thresholds", "sweeps", "min_element_areas", "visibility_samples", "solver_tolerances",
       "reference_factor", "reference_visibility_samples", "reference_solver_tolerance", "repeat",
       "max_run_seconds"}},
     {"Large suite",
      {"large_floors", "large_threshold", "large_min_element_area", "large_light_threshold",
       "large_repeat"}},
     {"Optimizer suite",
      {"optimizer_scene", "optimizer_goals", "optimizer_max_iterations", "optimizer_threads",
       "optimizer_repeat"}},
     {"Gradient suite",
      {"gradient_goals", "gradient_tolerances", "gradient_reference_tolerance", "gradient_step",
       "gradient_repeat"}},
     {"Truth suite", {"truth_photons", "truth_paths_per_point", "truth_goals"}},
     {"Scaling suite",
      {"scaling_sizes", "scaling_threshold", "scaling_unclustered", "scaling_max_run_seconds",
       "scaling_max_memory_mib", "scaling_accuracy_max_triangles",
       "scaling_cluster_source_error_factor", "write_scaling_scene"}},
     {"Machine", {"threads"}}},
    {"radiopt_bench --suite=analytic,default,splash2 --out=bench/results",
     "radiopt_bench --suite=optimizer --out=bench/results/optimizer",
     "radiopt_bench --suite=scaling --out=bench/results/scaling",
     "radiopt_bench --write_scaling_scene=100k --out=out/floor_100k"}};

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage(kHelp.usage);
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_bench", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_bench: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  radiopt::BenchOptions o;
#define RADIOPT_BENCH_OPTION(name) o.name = FLAGS_##name
  RADIOPT_BENCH_OPTION(suite);
  RADIOPT_BENCH_OPTION(out);
  RADIOPT_BENCH_OPTION(thresholds);
  RADIOPT_BENCH_OPTION(sweeps);
  RADIOPT_BENCH_OPTION(min_element_areas);
  RADIOPT_BENCH_OPTION(visibility_samples);
  RADIOPT_BENCH_OPTION(solver_tolerances);
  RADIOPT_BENCH_OPTION(reference_factor);
  RADIOPT_BENCH_OPTION(reference_visibility_samples);
  RADIOPT_BENCH_OPTION(reference_solver_tolerance);
  RADIOPT_BENCH_OPTION(large_floors);
  RADIOPT_BENCH_OPTION(large_threshold);
  RADIOPT_BENCH_OPTION(large_min_element_area);
  RADIOPT_BENCH_OPTION(large_light_threshold);
  RADIOPT_BENCH_OPTION(large_repeat);
  RADIOPT_BENCH_OPTION(threads);
  RADIOPT_BENCH_OPTION(repeat);
  RADIOPT_BENCH_OPTION(max_run_seconds);
  RADIOPT_BENCH_OPTION(testdata_dir);
  RADIOPT_BENCH_OPTION(peers_dir);
  RADIOPT_BENCH_OPTION(bench_dir);
  RADIOPT_BENCH_OPTION(plots);
  RADIOPT_BENCH_OPTION(optimizer_scene);
  RADIOPT_BENCH_OPTION(optimizer_goals);
  RADIOPT_BENCH_OPTION(optimizer_max_iterations);
  RADIOPT_BENCH_OPTION(optimizer_threads);
  RADIOPT_BENCH_OPTION(optimizer_repeat);
  RADIOPT_BENCH_OPTION(gradient_goals);
  RADIOPT_BENCH_OPTION(gradient_tolerances);
  RADIOPT_BENCH_OPTION(gradient_reference_tolerance);
  RADIOPT_BENCH_OPTION(gradient_step);
  RADIOPT_BENCH_OPTION(gradient_repeat);
  RADIOPT_BENCH_OPTION(truth_photons);
  RADIOPT_BENCH_OPTION(truth_paths_per_point);
  RADIOPT_BENCH_OPTION(truth_goals);
  RADIOPT_BENCH_OPTION(scaling_sizes);
  RADIOPT_BENCH_OPTION(scaling_threshold);
  RADIOPT_BENCH_OPTION(scaling_unclustered);
  RADIOPT_BENCH_OPTION(scaling_max_run_seconds);
  RADIOPT_BENCH_OPTION(scaling_max_memory_mib);
  RADIOPT_BENCH_OPTION(scaling_accuracy_max_triangles);
  RADIOPT_BENCH_OPTION(scaling_cluster_source_error_factor);
#undef RADIOPT_BENCH_OPTION
  if (!FLAGS_write_scaling_scene.empty()) {
    const radiopt::StatusOr<radiopt::ScalingSize> size =
        radiopt::ParseScalingSize(FLAGS_write_scaling_scene);
    if (!size.ok()) {
      std::cerr << "radiopt_bench: --write_scaling_scene: " << size.status().message() << "\n";
      return 2;
    }
    if (FLAGS_out.empty()) {
      std::cerr << "radiopt_bench: --out must name a folder\n";
      return 2;
    }
    const radiopt::Status written =
        radiopt::WriteScalingScene(FLAGS_write_scaling_scene, FLAGS_out, std::cout);
    if (!written.ok()) {
      std::cerr << "radiopt_bench: " << written.message() << "\n";
      return 1;
    }
    return 0;
  }
  radiopt::StatusOr<radiopt::BenchPlan> plan = radiopt::MakeBenchPlan(o);
  if (!plan.ok()) {
    std::cerr << "radiopt_bench: " << plan.status().message() << "\n";
    return 2;
  }
  const radiopt::Status done = radiopt::RunBench(*plan, std::cout);
  if (!done.ok()) {
    std::cerr << "radiopt_bench: " << done.message() << "\n";
    return 1;
  }
  return 0;
}
