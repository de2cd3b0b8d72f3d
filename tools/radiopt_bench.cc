// radiopt_bench: the scene-level benchmark harness.
//
// Accuracy suites (analytic, default, splash2, large): for each scene and
// each setting of a sweep it runs SolveRadiosity and records time per
// phase, hierarchy size, peak memory and the error against a reference.
// Four settings are swept, one at a time with the others at their defaults:
//   bf_threshold        RefinementOptions::bf_threshold_relative
//   min_element_area    RefinementOptions::min_element_area_m2
//   visibility_samples  RefinementOptions::visibility.samples
//   solver_tolerance    RadiosityOptions::tolerance_relative
// (the large suite sweeps only its one BF threshold).
//
// Optimiser suites:
//   optimizer  for each goals file (testdata/goals/NAME.json) on the default
//              scene: BuildDesignProblem + Optimize, with the objective, each
//              term and the worst goal violation per iteration, set-up and
//              optimisation time, solve counters, and whether the speed
//              targets hold (mixed >= 8 variables < 10 s, emission-only < 1 s);
//   gradient   the gradient of the default goals at the initial point and a
//              second point for influence tolerances 1e-2 .. 1e-10, against
//              the tightest tolerance (1e-12) and against central finite
//              differences (objective/gradient_check.h), with the time of a
//              gradient evaluation.
//
// Writes OUT/bench.json, OUT/bench.csv (one row per accuracy run) and, when
// gnuplot is installed, PNGs: OUT/<scene>.png (error against total time over
// the BF sweep), OUT/<scene>_settings.png (one panel per swept setting),
// OUT/optimizer_objective_{time,iteration}.png with OUT/optimizer_<goals>.csv
// (the curves), OUT/gradient_error.png with OUT/gradient.csv. See
// bench/README.md.
//
//   radiopt_bench                                   # every suite
//   radiopt_bench --suite=splash2 --repeat=1 --out=/tmp/bench
//   radiopt_bench --suite=optimizer --out=bench/results/optimizer
//
// Each configuration (and each optimisation, and the gradient study) runs
// in a forked child process, so its peak resident memory (VmHWM, reset at
// the child's start) belongs to that run alone and a crash or a timeout
// fails one row, not the harness.
//
// References (the "error" column; every error is a relative L1 norm of
// area-weighted means, Σ A |x − x_ref| / Σ A |x_ref|), named in each row:
//   analytic  the closed forms in testdata/manifest.json "analytic" blocks;
//   default, splash2
//             "self-converged": radiopt's own answer with the swept setting
//             made finer than any in the sweep (BF threshold and element
//             area / --reference_factor, --reference_visibility_samples,
//             --reference_solver_tolerance), the other settings as the row;
//             per-surface mean radiosity Y;
//   splash2   also the peer's answer (SPLASH-2 radiosity, BF 1.5e-4) per
//             polygon, RGB channels summed as in the peer README's error
//             column (and Y, for reference);
//   large     none (a finer reference would take longer than the run).
//
// Exit codes: 0 done (also when some runs failed: their rows say so);
// 1 a scene, goals file or output file could not be read or written;
// 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/first_order_function.h>

#include "radiopt/base/file_util.h"
#include "radiopt/base/parallel.h"
#include "radiopt/base/types.h"
#include "radiopt/objective/gradient_check.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/procedural_scene.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(suite, "analytic,default,splash2,large,optimizer,gradient",
              "Comma-separated suites: analytic, default, splash2, large, optimizer, gradient.");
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
DEFINE_double(large_light_threshold, 2e-5,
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
DEFINE_string(gradient_goals, "default", "Goals file of the gradient suite (name or path, as above).");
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

namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------
// Flags.

struct Config {
  std::vector<std::string> suites;
  std::vector<double> thresholds;
  struct Floor {
    int rooms_x, rooms_z, subdivision;
  };
  std::vector<Floor> floors;
  radiopt::RadiosityOptions options;
  // Swept settings (kSweepParameters names), each with its values, coarsest
  // first, and the value of its self-converged reference.
  struct Sweep {
    std::string parameter;
    std::vector<double> values;
    double reference_value;
  };
  std::vector<Sweep> sweeps;
  std::vector<std::string> optimizer_goals;  // Paths.
  std::string gradient_goals;                // Path.
  std::vector<double> gradient_tolerances;   // Loosest first.
};

const char* const kSweepParameters[] = {"bf_threshold", "min_element_area", "visibility_samples",
                                        "solver_tolerance"};

// Writes one swept setting into `options`.
void ApplySetting(const std::string& parameter, double value, radiopt::RadiosityOptions* options) {
  if (parameter == "bf_threshold") {
    options->refinement.bf_threshold_relative = value;
  } else if (parameter == "min_element_area") {
    options->refinement.min_element_area_m2 = value;
  } else if (parameter == "visibility_samples") {
    options->refinement.visibility.samples = static_cast<int>(value);
  } else if (parameter == "solver_tolerance") {
    options->tolerance_relative = value;
  } else {
    LOG(FATAL) << "unknown sweep parameter " << parameter;  // ValidateFlags admits only these.
  }
}

// "bf 1e-04", "area 3e-03", "vis 16", "tol 1e-05": the setting column.
std::string SettingLabel(const std::string& parameter, double value) {
  char buffer[64];
  if (parameter == "visibility_samples") {
    std::snprintf(buffer, sizeof buffer, "vis %d", static_cast<int>(value));
  } else {
    const char* prefix = parameter == "bf_threshold"       ? "bf"
                         : parameter == "min_element_area" ? "area"
                                                           : "tol";
    std::snprintf(buffer, sizeof buffer, "%s %.0e", prefix, value);
  }
  return buffer;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) {
    if (!item.empty()) parts.push_back(item);
  }
  return parts;
}

bool ParseDouble(const std::string& s, double* value) {
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(s.c_str(), &end);
  return errno == 0 && end != s.c_str() && *end == '\0' && std::isfinite(*value);
}

std::string Format(double value, int precision = 3) {
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

// Seconds with millisecond resolution, so columns line up.
std::string Seconds(double value) {
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value;
  return out.str();
}

std::string Percent(double fraction) {
  if (std::isnan(fraction)) return "-";
  std::ostringstream out;
  out << std::setprecision(3) << 100.0 * fraction << "%";
  return out.str();
}

// A value that could not be computed is NaN in the results (null in JSON).
double ValueOrNan(const radiopt::StatusOr<double>& value) { return value.ok() ? *value : std::nan(""); }

double Number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                               : std::numeric_limits<double>::quiet_NaN();
}

bool ValidateFlags(Config* config, std::string* error) {
  auto fail = [&](const std::string& message) {
    *error = message;
    return false;
  };
  static const std::vector<std::string> kSuites = {"analytic", "default",   "splash2",
                                                   "large",    "optimizer", "gradient"};
  config->suites = Split(FLAGS_suite, ',');
  if (config->suites.empty()) return fail("--suite must list at least one suite");
  for (const std::string& s : config->suites) {
    if (std::find(kSuites.begin(), kSuites.end(), s) == kSuites.end())
      return fail("--suite: unknown suite '" + s +
                  "'; use analytic, default, splash2, large, optimizer, gradient");
  }
  if (FLAGS_out.empty()) return fail("--out must name a folder");
  for (const std::string& t : Split(FLAGS_thresholds, ',')) {
    double value = 0.0;
    if (!ParseDouble(t, &value) || !(value > 0 && value < 1))
      return fail("--thresholds: '" + t + "' must be a number in (0, 1)");
    config->thresholds.push_back(value);
  }
  if (config->thresholds.empty()) return fail("--thresholds must list at least one threshold");
  std::sort(config->thresholds.rbegin(), config->thresholds.rend());
  if (!(FLAGS_reference_factor > 1) || !std::isfinite(FLAGS_reference_factor))
    return fail("--reference_factor=" + std::to_string(FLAGS_reference_factor) + " must be > 1");
  if (!(FLAGS_large_min_element_area > 0))
    return fail("--large_min_element_area=" + std::to_string(FLAGS_large_min_element_area) +
                " must be > 0");
  if (!(FLAGS_large_light_threshold > 0 && FLAGS_large_light_threshold < 1))
    return fail("--large_light_threshold=" + std::to_string(FLAGS_large_light_threshold) +
                " must be in (0, 1)");
  if (!(FLAGS_large_threshold > 0 && FLAGS_large_threshold < 1))
    return fail("--large_threshold=" + std::to_string(FLAGS_large_threshold) +
                " must be in (0, 1)");
  for (const std::string& f : Split(FLAGS_large_floors, ',')) {
    Config::Floor floor{};
    char tail = 0;
    if (std::sscanf(f.c_str(), "%dx%d:%d%c", &floor.rooms_x, &floor.rooms_z, &floor.subdivision,
                    &tail) != 3)
      return fail("--large_floors: '" + f + "' must read ROOMSXxROOMSZ:SUBDIVISION, e.g. 4x3:1");
    radiopt::ProceduralFloorOptions o;
    o.rooms_x = floor.rooms_x;
    o.rooms_z = floor.rooms_z;
    o.subdivision = floor.subdivision;
    radiopt::Status valid = o.Validate();
    if (!valid.ok()) return fail("--large_floors: '" + f + "': " + valid.message());
    config->floors.push_back(floor);
  }
  if (FLAGS_threads < 1 || FLAGS_threads > 1024)
    return fail("--threads=" + std::to_string(FLAGS_threads) + " must be in 1..1024");
  if (FLAGS_repeat < 1 || FLAGS_repeat > 100)
    return fail("--repeat=" + std::to_string(FLAGS_repeat) + " must be in 1..100");
  if (FLAGS_large_repeat < 1 || FLAGS_large_repeat > 100)
    return fail("--large_repeat=" + std::to_string(FLAGS_large_repeat) + " must be in 1..100");
  if (FLAGS_max_run_seconds < 1 || FLAGS_max_run_seconds > 86400)
    return fail("--max_run_seconds=" + std::to_string(FLAGS_max_run_seconds) +
                " must be in 1..86400");
  config->options.threads = FLAGS_threads;

  // Number lists: every entry must parse and lie in its range.
  auto parse_list = [&](const char* flag, const std::string& text, const char* rule,
                        const std::function<bool(double)>& in_range,
                        std::vector<double>* values) {
    values->clear();
    for (const std::string& item : Split(text, ',')) {
      double value = 0.0;
      if (!ParseDouble(item, &value) || !in_range(value)) {
        *error = std::string("--") + flag + ": '" + item + "' must be " + rule;
        return false;
      }
      values->push_back(value);
    }
    if (values->empty()) {
      *error = std::string("--") + flag + " must list at least one value";
      return false;
    }
    return true;
  };
  const auto is_integer = [](double v) { return v == std::floor(v); };
  std::vector<double> areas, samples, tolerances;
  if (!parse_list("min_element_areas", FLAGS_min_element_areas, "a number > 0",
                  [](double v) { return v > 0; }, &areas) ||
      !parse_list("visibility_samples", FLAGS_visibility_samples, "an integer in 1..4096",
                  [&](double v) { return is_integer(v) && v >= 1 && v <= 4096; }, &samples) ||
      !parse_list("solver_tolerances", FLAGS_solver_tolerances, "a number in (0, 1)",
                  [](double v) { return v > 0 && v < 1; }, &tolerances) ||
      !parse_list("gradient_tolerances", FLAGS_gradient_tolerances, "a number in (0, 1)",
                  [](double v) { return v > 0 && v < 1; }, &config->gradient_tolerances)) {
    return false;
  }
  // Coarsest first: larger areas and tolerances, fewer samples.
  std::sort(areas.rbegin(), areas.rend());
  std::sort(samples.begin(), samples.end());
  std::sort(tolerances.rbegin(), tolerances.rend());
  std::sort(config->gradient_tolerances.rbegin(), config->gradient_tolerances.rend());
  if (FLAGS_reference_visibility_samples < 1 || FLAGS_reference_visibility_samples > 65536 ||
      FLAGS_reference_visibility_samples <= samples.back())
    return fail("--reference_visibility_samples=" +
                std::to_string(FLAGS_reference_visibility_samples) +
                " must be in 1..65536 and more than every --visibility_samples value");
  if (!(FLAGS_reference_solver_tolerance > 0 && FLAGS_reference_solver_tolerance < 1) ||
      !(FLAGS_reference_solver_tolerance < tolerances.back()))
    return fail("--reference_solver_tolerance=" + Format(FLAGS_reference_solver_tolerance) +
                " must be in (0, 1) and below every --solver_tolerances value");
  if (!(FLAGS_gradient_reference_tolerance > 0 && FLAGS_gradient_reference_tolerance < 1) ||
      !(FLAGS_gradient_reference_tolerance < config->gradient_tolerances.back()))
    return fail("--gradient_reference_tolerance=" + Format(FLAGS_gradient_reference_tolerance) +
                " must be in (0, 1) and below every --gradient_tolerances value");
  if (!(FLAGS_gradient_step > 0 && FLAGS_gradient_step <= 0.25))
    return fail("--gradient_step=" + Format(FLAGS_gradient_step) + " must be in (0, 0.25]");
  if (FLAGS_gradient_repeat < 1 || FLAGS_gradient_repeat > 100)
    return fail("--gradient_repeat=" + std::to_string(FLAGS_gradient_repeat) +
                " must be in 1..100");
  for (const std::string& p : Split(FLAGS_sweeps, ',')) {
    if (std::find(std::begin(kSweepParameters), std::end(kSweepParameters), p) ==
        std::end(kSweepParameters))
      return fail("--sweeps: unknown setting '" + p +
                  "'; use bf_threshold, min_element_area, visibility_samples, solver_tolerance");
    if (p == "bf_threshold") {
      config->sweeps.push_back(
          {p, config->thresholds, config->thresholds.back() / FLAGS_reference_factor});
    } else if (p == "min_element_area") {
      config->sweeps.push_back({p, areas, areas.back() / FLAGS_reference_factor});
    } else if (p == "visibility_samples") {
      config->sweeps.push_back(
          {p, samples, static_cast<double>(FLAGS_reference_visibility_samples)});
    } else {
      config->sweeps.push_back({p, tolerances, FLAGS_reference_solver_tolerance});
    }
  }
  if (config->sweeps.empty()) return fail("--sweeps must list at least one setting");

  if (FLAGS_optimizer_scene.empty()) return fail("--optimizer_scene must name a file");
  auto goals_path = [](const std::string& name) {
    const bool path = name.find('/') != std::string::npos ||
                      (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0);
    return path ? name : FLAGS_testdata_dir + "/goals/" + name + ".json";
  };
  for (const std::string& g : Split(FLAGS_optimizer_goals, ','))
    config->optimizer_goals.push_back(goals_path(g));
  if (config->optimizer_goals.empty())
    return fail("--optimizer_goals must list at least one goals file");
  if (FLAGS_gradient_goals.empty()) return fail("--gradient_goals must name a goals file");
  config->gradient_goals = goals_path(FLAGS_gradient_goals);
  if (FLAGS_optimizer_max_iterations < -1 || FLAGS_optimizer_max_iterations > 100000)
    return fail("--optimizer_max_iterations=" + std::to_string(FLAGS_optimizer_max_iterations) +
                " must be -1 or in 0..100000");
  if (FLAGS_optimizer_threads < 0 || FLAGS_optimizer_threads > 1024)
    return fail("--optimizer_threads=" + std::to_string(FLAGS_optimizer_threads) +
                " must be in 0..1024");
  if (FLAGS_optimizer_repeat < 1 || FLAGS_optimizer_repeat > 20)
    return fail("--optimizer_repeat=" + std::to_string(FLAGS_optimizer_repeat) +
                " must be in 1..20");
  return true;
}

// ---------------------------------------------------------------------------
// Machine state.

// Peak and current resident set from /proc/self/status, in MiB (-1 if absent).
double ProcStatusMiB(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::atof(line.c_str() + key.size() + 1) / 1024.0;
  }
  return -1.0;
}

double LoadAverage1() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

// ---------------------------------------------------------------------------
// One configuration in a child process.

struct SurfaceResult {
  std::string name;
  double area_m2 = 0.0;
  double radiosity_rgb[3] = {0, 0, 0};  // Area-weighted mean, lm/m² per channel.
  double radiosity_y = 0.0;
  double illuminance_y = 0.0;  // Area-weighted mean, lux.
};

// Solves `repeat` times and returns the fastest run's numbers as JSON. Runs
// in the child: its VmHWM was reset when it started.
json SolveAndMeasure(const radiopt::Scene& scene, const radiopt::RadiosityOptions& options,
                     int repeat) {
  json result;
  radiopt::RadiositySummary best;
  best.total_time_s = std::numeric_limits<double>::infinity();
  double best_wall_s = std::numeric_limits<double>::infinity();
  std::optional<radiopt::RadiositySolution> kept;
  for (int r = 0; r < repeat; ++r) {
    kept.reset();  // Free the last hierarchy first, so the peak is one solve's.
    radiopt::RadiositySummary summary;
    const auto start = std::chrono::steady_clock::now();
    radiopt::StatusOr<radiopt::RadiositySolution> solution =
        radiopt::SolveRadiosity(scene, options, &summary);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!solution.ok()) {
      result["ok"] = false;
      result["message"] = solution.status().message();
      return result;
    }
    if (summary.total_time_s < best.total_time_s) best = summary;
    best_wall_s = std::min(best_wall_s, wall_s);
    kept.emplace(std::move(solution).value());
  }
  result["ok"] = true;
  result["outcome"] = radiopt::ToString(best.outcome);
  result["channels"] = best.channels;
  result["refinement_passes"] = best.refinement_passes;
  result["elements"] = best.elements;
  result["leaves"] = best.leaves;
  result["links"] = best.links;
  result["light_links"] = best.light_links;
  result["visibility_tests"] = best.visibility_tests;
  result["solver_iterations"] = best.solver_iterations;
  result["sweeps"] = best.sweeps;
  result["relative_residual"] = best.relative_residual;
  result["rows_normalized"] = best.rows_normalized;
  result["setup_s"] = best.setup_time_s;
  result["lights_s"] = best.light_time_s;
  result["refine_s"] = best.refine_time_s;
  result["solve_s"] = best.solve_time_s;
  result["total_s"] = best.total_time_s;
  result["wall_s"] = best_wall_s;

  // Per-surface RGB means from the leaves: SurfaceStatistics has Y only, and
  // the peer comparison needs every channel.
  const radiopt::RadiositySolution& solution = *kept;
  const std::vector<radiopt::SurfaceStatistics> stats = radiopt::ComputeSurfaceStatistics(solution);
  std::vector<SurfaceResult> surfaces(scene.surfaces.size());
  const std::vector<int>& leaves = solution.transport().leaves();
  for (size_t slot = 0; slot < leaves.size(); ++slot) {
    const radiopt::Element& e = solution.forest()[leaves[slot]];
    SurfaceResult& s = surfaces[e.surface];
    s.area_m2 += e.area_m2;
    for (int c = 0; c < 3; ++c)
      s.radiosity_rgb[c] += e.area_m2 * solution.leaf_radiosity()(slot, c);
  }
  json per_surface = json::array();
  for (size_t i = 0; i < surfaces.size(); ++i) {
    SurfaceResult& s = surfaces[i];
    for (int c = 0; c < 3; ++c) s.radiosity_rgb[c] /= std::max(s.area_m2, 1e-300);
    per_surface.push_back(
        {{"name", scene.surfaces[i].name},
         {"area_m2", s.area_m2},
         {"radiosity_rgb", {s.radiosity_rgb[0], s.radiosity_rgb[1], s.radiosity_rgb[2]}},
         {"radiosity_y", stats[i].mean_radiosity_lm_per_m2},
         {"illuminance_y", stats[i].mean_illuminance_lux}});
  }
  result["surfaces"] = std::move(per_surface);
  return result;
}

// Runs `work` in a forked child and returns the JSON object it made, with
// "peak_rss_mib" added; {"ok": false, "message": ...} when the child failed.
json RunInChild(const std::function<json()>& work, int max_seconds) {
  std::cout.flush();
  std::cerr.flush();
  int fds[2];
  if (pipe(fds) != 0) return {{"ok", false}, {"message", "pipe() failed"}};
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return {{"ok", false}, {"message", "fork() failed"}};
  }
  if (pid == 0) {
    close(fds[0]);
    alarm(static_cast<unsigned>(max_seconds));
    // "5" resets VmHWM to the current RSS (Linux >= 4.0), so the peak is this
    // run's, on top of the scene the parent had already loaded.
    bool reset = false;
    {
      std::ofstream clear("/proc/self/clear_refs");
      clear << "5";
      clear.flush();
      reset = clear.good();
    }
    const double baseline_mib = ProcStatusMiB("VmRSS");
    json result = work();
    result["peak_rss_mib"] = ProcStatusMiB("VmHWM");
    result["baseline_rss_mib"] = baseline_mib;
    result["peak_rss_is_per_run"] = reset;
    const std::string text = result.dump();
    size_t written = 0;
    while (written < text.size()) {
      const ssize_t n = write(fds[1], text.data() + written, text.size() - written);
      if (n <= 0) break;
      written += static_cast<size_t>(n);
    }
    close(fds[1]);
    _exit(written == text.size() ? 0 : 3);
  }
  close(fds[1]);
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      text.append(buffer, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return {{"ok", false},
            {"message", sig == SIGALRM
                            ? "timed out after --max_run_seconds=" + std::to_string(max_seconds)
                            : "child killed by signal " + std::to_string(sig)}};
  }
  json result = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (result.is_discarded() || !result.is_object()) {
    return {{"ok", false},
            {"message",
             "child exited with status " + std::to_string(WEXITSTATUS(status)) + " and no result"}};
  }
  return result;
}

// ---------------------------------------------------------------------------
// Errors against references. Every error is Σ w |x − x_ref| / Σ w |x_ref|.

struct ErrorTerm {
  double weight, value, reference;
};

double RelativeL1(const std::vector<ErrorTerm>& terms) {
  double num = 0.0, den = 0.0;
  for (const ErrorTerm& t : terms) {
    num += t.weight * std::abs(t.value - t.reference);
    den += t.weight * std::abs(t.reference);
  }
  return den > 0.0 ? num / den : std::numeric_limits<double>::quiet_NaN();
}

// A reference that turns a run's per-surface results into one error.
struct Reference {
  std::string kind;  // "analytic: ...", "self-converged at 3e-6", ...
  std::function<double(const json& run)> error;
};

double SurfaceValue(const json& run, const std::string& name, const char* key) {
  for (const json& s : run["surfaces"]) {
    if (s["name"] == name) return s[key].get<double>();
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// Self-converged: per-surface mean radiosity Y, area-weighted. `setting`
// names the reference's finer setting, e.g. "BF 1e-05".
Reference SelfReference(const json& reference_run, const std::string& setting) {
  std::ostringstream kind;
  kind << "self-converged (radiosity Y per surface, " << setting << ")";
  std::map<std::string, double> ref;
  for (const json& s : reference_run["surfaces"]) ref[s["name"]] = s["radiosity_y"].get<double>();
  return {
      kind.str(), [ref](const json& run) {
        std::vector<ErrorTerm> terms;
        for (const json& s : run["surfaces"]) {
          auto it = ref.find(s["name"].get<std::string>());
          if (it == ref.end()) continue;
          terms.push_back({s["area_m2"].get<double>(), s["radiosity_y"].get<double>(), it->second});
        }
        return RelativeL1(terms);
      }};
}

// The closed forms of testdata/manifest.json, by scene file.
std::optional<Reference> AnalyticReference(const std::string& file, const json& analytic) {
  auto number = [&](const char* key) { return analytic.value(key, std::nan("")); };
  if (file == "analytic/furnace_box.gltf") {
    const double b = number("radiosity_lm_per_m2");
    return Reference{
        "analytic: radiosity " + std::to_string(b) + " lm/m2 on every surface (Y)",
        [b](const json& run) {
          std::vector<ErrorTerm> terms;
          for (const json& s : run["surfaces"])
            terms.push_back({s["area_m2"].get<double>(), s["radiosity_y"].get<double>(), b});
          return RelativeL1(terms);
        }};
  }
  if (file == "analytic/lamp_box.gltf") {
    const double h = number("area_weighted_mean_illuminance_lux");
    return Reference{"analytic: area-weighted mean illuminance " + std::to_string(h) + " lx",
                     [h](const json& run) {
                       double area = 0.0, sum = 0.0;
                       for (const json& s : run["surfaces"]) {
                         area += s["area_m2"].get<double>();
                         sum += s["area_m2"].get<double>() * s["illuminance_y"].get<double>();
                       }
                       return RelativeL1({{1.0, sum / area, h}});
                     }};
  }
  if (file == "analytic/parallel_squares.gltf" || file == "analytic/perpendicular_squares.gltf") {
    const double h = number("receiver_mean_illuminance_lux");
    return Reference{
        "analytic: Receiver mean illuminance " + std::to_string(h) + " lx", [h](const json& run) {
          return RelativeL1({{1.0, SurfaceValue(run, "Receiver", "illuminance_y"), h}});
        }};
  }
  if (file == "analytic/spot_over_floor.glb" || file == "analytic/point_over_floor.gltf") {
    // Floor flux = mean illuminance × area; the spot's closed form is an
    // interval [min, max], the error its distance from it.
    double lo = number("floor_flux_lm"), hi = lo;
    if (std::isnan(lo)) {
      lo = number("floor_flux_lm_min");
      hi = number("floor_flux_lm_max");
    }
    std::ostringstream kind;
    kind << std::setprecision(9) << "analytic: Floor received flux " << lo;
    if (hi != lo) kind << ".." << hi;
    kind << " lm";
    return Reference{kind.str(), [lo, hi](const json& run) {
                       const double flux = SurfaceValue(run, "Floor", "illuminance_y") *
                                           SurfaceValue(run, "Floor", "area_m2");
                       return std::abs(flux - std::clamp(flux, lo, hi)) / hi;
                     }};
  }
  return std::nullopt;
}

// The peer's per-polygon answer for the SPLASH-2 room.
struct PeerReference {
  struct Polygon {
    double area;
    double rgb[3];
  };
  std::map<std::string, Polygon> polygons;
  std::string source;
  json table;  // The README's speed/accuracy table, parsed.
};

std::optional<PeerReference> ReadPeerReference(const std::string& dir, std::string* message) {
  const std::string path = dir + "/splash2/room_reference_bf1.5e-4.json";
  radiopt::StatusOr<std::string> text = radiopt::ReadFileToString(path);
  if (!text.ok()) {
    *message = "peer comparison skipped: " + text.status().message();
    return std::nullopt;
  }
  json doc = json::parse(*text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("per_polygon") || !doc["per_polygon"].is_array()) {
    *message = "peer comparison skipped: " + path + " has no per_polygon array";
    return std::nullopt;
  }
  PeerReference peer;
  peer.source = path;
  for (const json& p : doc["per_polygon"]) {
    if (!p.contains("name") || !p.contains("area") || !p.contains("mean_B") ||
        p["mean_B"].size() != 3) {
      *message = "peer comparison skipped: " + path +
                 ": a per_polygon entry lacks name, area or mean_B[3]";
      return std::nullopt;
    }
    PeerReference::Polygon polygon;
    polygon.area = p["area"].get<double>();
    for (int c = 0; c < 3; ++c) polygon.rgb[c] = p["mean_B"][c].get<double>();
    peer.polygons[p["name"].get<std::string>()] = polygon;
  }
  // The README table: "| 0.015 (default) | 0.61 | 12 925 | 169 k | 4.4 % | ... |".
  radiopt::StatusOr<std::string> readme = radiopt::ReadFileToString(dir + "/splash2/README.md");
  peer.table = json::array();
  if (readme.ok()) {
    std::stringstream in(*readme);
    std::string line;
    while (std::getline(in, line)) {
      std::vector<std::string> cells = Split(line, '|');
      if (cells.size() < 5) continue;
      for (std::string& cell : cells) {
        cell.erase(0, cell.find_first_not_of(' '));
        cell.erase(cell.find_last_not_of(' ') + 1);
      }
      double eps = 0.0;
      const std::string first = cells[0].substr(0, cells[0].find(' '));
      if (!ParseDouble(first, &eps)) continue;
      peer.table.push_back({{"bf_epsilon", eps},
                            {"time_s", cells[1]},
                            {"leaves", cells[2]},
                            {"links", cells[3]},
                            {"error_vs_reference", cells[4]}});
    }
  }
  *message = "peer reference: " + path + " (" + std::to_string(peer.polygons.size()) + " polygons)";
  return peer;
}

// Area-weighted relative L1 over the polygons the peer reports; `channel`
// 0..2, or 3 for the three summed (the peer README's definition), or 4 for Y.
double PeerError(const PeerReference& peer, const json& run, int channel) {
  static const double kY[3] = {0.2126, 0.7152, 0.0722};
  std::vector<ErrorTerm> terms;
  for (const json& s : run["surfaces"]) {
    auto it = peer.polygons.find(s["name"].get<std::string>());
    if (it == peer.polygons.end()) continue;
    const PeerReference::Polygon& p = it->second;
    double ours[3];
    for (int c = 0; c < 3; ++c) ours[c] = s["radiosity_rgb"][c].get<double>();
    if (channel < 3) {
      terms.push_back({p.area, ours[channel], p.rgb[channel]});
    } else if (channel == 3) {
      for (int c = 0; c < 3; ++c) terms.push_back({p.area, ours[c], p.rgb[c]});
    } else {
      double y = 0.0, y_ref = 0.0;
      for (int c = 0; c < 3; ++c) {
        y += kY[c] * ours[c];
        y_ref += kY[c] * p.rgb[c];
      }
      terms.push_back({p.area, y, y_ref});
    }
  }
  return RelativeL1(terms);
}

// ---------------------------------------------------------------------------
// Scenes and the sweep.

struct BenchScene {
  std::string suite;
  std::string name;  // File stem or "floor_4x3_k1".
  std::string source;
  radiopt::Scene scene;
  std::vector<double> thresholds;
  std::optional<Reference> analytic;
  bool self_reference = false;
  bool peer = false;
};

std::string Stem(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') + 1);
  return base.substr(0, base.find('.'));
}

radiopt::Status LoadScenes(const Config& config, std::vector<BenchScene>* scenes) {
  const std::string testdata = FLAGS_testdata_dir;
  json manifest;
  auto want = [&](const char* suite) {
    return std::find(config.suites.begin(), config.suites.end(), suite) != config.suites.end();
  };
  auto add_file = [&](const std::string& suite, const std::string& file) -> radiopt::Status {
    BenchScene s;
    s.suite = suite;
    s.name = Stem(file);
    s.source = testdata + "/" + file;
    RADIOPT_ASSIGN_OR_RETURN(s.scene, radiopt::ReadGltfScene(s.source));
    s.thresholds = config.thresholds;
    scenes->push_back(std::move(s));
    return radiopt::OkStatus();
  };
  if (want("analytic")) {
    RADIOPT_ASSIGN_OR_RETURN(std::string text,
                             radiopt::ReadFileToString(testdata + "/manifest.json"));
    manifest = json::parse(text, nullptr, false);
    if (manifest.is_discarded() || !manifest.contains("scenes"))
      return radiopt::InvalidArgumentError(testdata + "/manifest.json: not a manifest");
    for (const json& entry : manifest["scenes"]) {
      if (!entry.contains("analytic") || entry["analytic"].is_null()) continue;
      const std::string file = entry["file"];
      std::optional<Reference> reference = AnalyticReference(file, entry["analytic"]);
      if (!reference) {
        std::cerr << "radiopt_bench: " << file << ": no error defined for its analytic block; "
                  << "skipped\n";
        continue;
      }
      RADIOPT_RETURN_IF_ERROR(add_file("analytic", file));
      scenes->back().analytic = reference;
    }
  }
  if (want("default")) {
    RADIOPT_RETURN_IF_ERROR(add_file("default", "default/conference_room.gltf"));
    scenes->back().self_reference = true;
  }
  if (want("splash2")) {
    RADIOPT_RETURN_IF_ERROR(add_file("splash2", "peers/splash2_room.gltf"));
    scenes->back().self_reference = true;
    scenes->back().peer = true;
  }
  if (want("large")) {
    for (const Config::Floor& f : config.floors) {
      radiopt::ProceduralFloorOptions o;
      o.rooms_x = f.rooms_x;
      o.rooms_z = f.rooms_z;
      o.subdivision = f.subdivision;
      BenchScene s;
      s.suite = "large";
      s.name = "floor_" + std::to_string(f.rooms_x) + "x" + std::to_string(f.rooms_z) + "_k" +
               std::to_string(f.subdivision);
      s.source = "MakeFurnishedFloor(rooms " + std::to_string(f.rooms_x) + "x" +
                 std::to_string(f.rooms_z) + ", subdivision " + std::to_string(f.subdivision) + ")";
      RADIOPT_ASSIGN_OR_RETURN(s.scene, radiopt::MakeFurnishedFloor(o));
      s.thresholds = {FLAGS_large_threshold};
      scenes->push_back(std::move(s));
    }
  }
  return radiopt::OkStatus();
}

const char* kCsvColumns[] = {"suite",
                             "scene",
                             "role",
                             "sweep",
                             "sweep_value",
                             "bf_threshold",
                             "min_element_area_m2",
                             "visibility_samples",
                             "solver_tolerance",
                             "threads",
                             "repeat",
                             "ok",
                             "outcome",
                             "channels",
                             "triangles",
                             "elements",
                             "leaves",
                             "links",
                             "light_links",
                             "links_per_leaf",
                             "sweeps",
                             "solver_iterations",
                             "relative_residual",
                             "setup_s",
                             "lights_s",
                             "refine_s",
                             "solve_s",
                             "total_s",
                             "wall_s",
                             "peak_rss_mib",
                             "load_1min",
                             "error",
                             "error_reference",
                             "peer_error_rgb",
                             "peer_error_y",
                             "message"};

std::string CsvCell(const json& row, const std::string& key) {
  if (!row.contains(key) || row[key].is_null()) return "";
  const json& v = row[key];
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (char c : s) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_float()) return Format(v.get<double>(), 6);
  return v.dump();
}

// Runs gnuplot on the script `gp`; a failure is reported, not fatal.
void RunGnuplot(const std::string& gp) {
  const std::string command = "gnuplot '" + gp + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0)
    std::cerr << "radiopt_bench: gnuplot failed on " << gp << "\n";
}

// Writes OUT/<scene>.dat and OUT/<scene>.gp and runs gnuplot on them; a
// missing gnuplot is not an error. With `peer_table` (the SPLASH-2 README's
// rows) the plot also shows radiopt against the peer's reference and the
// peer's own time/error points.
void Plot(const std::string& out, const std::string& scene, const std::vector<json>& rows,
          const json* peer_table, bool have_gnuplot) {
  std::ostringstream data;
  for (const json& r : rows) {
    const double t = Number(r, "total_s"), e = Number(r, "error");
    if (!std::isfinite(t) || !std::isfinite(e)) continue;
    const double peer_error = Number(r, "peer_error_rgb");
    data << t << " " << std::max(e, 1e-7) << " " << r["bf_threshold"].get<double>() << " "
         << (std::isfinite(peer_error) ? Format(peer_error, 6) : "NaN") << "\n";
  }
  if (data.str().empty()) return;
  std::ostringstream peer_data;
  if (peer_table) {
    for (const json& row : *peer_table) {
      double t = 0.0, e = 0.0;
      const std::string time = row["time_s"].get<std::string>();
      const std::string error = row["error_vs_reference"].get<std::string>();
      if (ParseDouble(time, &t) && ParseDouble(error.substr(0, error.find(' ')), &e)) {
        peer_data << t << " " << e / 100.0 << " " << row["bf_epsilon"].get<double>() << "\n";
      }
    }
  }
  const std::string dat = out + "/" + scene + ".dat", gp = out + "/" + scene + ".gp";
  const std::string peer_dat = out + "/" + scene + "_peer.dat";
  std::ostringstream script;
  script << "set terminal png size 800,600 noenhanced\n"
         << "set output '" << out << "/" << scene << ".png'\n"
         << "set datafile missing 'NaN'\n"
         << "set logscale xy\nset grid\nset key top right\n"
         << "set title 'radiopt_bench: " << scene << " (labels: BF threshold)'\n"
         << "set xlabel 'total time (s), " << FLAGS_threads << " thread(s)'\n"
         << "set ylabel 'relative L1 error'\n"
         << "plot '" << dat << "' using 1:2 with linespoints title 'radiopt vs "
         << (peer_table ? "own converged" : "reference") << "', "
         << "'' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle";
  if (peer_table) {
    script << ", '" << dat << "' using 1:4 with linespoints title 'radiopt vs SPLASH-2 reference'";
    if (!peer_data.str().empty()) {
      script << ", '" << peer_dat << "' using 1:2 with linespoints title "
             << "'SPLASH-2 vs its reference (its README)', '' using 1:2:(sprintf('%g', $3)) "
             << "with labels offset 1,-1 notitle";
    }
  }
  script << "\n";
  if (!radiopt::WriteFileAtomically(dat, data.str()).ok() ||
      !radiopt::WriteFileAtomically(gp, script.str()).ok() ||
      (peer_table && !radiopt::WriteFileAtomically(peer_dat, peer_data.str()).ok())) {
    std::cerr << "radiopt_bench: could not write " << gp << "\n";
    return;
  }
  if (!have_gnuplot) return;
  RunGnuplot(gp);
}

void PrintHeader() {
  std::cout << std::left << std::setw(22) << "scene" << std::right << std::setw(11) << "setting"
            << std::setw(9) << "leaves" << std::setw(10) << "links" << std::setw(8) << "L/leaf"
            << std::setw(7) << "sweeps" << std::setw(8) << "setup" << std::setw(8) << "lights"
            << std::setw(8) << "refine" << std::setw(8) << "solve" << std::setw(9) << "total"
            << std::setw(9) << "RSS MiB" << std::setw(6) << "load" << std::setw(11) << "error"
            << std::setw(9) << "vs peer"
            << "\n";
}

void PrintRow(const json& r) {
  const std::string marker = r.value("role", std::string()) == "reference" ? " (ref)" : "";
  std::cout << std::left << std::setw(22) << r["scene"].get<std::string>() + marker << std::right
            << std::setw(11)
            << SettingLabel(r["sweep"].get<std::string>(), r["sweep_value"].get<double>());
  if (!r["ok"].get<bool>()) {
    std::cout << "  FAILED: " << r.value("message", std::string()) << "\n";
    return;
  }
  std::cout << std::setw(9) << r["leaves"].get<int64_t>() << std::setw(10)
            << r["links"].get<int64_t>() << std::setw(8) << Format(Number(r, "links_per_leaf"))
            << std::setw(7) << r["sweeps"].get<int>() << std::setw(8)
            << Seconds(Number(r, "setup_s")) << std::setw(8) << Seconds(Number(r, "lights_s"))
            << std::setw(8) << Seconds(Number(r, "refine_s")) << std::setw(8)
            << Seconds(Number(r, "solve_s")) << std::setw(9) << Seconds(Number(r, "total_s"))
            << std::setw(9) << Format(Number(r, "peak_rss_mib"), 4) << std::setw(6)
            << Format(Number(r, "load_1min"), 2) << std::setw(11) << Percent(Number(r, "error"))
            << std::setw(9) << Percent(Number(r, "peer_error_rgb")) << "\n";
}

// Fills the bookkeeping columns of a child's result: which setting was
// swept to which value, and all four settings of the run.
json MakeRow(const BenchScene& s, const std::string& parameter, double value,
             const radiopt::RadiosityOptions& options, const json& result, double load) {
  json row = result;
  row.erase("surfaces");
  row["suite"] = s.suite;
  row["scene"] = s.name;
  row["sweep"] = parameter;
  row["sweep_value"] = value;
  row["bf_threshold"] = options.refinement.bf_threshold_relative;
  row["min_element_area_m2"] = options.refinement.min_element_area_m2;
  row["visibility_samples"] = options.refinement.visibility.samples;
  row["solver_tolerance"] = options.tolerance_relative;
  row["threads"] = FLAGS_threads;
  row["repeat"] = FLAGS_repeat;
  row["triangles"] = s.scene.TriangleCount();
  row["load_1min"] = load;
  if (row["ok"].get<bool>()) {
    row["links_per_leaf"] = Number(row, "links") / std::max(1.0, Number(row, "leaves"));
  }
  return row;
}

// Writes OUT/<scene>_<setting>.dat per swept setting and OUT/<scene>_settings.gp,
// a multiplot with one panel per setting (error against total time, log-log,
// points labelled with the setting's value), and runs gnuplot on it.
void PlotSettings(const std::string& out, const std::string& scene,
                  const std::map<std::string, std::vector<json>>& rows_by_sweep,
                  bool have_gnuplot) {
  std::vector<std::string> panels;
  for (const char* parameter : kSweepParameters) {
    const auto it = rows_by_sweep.find(parameter);
    if (it == rows_by_sweep.end()) continue;
    std::ostringstream data;
    for (const json& r : it->second) {
      const double t = Number(r, "total_s"), e = Number(r, "error");
      if (!std::isfinite(t) || !std::isfinite(e)) continue;
      // Log axes: an exact 0 (e.g. a tolerance that changes nothing) sits
      // on the floor of the plot.
      data << t << " " << std::max(e, 1e-12) << " " << r["sweep_value"].get<double>() << "\n";
    }
    if (data.str().empty()) continue;
    const std::string dat = out + "/" + scene + "_" + parameter + ".dat";
    if (!radiopt::WriteFileAtomically(dat, data.str()).ok()) {
      std::cerr << "radiopt_bench: could not write " << dat << "\n";
      return;
    }
    panels.push_back(parameter);
  }
  if (panels.empty()) return;
  const std::string reference =
      rows_by_sweep.begin()->second.empty()
          ? std::string()
          : rows_by_sweep.begin()->second.front().value("error_reference", std::string());
  const bool analytic = reference.rfind("analytic", 0) == 0;
  std::ostringstream script;
  const int rows = (static_cast<int>(panels.size()) + 1) / 2;
  script << "set terminal png size 1000," << 380 * rows << " noenhanced\n"
         << "set output '" << out << "/" << scene << "_settings.png'\n"
         << "set multiplot layout " << rows << "," << std::min<size_t>(2, panels.size())
         << " title 'radiopt_bench: " << scene << ", error against "
         << (analytic ? "the closed form" : "the swept setting made finer (self-converged)")
         << "'\n"
         << "set logscale xy\nset grid\nunset key\n"
         << "set xlabel 'total time (s), " << FLAGS_threads << " thread(s)'\n"
         << "set ylabel 'relative L1 error'\n";
  for (const std::string& p : panels) {
    const std::string dat = out + "/" + scene + "_" + p + ".dat";
    script << "set title '" << p << "'\n"
           << "plot '" << dat << "' using 1:2 with linespoints pt 7, '' using 1:2:(sprintf('%g', "
           << "$3)) with labels offset 1,1\n";
  }
  script << "unset multiplot\n";
  const std::string gp = out + "/" + scene + "_settings.gp";
  if (!radiopt::WriteFileAtomically(gp, script.str()).ok()) {
    std::cerr << "radiopt_bench: could not write " << gp << "\n";
    return;
  }
  if (!have_gnuplot) return;
  RunGnuplot(gp);
}

// ---------------------------------------------------------------------------
// The optimizer suite.

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

json CountersJson(const radiopt::LightingCounters& c) {
  return {{"evaluations", c.evaluations},
          {"cost_only_evaluations", c.cost_only_evaluations},
          {"radiosity_solves", c.radiosity_solves},
          {"influence_solves", c.influence_solves},
          {"setup_radiosity_solves", c.setup_radiosity_solves},
          {"setup_influence_solves", c.setup_influence_solves}};
}

int OptimizerThreads() {
  return FLAGS_optimizer_threads == 0 ? radiopt::HardwareThreads() : FLAGS_optimizer_threads;
}

// One set-up and optimisation of `goals` on `scene`, in the child. Times:
// setup_s = BuildDesignProblem (initial radiosity solve, light samples,
// influence vectors at x0); optimizer_s = Optimize's wall time less the
// time this harness spends in its iteration callback (the worst-violation
// evaluation), so it is what radiopt_optimize's optimisation phase costs.
json OptimizeOnce(const radiopt::Scene& scene, const radiopt::Goals& goals) {
  json result;
  radiopt::DesignProblemOptions options;
  options.radiosity.threads = OptimizerThreads();
  const auto setup_start = std::chrono::steady_clock::now();
  radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> built =
      radiopt::BuildDesignProblem(scene, goals, options);
  const double setup_s = SecondsSince(setup_start);
  if (!built.ok()) return {{"ok", false}, {"message", built.status().message()}};
  radiopt::DesignProblem& problem = **built;
  const radiopt::DesignSpace& space = problem.model->space();
  const radiopt::LightingCounters setup_counters = problem.model->counters();
  const Eigen::VectorXd x0 = space.InitialPoint();

  radiopt::OptimizerOptions optimizer = goals.optimizer;
  if (FLAGS_optimizer_max_iterations >= 0) optimizer.max_iterations = FLAGS_optimizer_max_iterations;
  json curve = json::array();
  double callback_s = 0.0;
  int64_t callback_evaluations = 0;
  optimizer.callback = [&](const radiopt::IterationReport& it) {
    const auto callback_start = std::chrono::steady_clock::now();
    const int64_t before = problem.model->counters().evaluations;
    const double worst = ValueOrNan(problem.WorstViolation(it.x));
    json terms = json::object();
    for (size_t t = 0; t < it.term_names.size() && t < it.term_values.size(); ++t)
      terms[it.term_names[t]] = it.term_values[t];
    // it.time_s (Ceres' cumulative time) includes the earlier callbacks.
    curve.push_back({{"iteration", it.iteration},
                     {"time_s", it.time_s - callback_s},
                     {"objective", it.objective},
                     {"terms", terms},
                     {"worst_violation", worst},
                     {"gradient_max_norm", it.gradient_max_norm},
                     {"step_norm", it.step_norm},
                     {"evaluations", before - setup_counters.evaluations - callback_evaluations}});
    callback_evaluations += problem.model->counters().evaluations - before;
    callback_s += SecondsSince(callback_start);
    return true;
  };
  radiopt::OptimizerSummary summary;
  const auto optimize_start = std::chrono::steady_clock::now();
  radiopt::StatusOr<Eigen::VectorXd> best =
      radiopt::Optimize(problem.objective.get(), space, x0, optimizer, &summary);
  const double optimize_wall_s = SecondsSince(optimize_start);
  if (!best.ok()) return {{"ok", false}, {"message", best.status().message()}};
  const radiopt::LightingCounters counters = problem.model->counters();

  json kinds = json::object();
  for (const radiopt::VariableSpec& v : space.variables()) {
    const std::string kind = radiopt::ToString(v.kind);
    kinds[kind] = kinds.value(kind, 0) + 1;
  }
  // The design goals before and after (cost-only evaluations after every
  // counter above was read).
  json constraints = json::array();
  {
    radiopt::StatusOr<radiopt::TermInput> initial = problem.InputAt(x0.data());
    std::vector<double> initial_achieved;
    for (const auto& c : problem.constraints)
      initial_achieved.push_back(initial.ok() ? c->Achieved(*initial) : std::nan(""));
    radiopt::StatusOr<radiopt::TermInput> final_input = problem.InputAt(best->data());
    for (size_t c = 0; c < problem.constraints.size(); ++c) {
      constraints.push_back(
          {{"label", problem.goals.constraints[c].label},
           {"initial", initial_achieved[c]},
           {"achieved", final_input.ok() ? problem.constraints[c]->Achieved(*final_input)
                                         : std::nan("")},
           {"violation", final_input.ok() ? problem.constraints[c]->Violation(*final_input)
                                          : std::nan("")}});
    }
  }
  const double final_violation = ValueOrNan(problem.WorstViolation(best->data()));

  const double optimizer_s = optimize_wall_s - callback_s;
  const int iterations = std::max(summary.iterations, 0);
  result["ok"] = true;
  result["variables"] = space.variables().size();
  result["design_entries"] = space.size();
  result["variable_kinds"] = kinds;
  result["linear"] = space.IsLinear();
  result["leaves"] = problem.model->leaf_count();
  result["links"] = problem.initial_solve.links;
  result["threads"] = options.radiosity.threads;
  result["max_iterations"] = optimizer.max_iterations;
  result["setup_s"] = setup_s;
  result["setup_radiosity_s"] = problem.initial_solve.total_time_s;
  result["setup_model_s"] = setup_s - problem.initial_solve.total_time_s;
  result["optimizer_s"] = optimizer_s;
  result["optimizer_ceres_s"] = summary.time_s - callback_s;
  result["callback_s"] = callback_s;
  result["total_s"] = setup_s + optimizer_s;
  result["iterations"] = summary.iterations;
  result["time_per_iteration_s"] = optimizer_s / std::max(1, iterations);
  result["outcome"] = radiopt::ToString(summary.outcome);
  result["termination"] = summary.termination;
  result["converged"] = summary.outcome == radiopt::OptimizerOutcome::kConverged;
  result["initial_objective"] = summary.initial_objective;
  result["final_objective"] = summary.final_objective;
  result["final_worst_violation"] = final_violation;
  result["constraints"] = constraints;
  result["cost_evaluations"] = summary.cost_evaluations;
  result["gradient_evaluations"] = summary.gradient_evaluations;
  // Counters of the optimisation phase alone: the model's totals less the
  // set-up's and less the harness's own worst-violation evaluations.
  radiopt::LightingCounters phase = counters;
  phase.evaluations -= setup_counters.evaluations + callback_evaluations;
  result["model_counters_total"] = CountersJson(counters);
  result["model_evaluations_optimizer"] = phase.evaluations;
  result["harness_evaluations"] = callback_evaluations;
  result["radiosity_solves_optimizer"] = counters.radiosity_solves - counters.setup_radiosity_solves;
  result["influence_solves_optimizer"] = counters.influence_solves - counters.setup_influence_solves;
  result["curve"] = curve;
  return result;
}

// The optimiser's speed targets for one run: which applies, and whether it holds for
// the optimisation phase alone and with set-up included. "Converges" means
// Ceres reported convergence; a run stopped by max_iterations does not count.
json TargetFor(const json& run) {
  json target;
  const bool linear = run["linear"].get<bool>();
  const int variables = run["variables"].get<int>();
  double limit_s = 0.0;
  if (linear) {
    target["name"] = "emission-only converges in < 1 s";
    limit_s = 1.0;
  } else if (variables >= 8) {
    target["name"] = "mixed, >= 8 variables, converges in < 10 s";
    limit_s = 10.0;
  } else {
    target["name"] = "none (mixed with fewer than 8 variables)";
    return target;
  }
  const bool converged = run["converged"].get<bool>();
  const double optimizer_s = run["optimizer_s"].get<double>();
  const double total_s = run["total_s"].get<double>();
  target["limit_s"] = limit_s;
  target["converged"] = converged;
  target["optimizer_s"] = optimizer_s;
  target["setup_plus_optimizer_s"] = total_s;
  target["holds_optimizer_phase"] = converged && optimizer_s < limit_s;
  target["holds_including_setup"] = converged && total_s < limit_s;
  return target;
}

// OUT/optimizer_<goals>.csv: the curve, one row per iteration, one column per term.
radiopt::Status WriteCurveCsv(const std::string& path, const json& run) {
  std::vector<std::string> term_names;
  for (const json& point : run["curve"])
    for (auto it = point["terms"].begin(); it != point["terms"].end(); ++it)
      if (std::find(term_names.begin(), term_names.end(), it.key()) == term_names.end())
        term_names.push_back(it.key());
  std::ostringstream csv;
  csv << "iteration,time_s,objective,worst_violation,gradient_max_norm,step_norm,evaluations";
  for (const std::string& t : term_names) csv << ",term_" << t;
  csv << "\n" << std::setprecision(10);
  for (const json& point : run["curve"]) {
    csv << point["iteration"].get<int>() << "," << point["time_s"].get<double>() << ","
        << point["objective"].get<double>() << "," << point["worst_violation"].get<double>()
        << "," << point["gradient_max_norm"].get<double>() << ","
        << point["step_norm"].get<double>() << "," << point["evaluations"].get<int64_t>();
    for (const std::string& t : term_names)
      csv << "," << (point["terms"].contains(t) ? Format(point["terms"][t].get<double>(), 10) : "");
    csv << "\n";
  }
  return radiopt::WriteFileAtomically(path, csv.str());
}

// Objective against time and against iteration, log y. Objectives may be
// negative (impressions), so each run plots its relative gap
// (f_k − f_final) / (f_0 − f_final), 1 at the start; the final point (gap 0)
// is left off.
void PlotOptimizer(const std::string& out, const json& runs, bool have_gnuplot) {
  std::vector<std::pair<std::string, std::string>> series;  // name, .dat
  for (const json& run : runs) {
    if (!run.value("ok", false) || run["curve"].empty()) continue;
    const json& curve = run["curve"];
    const double f0 = curve.front()["objective"].get<double>();
    const double f_final = curve.back()["objective"].get<double>();
    if (!(f0 > f_final)) continue;
    std::ostringstream data;
    for (const json& point : curve) {
      const double gap = (point["objective"].get<double>() - f_final) / (f0 - f_final);
      if (gap > 0)
        data << point["iteration"].get<int>() << " " << point["time_s"].get<double>() << " "
             << gap << "\n";
    }
    const std::string name = run["goals"].get<std::string>();
    const std::string dat = out + "/optimizer_" + name + ".dat";
    if (!radiopt::WriteFileAtomically(dat, data.str()).ok()) {
      std::cerr << "radiopt_bench: could not write " << dat << "\n";
      return;
    }
    series.push_back({name, dat});
  }
  if (series.empty()) return;
  for (const char* axis : {"time", "iteration"}) {
    const bool time = std::string(axis) == "time";
    std::ostringstream script;
    script << "set terminal png size 800,600 noenhanced\n"
           << "set output '" << out << "/optimizer_objective_" << axis << ".png'\n"
           << "set logscale " << (time ? "xy" : "y") << "\nset format y '%g'\n"
           << "set grid\nset key " << (time ? "bottom left" : "top right") << "\n"
           << "set title 'radiopt_bench optimizer: default scene, " << OptimizerThreads()
           << " thread(s)'\n"
           << "set xlabel '" << (time ? "optimiser time (s, set-up excluded, log)" : "BFGS iteration")
           << "'\n"
           << "set ylabel '(f - f_final) / (f_0 - f_final)'\n"
           << "plot ";
    for (size_t i = 0; i < series.size(); ++i) {
      script << (i ? ", " : "") << "'" << series[i].second << "' using " << (time ? 2 : 1)
             << ":3 with linespoints pt 7 ps 0.5 title '" << series[i].first << "'";
    }
    script << "\n";
    const std::string gp = out + "/optimizer_objective_" + axis + ".gp";
    if (!radiopt::WriteFileAtomically(gp, script.str()).ok()) {
      std::cerr << "radiopt_bench: could not write " << gp << "\n";
      return;
    }
    if (!have_gnuplot) continue;
    RunGnuplot(gp);
  }
}

std::string GoalsName(const std::string& path) { return Stem(path); }

// ---------------------------------------------------------------------------
// The gradient suite.

// The gradient of `f` at x with the spot-direction blocks projected onto
// their tangent planes (a radial component does nothing on the sphere).
bool TangentGradient(const ceres::FirstOrderFunction& f, const radiopt::DesignSpace& space,
                     const Eigen::VectorXd& x, Eigen::VectorXd* gradient) {
  double cost = 0.0;
  gradient->resize(space.size());
  if (!f.Evaluate(x.data(), &cost, gradient->data())) return false;
  for (size_t v = 0; v < space.variables().size(); ++v) {
    if (space.variables()[v].kind != radiopt::VariableKind::kDirection) continue;
    const int o = space.offset(static_cast<int>(v));
    const Eigen::Vector3d d = x.segment<3>(o).normalized();
    gradient->segment<3>(o) -= d * d.dot(gradient->segment<3>(o));
  }
  return true;
}

// Max over entries of |g − r| / max(|g|, |r|, 1e-4 G), G = max |r|: the
// measure CheckGradient uses, so both columns of the table compare alike.
double MaxRelativeError(const Eigen::VectorXd& g, const Eigen::VectorXd& r) {
  const double floor = 1e-4 * r.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (int j = 0; j < g.size(); ++j) {
    const double scale = std::max({std::abs(g[j]), std::abs(r[j]), floor});
    if (scale > 0) worst = std::max(worst, std::abs(g[j] - r[j]) / scale);
  }
  return worst;
}

// The objective of a tight model for costs, and a fixed gradient at one
// point: lets CheckGradient compare any gradient with the finite differences
// of one well-converged function. Costs are cached by x, so the differences
// are computed once per point however many gradients are checked.
class InjectedGradient : public ceres::FirstOrderFunction {
 public:
  InjectedGradient(const ceres::FirstOrderFunction* cost_function,
                   std::map<std::vector<double>, double>* cache)
      : cost_function_(cost_function), cache_(cache) {}
  void Set(const Eigen::VectorXd& x, const Eigen::VectorXd& gradient) {
    x_.assign(x.data(), x.data() + x.size());
    gradient_ = gradient;
  }
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    std::vector<double> key(parameters, parameters + NumParameters());
    if (gradient) {
      if (key != x_) return false;  // CheckGradient asks for one only at its base point.
      std::copy(gradient_.data(), gradient_.data() + gradient_.size(), gradient);
    }
    const auto it = cache_->find(key);
    if (it != cache_->end()) {
      *cost = it->second;
      return true;
    }
    if (!cost_function_->Evaluate(parameters, cost, nullptr)) return false;
    (*cache_)[key] = *cost;
    return true;
  }
  int NumParameters() const override { return cost_function_->NumParameters(); }

 private:
  const ceres::FirstOrderFunction* cost_function_;
  std::map<std::vector<double>, double>* cache_;
  std::vector<double> x_;
  Eigen::VectorXd gradient_;
};

// The second point of the study: a dimmed design, so that a lower-bound
// goal that holds at x0 (the default goals' table grid mean >= 500 lx
// holds with 673 lx) is violated and its penalty's gradient reads the influence
// vectors: emissions and fluxes at 30 % of x0's, reflectances and
// exponents halfway from x0 to the middle of their range, every spot
// direction turned 10 degrees (about the axis least aligned with it).
// Deterministic, feasible, and away from the bounds.
const char kSecondPointDescription[] =
    "x1 (emission and flux at 30 % of x0, reflectance and exponent halfway to mid-range, "
    "spots turned 10 deg)";
Eigen::VectorXd SecondPoint(const radiopt::DesignSpace& space, const Eigen::VectorXd& x0) {
  Eigen::VectorXd x1 = x0;
  for (size_t v = 0; v < space.variables().size(); ++v) {
    const int o = space.offset(static_cast<int>(v));
    const radiopt::VariableKind kind = space.variables()[v].kind;
    if (kind == radiopt::VariableKind::kEmission || kind == radiopt::VariableKind::kFlux) {
      x1[o] = 0.3 * x0[o];
      continue;
    }
    if (kind != radiopt::VariableKind::kDirection) {
      x1[o] = 0.5 * x0[o] + 0.25;
      continue;
    }
    const Eigen::Vector3d d = x0.segment<3>(o).normalized();
    Eigen::Index axis = 0;
    d.cwiseAbs().minCoeff(&axis);
    const Eigen::Vector3d a = Eigen::Vector3d::Unit(axis);
    const Eigen::Vector3d t = (a - d * d.dot(a)).normalized();
    const double angle = 10.0 * radiopt::kPi / 180.0;
    x1.segment<3>(o) = d * std::cos(angle) + t * std::sin(angle);
  }
  space.Project(x1.data());
  return x1;
}

// The study, in the child. For each influence tolerance (and the
// reference) a fresh problem is built (its set-up computes the influence
// vectors at x0 from zero); then, `--gradient_repeat` times, a cost-only and
// a gradient evaluation at x1 and at x0, each gradient warm-started from
// the other point's vectors as in an optimisation. Errors come from the
// first pass; times are the minimum over passes. The finite differences use
// a separate model whose radiosity and influence solves run at the
// reference tolerance (CheckGradient needs solve residuals far below
// step², see gradient_check.h).
json GradientStudy(const radiopt::Scene& scene, const radiopt::Goals& goals,
                   const std::vector<double>& tolerances) {
  const int threads = OptimizerThreads();
  std::vector<double> all = tolerances;
  all.push_back(FLAGS_gradient_reference_tolerance);
  struct Sample {
    double tolerance;
    double setup_s;
    Eigen::VectorXd gradient[2];
    double gradient_s[2], cost_only_s[2];
    int64_t influence_solves[2];
  };
  std::vector<Sample> samples;
  Eigen::VectorXd points[2];
  for (double tolerance : all) {
    radiopt::DesignProblemOptions options;
    options.radiosity.threads = threads;
    options.model.influence_tolerance_relative = tolerance;
    const auto setup_start = std::chrono::steady_clock::now();
    radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> built =
        radiopt::BuildDesignProblem(scene, goals, options);
    if (!built.ok()) {
      return {{"ok", false},
              {"message", "influence tolerance " + Format(tolerance) + ": " +
                              built.status().message()}};
    }
    radiopt::DesignProblem& problem = **built;
    const radiopt::DesignSpace& space = problem.model->space();
    Sample sample{tolerance, SecondsSince(setup_start), {}, {}, {}, {}};
    points[0] = space.InitialPoint();
    points[1] = SecondPoint(space, points[0]);
    for (int p = 0; p < 2; ++p) {
      sample.gradient_s[p] = sample.cost_only_s[p] = std::numeric_limits<double>::infinity();
    }
    for (int pass = 0; pass < FLAGS_gradient_repeat; ++pass) {
      for (int p : {1, 0}) {
        double cost = 0.0;
        auto t0 = std::chrono::steady_clock::now();
        if (!problem.objective->Evaluate(points[p].data(), &cost, nullptr))
          return {{"ok", false}, {"message", "cost evaluation failed at x" + std::to_string(p)}};
        sample.cost_only_s[p] = std::min(sample.cost_only_s[p], SecondsSince(t0));
        const int64_t before = problem.model->counters().influence_solves;
        Eigen::VectorXd gradient;
        t0 = std::chrono::steady_clock::now();
        if (!TangentGradient(*problem.objective, space, points[p], &gradient))
          return {{"ok", false},
                  {"message", "gradient evaluation failed at x" + std::to_string(p)}};
        sample.gradient_s[p] = std::min(sample.gradient_s[p], SecondsSince(t0));
        if (pass == 0) {
          sample.gradient[p] = gradient;
          sample.influence_solves[p] = problem.model->counters().influence_solves - before;
        }
      }
    }
    samples.push_back(std::move(sample));
  }

  // Finite differences: one tight problem, costs cached per point.
  radiopt::DesignProblemOptions tight_options;
  tight_options.radiosity.threads = threads;
  tight_options.model.tolerance_relative = FLAGS_gradient_reference_tolerance;
  tight_options.model.influence_tolerance_relative = FLAGS_gradient_reference_tolerance;
  radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> tight =
      radiopt::BuildDesignProblem(scene, goals, tight_options);
  if (!tight.ok()) return {{"ok", false}, {"message", "tight model: " + tight.status().message()}};
  const radiopt::DesignSpace& space = (*tight)->model->space();

  json rows = json::array();
  json point_info = json::array();
  for (int p = 0; p < 2; ++p) {
    std::map<std::vector<double>, double> cache;
    InjectedGradient injected((*tight)->objective.get(), &cache);
    const Eigen::VectorXd& reference = samples.back().gradient[p];
    const auto fd_start = std::chrono::steady_clock::now();
    // The tight model's own gradient first: the floor of the comparison.
    Eigen::VectorXd tight_gradient;
    if (!TangentGradient(*(*tight)->objective, space, points[p], &tight_gradient))
      return {{"ok", false}, {"message", "tight gradient failed at x" + std::to_string(p)}};
    injected.Set(points[p], tight_gradient);
    const radiopt::GradientCheckResult tight_check =
        radiopt::CheckGradient(injected, points[p].data(), space, FLAGS_gradient_step);
    const double fd_s = SecondsSince(fd_start);
    if (!tight_check.evaluated)
      return {{"ok", false}, {"message", "finite differences at x" + std::to_string(p) + ": " +
                                             tight_check.error}};
    point_info.push_back(
        {{"point", p == 0 ? "x0 (initial design)" : kSecondPointDescription},
         {"worst_violation", ValueOrNan((*tight)->WorstViolation(points[p].data()))},
         {"x", std::vector<double>(points[p].data(), points[p].data() + points[p].size())},
         {"finite_difference_evaluations", cache.size()},
         {"finite_difference_s", fd_s},
         {"tight_model_vs_fd", tight_check.max_relative_error},
         {"tight_model_vs_fd_worst_entry",
          tight_check.worst_entry >= 0 ? tight_check.entries[tight_check.worst_entry].description
                                       : ""},
         {"gradient_max_abs", reference.cwiseAbs().maxCoeff()}});
    for (const Sample& sample : samples) {
      injected.Set(points[p], sample.gradient[p]);
      const radiopt::GradientCheckResult check =
          radiopt::CheckGradient(injected, points[p].data(), space, FLAGS_gradient_step);
      const Eigen::VectorXd& g = sample.gradient[p];
      rows.push_back(
          {{"point", p == 0 ? "x0" : "x1"},
           {"influence_tolerance", sample.tolerance},
           {"role", &sample == &samples.back() ? "reference" : "sweep"},
           {"max_relative_error_vs_tightest", MaxRelativeError(g, reference)},
           {"norm_relative_error_vs_tightest", (g - reference).norm() / reference.norm()},
           {"max_relative_error_vs_fd", check.evaluated ? json(check.max_relative_error) : json()},
           {"worst_entry_vs_fd", check.evaluated && check.worst_entry >= 0
                                     ? check.entries[check.worst_entry].description
                                     : ""},
           {"gradient_s", sample.gradient_s[p]},
           {"cost_only_s", sample.cost_only_s[p]},
           {"influence_s", sample.gradient_s[p] - sample.cost_only_s[p]},
           {"influence_solves", sample.influence_solves[p]},
           {"setup_s", sample.setup_s},
           {"gradient", std::vector<double>(g.data(), g.data() + g.size())}});
    }
  }
  return {{"ok", true},
          {"design_entries", space.size()},
          {"variables", space.variables().size()},
          {"threads", threads},
          {"reference_tolerance", FLAGS_gradient_reference_tolerance},
          {"finite_difference_step", FLAGS_gradient_step},
          {"points", point_info},
          {"rows", rows}};
}

// OUT/gradient.csv and OUT/gradient_error.png (error against gradient
// evaluation time, log-log, labelled with the tolerance).
void WriteGradientOutputs(const std::string& out, const json& study, bool have_gnuplot,
                          radiopt::Status* status) {
  std::ostringstream csv;
  const char* columns[] = {"point",
                           "influence_tolerance",
                           "role",
                           "max_relative_error_vs_tightest",
                           "norm_relative_error_vs_tightest",
                           "max_relative_error_vs_fd",
                           "worst_entry_vs_fd",
                           "gradient_s",
                           "cost_only_s",
                           "influence_s",
                           "influence_solves",
                           "setup_s"};
  for (size_t c = 0; c < std::size(columns); ++c) csv << (c ? "," : "") << columns[c];
  csv << "\n";
  std::ostringstream data[2];
  for (const json& r : study["rows"]) {
    for (size_t c = 0; c < std::size(columns); ++c)
      csv << (c ? "," : "") << CsvCell(r, columns[c]);
    csv << "\n";
    const int p = r["point"] == "x0" ? 0 : 1;
    const double vs_fd = Number(r, "max_relative_error_vs_fd");
    // Log axes: an exact agreement (the reference itself, or a gradient
    // that reads no influence vector) is left off.
    const double vs_tightest = r["max_relative_error_vs_tightest"].get<double>();
    data[p] << r["gradient_s"].get<double>() << " "
            << (vs_tightest > 0 ? Format(vs_tightest, 6) : "NaN") << " "
            << (std::isfinite(vs_fd) ? Format(std::max(vs_fd, 1e-16), 6) : "NaN") << " "
            << r["influence_tolerance"].get<double>() << "\n";
  }
  *status = radiopt::WriteFileAtomically(out + "/gradient.csv", csv.str());
  if (!status->ok()) return;
  const std::string dat[2] = {out + "/gradient_x0.dat", out + "/gradient_x1.dat"};
  for (int p = 0; p < 2; ++p) {
    *status = radiopt::WriteFileAtomically(dat[p], data[p].str());
    if (!status->ok()) return;
  }
  std::ostringstream script;
  script << "set terminal png size 800,600 noenhanced\n"
         << "set output '" << out << "/gradient_error.png'\n"
         << "set datafile missing 'NaN'\nset logscale xy\nset format y '%g'\nset grid\n"
         << "set key top right\n"
         << "set title 'radiopt_bench gradient: default goals, labels = influence tolerance'\n"
         << "set xlabel 'time of one gradient evaluation (s, warm-started)'\n"
         << "set ylabel 'max relative error of the gradient'\n"
         << "plot '" << dat[0] << "' using 1:2 with linespoints pt 7 title 'x0 vs tol "
         << Format(FLAGS_gradient_reference_tolerance) << "', "
         << "'" << dat[1] << "' using 1:2 with linespoints pt 7 title 'x1 vs tol "
         << Format(FLAGS_gradient_reference_tolerance) << "', "
         << "'" << dat[1] << "' using 1:3:(sprintf('%g', $4)) with labels offset 0,1 notitle, "
         << "'" << dat[0] << "' using 1:3 with linespoints pt 5 title 'x0 vs central differences', "
         << "'" << dat[1] << "' using 1:3 with linespoints pt 5 title 'x1 vs central differences'\n";
  const std::string gp = out + "/gradient_error.gp";
  *status = radiopt::WriteFileAtomically(gp, script.str());
  if (!status->ok() || !have_gnuplot) return;
  RunGnuplot(gp);
}

}  // namespace

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_bench",
    "the benchmark harness: error against time, sweeps, large scenes, optimiser and gradient "
    "suites (bench/README.md).",
    "radiopt_bench [--suite=analytic,default,splash2,large,optimizer,gradient] [--out=DIR] "
    "[suite flags]",
    {{"Suites and outputs", {"suite", "out", "plots", "testdata_dir", "peers_dir"}},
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
     {"Machine", {"threads"}}},
    {"radiopt_bench --suite=analytic,default,splash2 --out=bench/results",
     "radiopt_bench --suite=optimizer --out=bench/results/optimizer"}};

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage(
      "radiopt_bench [--suite=analytic,default,splash2,large,optimizer,gradient] [--out=DIR] "
      "[--sweeps=bf_threshold,...] [--thresholds=3e-3,1e-3,...] [--threads=N] [--repeat=3]");
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_bench", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_bench: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  Config config;
  std::string flag_error;
  if (!ValidateFlags(&config, &flag_error)) {
    std::cerr << "radiopt_bench: " << flag_error << "\n";
    return 2;
  }

  std::vector<BenchScene> scenes;
  radiopt::Status loaded = LoadScenes(config, &scenes);
  if (!loaded.ok()) {
    std::cerr << "radiopt_bench: " << loaded << "\n";
    return 1;
  }
  // The optimiser suites' scene and goals, read here so that a bad file
  // stops the harness (exit 1) before anything runs.
  const bool want_optimizer = std::find(config.suites.begin(), config.suites.end(),
                                        "optimizer") != config.suites.end();
  const bool want_gradient = std::find(config.suites.begin(), config.suites.end(), "gradient") !=
                             config.suites.end();
  std::optional<radiopt::Scene> optimizer_scene;
  std::vector<std::pair<std::string, radiopt::Goals>> optimizer_goals;
  std::optional<radiopt::Goals> gradient_goals;
  if (want_optimizer || want_gradient) {
    radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(FLAGS_optimizer_scene);
    if (!scene.ok()) {
      std::cerr << "radiopt_bench: --optimizer_scene: " << scene.status() << "\n";
      return 1;
    }
    optimizer_scene = std::move(scene).value();
    std::vector<std::string> paths;
    if (want_optimizer) paths = config.optimizer_goals;
    if (want_gradient) paths.push_back(config.gradient_goals);
    for (size_t i = 0; i < paths.size(); ++i) {
      radiopt::StatusOr<radiopt::Goals> goals = radiopt::ReadGoalsFile(paths[i], *optimizer_scene);
      if (!goals.ok()) {
        std::cerr << "radiopt_bench: " << goals.status().message() << "\n";
        return 1;
      }
      if (want_gradient && i + 1 == paths.size()) {
        gradient_goals = std::move(goals).value();
      } else {
        optimizer_goals.push_back({paths[i], std::move(goals).value()});
      }
    }
  }
  std::optional<PeerReference> peer;
  std::string peer_message;
  if (std::any_of(scenes.begin(), scenes.end(), [](const BenchScene& s) { return s.peer; })) {
    peer = ReadPeerReference(FLAGS_peers_dir, &peer_message);
    std::cout << peer_message << "\n";
  }
  radiopt::Status made = radiopt::MakeDirectories(FLAGS_out);
  if (!made.ok()) {
    std::cerr << "radiopt_bench: " << made << "\n";
    return 1;
  }
  const bool have_gnuplot = FLAGS_plots && std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  if (FLAGS_plots && !have_gnuplot) std::cout << "gnuplot not found: no plots\n";

  json runs = json::array();
  json scene_summaries = json::array();
  const double start_load = LoadAverage1();
  const auto start = std::chrono::steady_clock::now();
  std::cout << "load " << Format(start_load, 2) << " on " << sysconf(_SC_NPROCESSORS_ONLN)
            << " cores";
  if (!scenes.empty()) std::cout << "; accuracy suites: threads " << FLAGS_threads << ", repeat "
                                 << FLAGS_repeat;
  std::cout << "\n";
  if (!scenes.empty()) PrintHeader();
  for (const BenchScene& s : scenes) {
    json summary = {{"suite", s.suite},
                    {"scene", s.name},
                    {"source", s.source},
                    {"surfaces", s.scene.surfaces.size()},
                    {"triangles", s.scene.TriangleCount()},
                    {"lights", s.scene.lights.size()},
                    {"error_reference", "none"},
                    {"time_to_1pct_s", nullptr},
                    {"threshold_to_1pct", nullptr}};
    radiopt::RadiosityOptions base = config.options;
    std::vector<Config::Sweep> sweeps = config.sweeps;
    if (s.suite == "large") {
      // One BF threshold with the large suite's own settings, no reference.
      base.refinement.min_element_area_m2 = FLAGS_large_min_element_area;
      base.refinement.light_threshold_relative = FLAGS_large_light_threshold;
      sweeps = {{"bf_threshold", s.thresholds, 0.0}};
    }
    const int repeat = s.suite == "large" ? FLAGS_large_repeat : FLAGS_repeat;
    json sweep_summaries = json::array();
    std::map<std::string, std::vector<json>> rows_by_sweep;
    for (const Config::Sweep& sweep : sweeps) {
      const bool bf = sweep.parameter == "bf_threshold";
      json sweep_summary = {{"parameter", sweep.parameter}, {"values", sweep.values}};
      std::optional<Reference> reference = s.analytic;
      if (s.self_reference) {
        // The swept setting made finer than any in the sweep, the others as
        // the rows, so each sweep's error is that setting's alone.
        radiopt::RadiosityOptions options = base;
        ApplySetting(sweep.parameter, sweep.reference_value, &options);
        const double load = LoadAverage1();
        const json reference_result = RunInChild(
            [&] { return SolveAndMeasure(s.scene, options, 1); }, FLAGS_max_run_seconds);
        json row = MakeRow(s, sweep.parameter, sweep.reference_value, options, reference_result,
                           load);
        row["role"] = "reference";
        row["repeat"] = 1;
        if (reference_result["ok"].get<bool>()) {
          reference = SelfReference(reference_result,
                                    SettingLabel(sweep.parameter, sweep.reference_value) +
                                        ", other settings as the row");
          if (peer && s.peer) {
            row["peer_error_rgb"] = PeerError(*peer, reference_result, 3);
            row["peer_error_y"] = PeerError(*peer, reference_result, 4);
          }
          if (bf) {
            summary["reference_surfaces"] = reference_result["surfaces"];
            if (peer && s.peer) {
              summary["converged_vs_peer_rgb"] = row["peer_error_rgb"];
              summary["converged_vs_peer_y"] = row["peer_error_y"];
              json channels = json::array();
              for (int c = 0; c < 3; ++c)
                channels.push_back(PeerError(*peer, reference_result, c));
              summary["converged_vs_peer_per_channel"] = channels;
            }
          }
        }
        sweep_summary["reference_run"] = row;
        if (bf) summary["reference_run"] = row;
        runs.push_back(row);
        PrintRow(row);
      }
      sweep_summary["error_reference"] = reference ? reference->kind : "none";
      if (bf) summary["error_reference"] = sweep_summary["error_reference"];
      std::vector<json> rows;
      for (double value : sweep.values) {
        radiopt::RadiosityOptions options = base;
        ApplySetting(sweep.parameter, value, &options);
        const double load = LoadAverage1();
        const json result = RunInChild(
            [&] { return SolveAndMeasure(s.scene, options, repeat); }, FLAGS_max_run_seconds);
        json row = MakeRow(s, sweep.parameter, value, options, result, load);
        row["repeat"] = repeat;
        row["role"] = "sweep";
        if (result["ok"].get<bool>()) {
          if (reference) {
            row["error"] = reference->error(result);
            row["error_reference"] = reference->kind;
          }
          if (peer && s.peer) {
            row["peer_error_rgb"] = PeerError(*peer, result, 3);
            row["peer_error_y"] = PeerError(*peer, result, 4);
          }
        }
        PrintRow(row);
        rows.push_back(row);
        runs.push_back(row);
      }
      // Time to 1 %: the fastest run of the sweep within 1 % of the reference.
      double best_time = std::numeric_limits<double>::quiet_NaN(), best_value = best_time;
      for (const json& r : rows) {
        const double e = Number(r, "error"), t = Number(r, "total_s");
        if (e <= 0.01 && !(t >= best_time)) {
          best_time = t;
          best_value = r["sweep_value"].get<double>();
        }
      }
      sweep_summary["time_to_1pct_s"] = std::isnan(best_time) ? json(nullptr) : json(best_time);
      sweep_summary["value_to_1pct"] = std::isnan(best_value) ? json(nullptr) : json(best_value);
      if (bf) {
        summary["time_to_1pct_s"] = sweep_summary["time_to_1pct_s"];
        summary["threshold_to_1pct"] = sweep_summary["value_to_1pct"];
        if (reference) {
          Plot(FLAGS_out, s.name, rows, peer && s.peer ? &peer->table : nullptr, have_gnuplot);
        }
      }
      sweep_summaries.push_back(sweep_summary);
      if (reference) rows_by_sweep[sweep.parameter] = rows;
    }
    summary["sweeps"] = sweep_summaries;
    scene_summaries.push_back(summary);
    if (s.suite != "large" && !rows_by_sweep.empty())
      PlotSettings(FLAGS_out, s.name, rows_by_sweep, have_gnuplot);
  }

  if (!scene_summaries.empty())
    std::cout << "\nscene                   fastest run within 1 % of its reference, per sweep\n";
  for (const json& s : scene_summaries) {
    std::cout << std::left << std::setw(24) << s["scene"].get<std::string>() << std::right;
    bool first = true;
    for (const json& w : s["sweeps"]) {
      std::cout << (first ? "" : "; ") << w["parameter"].get<std::string>() << ": ";
      first = false;
      if (w["time_to_1pct_s"].is_null()) {
        std::cout << (w["error_reference"] == "none" ? "no reference" : "none within 1 %");
      } else {
        std::cout << Format(w["time_to_1pct_s"].get<double>()) << " s at "
                  << SettingLabel(w["parameter"].get<std::string>(),
                                  w["value_to_1pct"].get<double>());
      }
    }
    if (s.contains("converged_vs_peer_rgb")) {
      std::cout << "; converged answer vs SPLASH-2 reference: "
                << Percent(s["converged_vs_peer_rgb"].get<double>()) << " (RGB), "
                << Percent(s["converged_vs_peer_y"].get<double>()) << " (Y)";
    }
    std::cout << "\n";
  }
  if (peer && !peer->table.empty()) {
    std::cout << "SPLASH-2 peer (its README, one thread):";
    for (const json& row : peer->table) {
      std::cout << " BF " << Format(row["bf_epsilon"].get<double>()) << ": "
                << row["time_s"].get<std::string>() << " s, "
                << row["error_vs_reference"].get<std::string>() << ";";
    }
    std::cout << "\n";
  }

  // The optimizer suite: one child per goals file.
  json optimizer_runs = json::array();
  if (want_optimizer) {
    std::cout << "\noptimizer suite: " << FLAGS_optimizer_scene << ", " << OptimizerThreads()
              << " thread(s)\n"
              << std::left << std::setw(16) << "goals" << std::right << std::setw(5) << "vars"
              << std::setw(8) << "entries" << std::setw(7) << "iters" << std::setw(9) << "setup"
              << std::setw(9) << "optim" << std::setw(9) << "per it" << std::setw(7) << "evals"
              << std::setw(7) << "B solv" << std::setw(8) << "infl" << std::setw(13)
              << "objective" << std::setw(10) << "violation" << "  outcome / target\n";
  }
  for (const auto& [path, goals] : optimizer_goals) {
    const double load = LoadAverage1();
    json best;
    for (int r = 0; r < FLAGS_optimizer_repeat; ++r) {
      json run = RunInChild([&, &goals = goals] { return OptimizeOnce(*optimizer_scene, goals); },
                            FLAGS_max_run_seconds);
      if (best.is_null() || !run["ok"].get<bool>() ||
          (best["ok"].get<bool>() && run["total_s"].get<double>() < best["total_s"].get<double>()))
        best = run;
      if (!run["ok"].get<bool>()) break;
    }
    best["goals"] = GoalsName(path);
    best["goals_file"] = path;
    best["load_1min"] = load;
    best["repeat"] = FLAGS_optimizer_repeat;
    if (!best["ok"].get<bool>()) {
      std::cout << std::left << std::setw(16) << GoalsName(path)
                << "FAILED: " << best.value("message", std::string()) << "\n";
      optimizer_runs.push_back(best);
      continue;
    }
    best["target"] = TargetFor(best);
    const json& t = best["target"];
    std::string verdict = t["name"].get<std::string>();
    if (t.contains("limit_s")) {
      verdict += std::string(": ") +
                 (t["holds_optimizer_phase"].get<bool>() ? "holds" : "FAILS") +
                 " (optimiser), " + (t["holds_including_setup"].get<bool>() ? "holds" : "FAILS") +
                 " (with set-up)";
    }
    std::cout << std::left << std::setw(16) << GoalsName(path) << std::right << std::setw(5)
              << best["variables"].get<int>() << std::setw(8) << best["design_entries"].get<int>()
              << std::setw(7) << best["iterations"].get<int>() << std::setw(9)
              << Seconds(best["setup_s"].get<double>()) << std::setw(9)
              << Seconds(best["optimizer_s"].get<double>()) << std::setw(9)
              << Seconds(best["time_per_iteration_s"].get<double>()) << std::setw(7)
              << best["model_evaluations_optimizer"].get<int64_t>() << std::setw(7)
              << best["radiosity_solves_optimizer"].get<int64_t>() << std::setw(8)
              << best["influence_solves_optimizer"].get<int64_t>() << std::setw(13)
              << Format(best["final_objective"].get<double>(), 6) << std::setw(10)
              << Format(best["final_worst_violation"].get<double>(), 2) << "  "
              << best["outcome"].get<std::string>() << "; " << verdict << "\n";
    const radiopt::Status csv_written =
        WriteCurveCsv(FLAGS_out + "/optimizer_" + GoalsName(path) + ".csv", best);
    if (!csv_written.ok()) {
      std::cerr << "radiopt_bench: " << csv_written << "\n";
      return 1;
    }
    optimizer_runs.push_back(best);
  }
  if (want_optimizer) PlotOptimizer(FLAGS_out, optimizer_runs, have_gnuplot);

  // The gradient suite: one child for the whole study.
  json gradient_study;
  if (want_gradient) {
    std::cout << "\ngradient suite: " << config.gradient_goals << " on "
              << FLAGS_optimizer_scene << ", " << OptimizerThreads() << " thread(s)\n";
    gradient_study = RunInChild(
        [&] { return GradientStudy(*optimizer_scene, *gradient_goals, config.gradient_tolerances); },
        FLAGS_max_run_seconds);
    gradient_study["goals_file"] = config.gradient_goals;
    if (!gradient_study["ok"].get<bool>()) {
      std::cout << "FAILED: " << gradient_study.value("message", std::string()) << "\n";
    } else {
      std::cout << "point  influence tol  vs tightest   vs central FD   gradient s  cost-only s"
                << "  influence solves\n";
      for (const json& r : gradient_study["rows"]) {
        std::cout << std::left << std::setw(7) << r["point"].get<std::string>() << std::right
                  << std::setw(13) << Format(r["influence_tolerance"].get<double>(), 2)
                  << std::setw(13) << Format(r["max_relative_error_vs_tightest"].get<double>(), 3)
                  << std::setw(16) << Format(Number(r, "max_relative_error_vs_fd"), 3)
                  << std::setw(13) << Seconds(r["gradient_s"].get<double>()) << std::setw(13)
                  << Seconds(r["cost_only_s"].get<double>()) << std::setw(18)
                  << r["influence_solves"].get<int64_t>() << "\n";
      }
      for (const json& p : gradient_study["points"]) {
        std::cout << p["point"].get<std::string>() << ": tight model vs central differences "
                  << Format(p["tight_model_vs_fd"].get<double>(), 3) << " (worst: "
                  << p["tight_model_vs_fd_worst_entry"].get<std::string>() << "), "
                  << p["finite_difference_evaluations"].get<int64_t>() << " evaluations in "
                  << Seconds(p["finite_difference_s"].get<double>()) << " s\n";
      }
      radiopt::Status written;
      WriteGradientOutputs(FLAGS_out, gradient_study, have_gnuplot, &written);
      if (!written.ok()) {
        std::cerr << "radiopt_bench: " << written << "\n";
        return 1;
      }
    }
  }

  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  json doc = {
      {"tool", "radiopt_bench"},
      {"flags",
       {{"suite", FLAGS_suite},
        {"thresholds", config.thresholds},
        {"reference_factor", FLAGS_reference_factor},
        {"large_floors", FLAGS_large_floors},
        {"large_threshold", FLAGS_large_threshold},
        {"large_min_element_area", FLAGS_large_min_element_area},
        {"large_light_threshold", FLAGS_large_light_threshold},
        {"threads", FLAGS_threads},
        {"repeat", FLAGS_repeat},
        {"large_repeat", FLAGS_large_repeat},
        {"sweeps", FLAGS_sweeps},
        {"min_element_areas", FLAGS_min_element_areas},
        {"visibility_samples", FLAGS_visibility_samples},
        {"solver_tolerances", FLAGS_solver_tolerances},
        {"reference_visibility_samples", FLAGS_reference_visibility_samples},
        {"reference_solver_tolerance", FLAGS_reference_solver_tolerance},
        {"optimizer_scene", FLAGS_optimizer_scene},
        {"optimizer_goals", FLAGS_optimizer_goals},
        {"optimizer_max_iterations", FLAGS_optimizer_max_iterations},
        {"optimizer_threads", OptimizerThreads()},
        {"optimizer_repeat", FLAGS_optimizer_repeat},
        {"gradient_goals", FLAGS_gradient_goals},
        {"gradient_tolerances", config.gradient_tolerances},
        {"gradient_reference_tolerance", FLAGS_gradient_reference_tolerance},
        {"gradient_step", FLAGS_gradient_step},
        {"gradient_repeat", FLAGS_gradient_repeat}}},
      {"machine",
       {{"cores_online", sysconf(_SC_NPROCESSORS_ONLN)},
        {"load_1min_start", start_load},
        {"load_1min_end", LoadAverage1()}}},
      {"elapsed_s", elapsed_s},
      {"error_definition",
       "relative L1 of area-weighted means: sum_s A_s |x_s - x_ref,s| / sum_s A_s |x_ref,s|"},
      {"scenes", scene_summaries},
      {"runs", runs}};
  if (want_optimizer) {
    doc["optimizer"] = {
        {"definitions",
         {{"setup_s", "BuildDesignProblem: initial radiosity solve (setup_radiosity_s) + light "
                      "samples and influence vectors at x0 (setup_model_s)"},
          {"optimizer_s", "Optimize wall time less the harness's iteration callback "
                          "(callback_s, the worst-violation evaluation); set-up excluded"},
          {"total_s", "setup_s + optimizer_s"},
          {"curve.time_s", "Ceres' cumulative time at the iteration less earlier callbacks"},
          {"target", "speed target: converged (Ceres) and the time below the limit, judged on "
                     "optimizer_s (holds_optimizer_phase) and on total_s "
                     "(holds_including_setup)"}}},
        {"runs", optimizer_runs}};
  }
  if (want_gradient) doc["gradient"] = gradient_study;
  if (peer) {
    doc["peer"] = {{"reference", peer->source}, {"readme_table", peer->table}};
  } else if (!peer_message.empty()) {
    doc["peer"] = {{"skipped", peer_message}};
  }
  std::ostringstream csv;
  for (size_t c = 0; c < std::size(kCsvColumns); ++c) csv << (c ? "," : "") << kCsvColumns[c];
  csv << "\n";
  for (const json& r : runs) {
    for (size_t c = 0; c < std::size(kCsvColumns); ++c)
      csv << (c ? "," : "") << CsvCell(r, kCsvColumns[c]);
    csv << "\n";
  }
  radiopt::Status written =
      radiopt::WriteFileAtomically(FLAGS_out + "/bench.json", doc.dump(1) + "\n");
  if (written.ok() && !runs.empty())
    written = radiopt::WriteFileAtomically(FLAGS_out + "/bench.csv", csv.str());
  if (!written.ok()) {
    std::cerr << "radiopt_bench: " << written << "\n";
    return 1;
  }
  std::cout << "wrote " << FLAGS_out << "/bench.json" << (runs.empty() ? "" : " and bench.csv")
            << " (" << Format(elapsed_s) << " s)\n";
  return 0;
}
