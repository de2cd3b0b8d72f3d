#include "radiopt/bench/bench.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/bench/child_process.h"
#include "radiopt/bench/internal/bench_util.h"

namespace radiopt {

using nlohmann::json;

std::vector<std::unique_ptr<Suite>> MakeSuites(const BenchPlan& plan) {
  std::vector<std::unique_ptr<Suite>> suites;
  if (plan.Wants("analytic") || plan.Wants("default") || plan.Wants("splash2") ||
      plan.Wants("large"))
    suites.push_back(bench_internal::MakeAccuracySuite());
  if (plan.Wants("optimizer")) suites.push_back(bench_internal::MakeOptimizerSuite());
  if (plan.Wants("gradient")) suites.push_back(bench_internal::MakeGradientSuite());
  if (plan.Wants("truth")) suites.push_back(bench_internal::MakeTruthSuite());
  if (plan.Wants("scaling")) suites.push_back(bench_internal::MakeScalingSuite());
  return suites;
}

namespace {

// bench.json's "flags": the options as given (lists as parsed where the
// plan sorted them).
json FlagsJson(const BenchPlan& plan) {
  const BenchOptions& o = plan.options;
  return {{"suite", o.suite},
          {"thresholds", plan.thresholds},
          {"reference_factor", o.reference_factor},
          {"large_floors", o.large_floors},
          {"large_threshold", o.large_threshold},
          {"large_min_element_area", o.large_min_element_area},
          {"large_light_threshold", o.large_light_threshold},
          {"threads", o.threads},
          {"repeat", o.repeat},
          {"large_repeat", o.large_repeat},
          {"sweeps", o.sweeps},
          {"min_element_areas", o.min_element_areas},
          {"visibility_samples", o.visibility_samples},
          {"solver_tolerances", o.solver_tolerances},
          {"reference_visibility_samples", o.reference_visibility_samples},
          {"reference_solver_tolerance", o.reference_solver_tolerance},
          {"optimizer_scene", o.optimizer_scene},
          {"optimizer_goals", o.optimizer_goals},
          {"optimizer_max_iterations", o.optimizer_max_iterations},
          {"optimizer_threads", plan.optimizer_threads},
          {"optimizer_repeat", o.optimizer_repeat},
          {"gradient_goals", o.gradient_goals},
          {"gradient_tolerances", plan.gradient_tolerances},
          {"gradient_reference_tolerance", o.gradient_reference_tolerance},
          {"gradient_step", o.gradient_step},
          {"gradient_repeat", o.gradient_repeat},
          {"truth_photons", o.truth_photons},
          {"truth_paths_per_point", o.truth_paths_per_point},
          {"truth_goals", o.truth_goals},
          {"scaling_sizes", o.scaling_sizes},
          {"scaling_threshold", o.scaling_threshold},
          {"scaling_unclustered", o.scaling_unclustered},
          {"scaling_max_run_seconds", o.scaling_max_run_seconds},
          {"scaling_max_memory_mib", o.scaling_max_memory_mib},
          {"scaling_accuracy_max_triangles", o.scaling_accuracy_max_triangles},
          {"scaling_cluster_source_error_factor", o.scaling_cluster_source_error_factor}};
}

}  // namespace

Status RunBench(const BenchPlan& plan, std::ostream& log) {
  BenchContext context;
  context.plan = &plan;
  context.log = &log;
  RADIOPT_ASSIGN_OR_RETURN(context.targets,
                           ReadTargetsFile(plan.options.bench_dir + "/targets.json"));
  std::vector<std::unique_ptr<Suite>> suites = MakeSuites(plan);
  // Every input first, so that a bad file stops the harness before anything runs.
  for (const std::unique_ptr<Suite>& suite : suites) RADIOPT_RETURN_IF_ERROR(suite->Load(context));
  RADIOPT_RETURN_IF_ERROR(MakeDirectories(plan.options.out));
  context.have_gnuplot =
      plan.options.plots && std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  if (plan.options.plots && !context.have_gnuplot) log << "gnuplot not found: no plots\n";

  const double start_load = LoadAverage1();
  const auto start = std::chrono::steady_clock::now();
  const bool accuracy = !suites.empty() && suites.front()->name() == "accuracy";
  log << "load " << FormatNumber(start_load, 2) << " on " << sysconf(_SC_NPROCESSORS_ONLN)
      << " cores";
  if (accuracy)
    log << "; accuracy suites: threads " << plan.options.threads << ", repeat "
        << plan.options.repeat;
  log << "\n";
  json doc = {{"tool", "radiopt_bench"},
              {"flags", FlagsJson(plan)},
              {"error_definition",
               "relative L1 of area-weighted means: sum_s A_s |x_s - x_ref,s| / sum_s A_s "
               "|x_ref,s|"},
              {"scenes", json::array()},
              {"runs", json::array()}};
  for (const std::unique_ptr<Suite>& suite : suites)
    RADIOPT_RETURN_IF_ERROR(suite->Run(context, &doc));
  const double elapsed_s = bench_internal::SecondsSince(start);
  doc["machine"] = {{"cores_online", sysconf(_SC_NPROCESSORS_ONLN)},
                    {"load_1min_start", start_load},
                    {"load_1min_end", LoadAverage1()}};
  doc["elapsed_s"] = elapsed_s;
  RADIOPT_RETURN_IF_ERROR(
      WriteFileAtomically(plan.options.out + "/bench.json", doc.dump(1) + "\n"));
  log << "wrote " << plan.options.out << "/bench.json"
      << (doc["runs"].empty() ? "" : " and bench.csv") << " (" << FormatNumber(elapsed_s, 3)
      << " s)\n";
  return OkStatus();
}

}  // namespace radiopt
