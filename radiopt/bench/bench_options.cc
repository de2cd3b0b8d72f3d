// MakeBenchPlan: every option range-checked before anything runs; messages
// name the option as the tool's flag (--name) and its value.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>

#include "radiopt/base/format.h"
#include "radiopt/base/parallel.h"
#include "radiopt/bench/bench.h"
#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/scene/procedural_scene.h"

namespace radiopt {

using bench_internal::kSweepParameters;
using bench_internal::ParseDouble;
using bench_internal::Split;

bool BenchPlan::Wants(const std::string& suite) const {
  return std::find(suites.begin(), suites.end(), suite) != suites.end();
}

namespace {

// An integer option in [lo, hi].
Status CheckRange(const char* name, int value, int lo, int hi) {
  if (value >= lo && value <= hi) return OkStatus();
  return InvalidArgumentError(std::string("--") + name + "=" + std::to_string(value) +
                              " must be in " + std::to_string(lo) + ".." + std::to_string(hi));
}

// Every entry of a list parses and lies in its range; at least one.
Status ParseList(const char* flag, const std::string& text, const char* rule,
                 const std::function<bool(double)>& in_range, std::vector<double>* values) {
  values->clear();
  for (const std::string& item : Split(text, ',')) {
    double value = 0.0;
    if (!ParseDouble(item, &value) || !in_range(value))
      return InvalidArgumentError(std::string("--") + flag + ": '" + item + "' must be " + rule);
    values->push_back(value);
  }
  if (values->empty())
    return InvalidArgumentError(std::string("--") + flag + " must list at least one value");
  return OkStatus();
}

}  // namespace

StatusOr<BenchPlan> MakeBenchPlan(const BenchOptions& o) {
  BenchPlan plan;
  plan.options = o;
  static const std::vector<std::string> kSuites = {"analytic",  "default",  "splash2", "large",
                                                   "optimizer", "gradient", "truth",   "scaling"};
  plan.suites = Split(o.suite, ',');
  if (plan.suites.empty()) return InvalidArgumentError("--suite must list at least one suite");
  for (const std::string& s : plan.suites) {
    if (std::find(kSuites.begin(), kSuites.end(), s) == kSuites.end())
      return InvalidArgumentError(
          "--suite: unknown suite '" + s +
          "'; use analytic, default, splash2, large, optimizer, gradient, truth, scaling");
  }
  if (o.out.empty()) return InvalidArgumentError("--out must name a folder");
  if (o.testdata_dir.empty()) return InvalidArgumentError("--testdata_dir must name a folder");
  if (o.bench_dir.empty()) return InvalidArgumentError("--bench_dir must name a folder");
  for (const std::string& t : Split(o.thresholds, ',')) {
    double value = 0.0;
    if (!ParseDouble(t, &value) || !(value > 0 && value < 1))
      return InvalidArgumentError("--thresholds: '" + t + "' must be a number in (0, 1)");
    plan.thresholds.push_back(value);
  }
  if (plan.thresholds.empty())
    return InvalidArgumentError("--thresholds must list at least one threshold");
  std::sort(plan.thresholds.rbegin(), plan.thresholds.rend());
  if (!(o.reference_factor > 1) || !std::isfinite(o.reference_factor))
    return InvalidArgumentError("--reference_factor=" + std::to_string(o.reference_factor) +
                                " must be > 1");
  if (!(o.large_min_element_area > 0))
    return InvalidArgumentError(
        "--large_min_element_area=" + std::to_string(o.large_min_element_area) + " must be > 0");
  if (!(o.large_light_threshold > 0 && o.large_light_threshold < 1))
    return InvalidArgumentError("--large_light_threshold=" +
                                std::to_string(o.large_light_threshold) + " must be in (0, 1)");
  if (!(o.large_threshold > 0 && o.large_threshold < 1))
    return InvalidArgumentError("--large_threshold=" + std::to_string(o.large_threshold) +
                                " must be in (0, 1)");
  for (const std::string& f : Split(o.large_floors, ',')) {
    FloorPlan floor;
    char tail = 0;
    if (std::sscanf(f.c_str(), "%dx%d:%d%c", &floor.rooms_x, &floor.rooms_z, &floor.subdivision,
                    &tail) != 3)
      return InvalidArgumentError("--large_floors: '" + f +
                                  "' must read ROOMSXxROOMSZ:SUBDIVISION, e.g. 4x3:1");
    ProceduralFloorOptions floor_options;
    floor_options.rooms_x = floor.rooms_x;
    floor_options.rooms_z = floor.rooms_z;
    floor_options.subdivision = floor.subdivision;
    const Status valid = floor_options.Validate();
    if (!valid.ok()) return InvalidArgumentError("--large_floors: '" + f + "': " + valid.message());
    plan.floors.push_back(floor);
  }
  RADIOPT_RETURN_IF_ERROR(CheckRange("threads", o.threads, 1, 1024));
  RADIOPT_RETURN_IF_ERROR(CheckRange("repeat", o.repeat, 1, 100));
  RADIOPT_RETURN_IF_ERROR(CheckRange("large_repeat", o.large_repeat, 1, 100));
  RADIOPT_RETURN_IF_ERROR(CheckRange("max_run_seconds", o.max_run_seconds, 1, 86400));
  plan.radiosity.threads = o.threads;

  const auto is_integer = [](double v) { return v == std::floor(v); };
  std::vector<double> areas, samples, tolerances;
  RADIOPT_RETURN_IF_ERROR(ParseList(
      "min_element_areas", o.min_element_areas, "a number > 0", [](double v) { return v > 0; },
      &areas));
  RADIOPT_RETURN_IF_ERROR(ParseList(
      "visibility_samples", o.visibility_samples, "an integer in 1..4096",
      [&](double v) { return is_integer(v) && v >= 1 && v <= 4096; }, &samples));
  RADIOPT_RETURN_IF_ERROR(ParseList(
      "solver_tolerances", o.solver_tolerances, "a number in (0, 1)",
      [](double v) { return v > 0 && v < 1; }, &tolerances));
  RADIOPT_RETURN_IF_ERROR(ParseList(
      "gradient_tolerances", o.gradient_tolerances, "a number in (0, 1)",
      [](double v) { return v > 0 && v < 1; }, &plan.gradient_tolerances));
  // Coarsest first: larger areas and tolerances, fewer samples.
  std::sort(areas.rbegin(), areas.rend());
  std::sort(samples.begin(), samples.end());
  std::sort(tolerances.rbegin(), tolerances.rend());
  std::sort(plan.gradient_tolerances.rbegin(), plan.gradient_tolerances.rend());
  if (o.reference_visibility_samples < 1 || o.reference_visibility_samples > 65536 ||
      o.reference_visibility_samples <= samples.back())
    return InvalidArgumentError(
        "--reference_visibility_samples=" + std::to_string(o.reference_visibility_samples) +
        " must be in 1..65536 and more than every --visibility_samples value");
  if (!(o.reference_solver_tolerance > 0 && o.reference_solver_tolerance < 1) ||
      !(o.reference_solver_tolerance < tolerances.back()))
    return InvalidArgumentError(
        "--reference_solver_tolerance=" + FormatNumber(o.reference_solver_tolerance) +
        " must be in (0, 1) and below every --solver_tolerances value");
  if (!(o.gradient_reference_tolerance > 0 && o.gradient_reference_tolerance < 1) ||
      !(o.gradient_reference_tolerance < plan.gradient_tolerances.back()))
    return InvalidArgumentError(
        "--gradient_reference_tolerance=" + FormatNumber(o.gradient_reference_tolerance) +
        " must be in (0, 1) and below every --gradient_tolerances value");
  if (!(o.gradient_step > 0 && o.gradient_step <= 0.25))
    return InvalidArgumentError("--gradient_step=" + FormatNumber(o.gradient_step) +
                                " must be in (0, 0.25]");
  RADIOPT_RETURN_IF_ERROR(CheckRange("gradient_repeat", o.gradient_repeat, 1, 100));
  for (const std::string& p : Split(o.sweeps, ',')) {
    if (std::find(std::begin(kSweepParameters), std::end(kSweepParameters), p) ==
        std::end(kSweepParameters))
      return InvalidArgumentError(
          "--sweeps: unknown setting '" + p +
          "'; use bf_threshold, min_element_area, visibility_samples, solver_tolerance");
    if (p == "bf_threshold") {
      plan.sweeps.push_back({p, plan.thresholds, plan.thresholds.back() / o.reference_factor});
    } else if (p == "min_element_area") {
      plan.sweeps.push_back({p, areas, areas.back() / o.reference_factor});
    } else if (p == "visibility_samples") {
      plan.sweeps.push_back({p, samples, static_cast<double>(o.reference_visibility_samples)});
    } else {
      plan.sweeps.push_back({p, tolerances, o.reference_solver_tolerance});
    }
  }
  if (plan.sweeps.empty()) return InvalidArgumentError("--sweeps must list at least one setting");

  if (o.optimizer_scene.empty()) return InvalidArgumentError("--optimizer_scene must name a file");
  auto goals_path = [&](const std::string& name) {
    const bool path = name.find('/') != std::string::npos ||
                      (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0);
    return path ? name : o.testdata_dir + "/goals/" + name + ".json";
  };
  for (const std::string& g : Split(o.optimizer_goals, ','))
    plan.optimizer_goals.push_back(goals_path(g));
  if (plan.optimizer_goals.empty())
    return InvalidArgumentError("--optimizer_goals must list at least one goals file");
  if (o.gradient_goals.empty())
    return InvalidArgumentError("--gradient_goals must name a goals file");
  plan.gradient_goals = goals_path(o.gradient_goals);
  if (o.optimizer_max_iterations < -1 || o.optimizer_max_iterations > 100000)
    return InvalidArgumentError(
        "--optimizer_max_iterations=" + std::to_string(o.optimizer_max_iterations) +
        " must be -1 or in 0..100000");
  RADIOPT_RETURN_IF_ERROR(CheckRange("optimizer_threads", o.optimizer_threads, 0, 1024));
  RADIOPT_RETURN_IF_ERROR(CheckRange("optimizer_repeat", o.optimizer_repeat, 1, 20));
  if (o.truth_photons < 1000 || o.truth_photons > int64_t{1} << 40)
    return InvalidArgumentError("--truth_photons=" + std::to_string(o.truth_photons) +
                                " must be in 1000..2^40");
  if (o.truth_paths_per_point < 1000 || o.truth_paths_per_point > int64_t{1} << 32)
    return InvalidArgumentError("--truth_paths_per_point=" +
                                std::to_string(o.truth_paths_per_point) + " must be in 1000..2^32");
  for (const std::string& g : Split(o.truth_goals, ',')) plan.truth_goals.push_back(goals_path(g));
  plan.optimizer_threads = o.optimizer_threads == 0 ? HardwareThreads() : o.optimizer_threads;

  for (const std::string& spec : Split(o.scaling_sizes, ',')) {
    StatusOr<ScalingSize> size = ParseScalingSize(spec);
    if (!size.ok()) return InvalidArgumentError("--scaling_sizes: " + size.status().message());
    plan.scaling_sizes.push_back(std::move(size).value());
  }
  if (plan.scaling_sizes.empty())
    return InvalidArgumentError("--scaling_sizes must list at least one size");
  std::stable_sort(
      plan.scaling_sizes.begin(), plan.scaling_sizes.end(),
      [](const ScalingSize& a, const ScalingSize& b) { return a.triangles < b.triangles; });
  if (!(o.scaling_threshold > 0 && o.scaling_threshold < 1))
    return InvalidArgumentError("--scaling_threshold=" + FormatNumber(o.scaling_threshold) +
                                " must be in (0, 1)");
  RADIOPT_RETURN_IF_ERROR(
      CheckRange("scaling_max_run_seconds", o.scaling_max_run_seconds, 1, 86400));
  if (o.scaling_max_memory_mib < 0 || o.scaling_max_memory_mib > (int64_t{1} << 30))
    return InvalidArgumentError(
        "--scaling_max_memory_mib=" + std::to_string(o.scaling_max_memory_mib) +
        " must be 0 (no cap) or a number of MiB up to 2^30");
  if (o.scaling_accuracy_max_triangles < 0)
    return InvalidArgumentError(
        "--scaling_accuracy_max_triangles=" + std::to_string(o.scaling_accuracy_max_triangles) +
        " must be >= 0 (0: no accuracy rows)");
  if (!(o.scaling_cluster_source_error_factor >= 0 && o.scaling_cluster_source_error_factor <= 1))
    return InvalidArgumentError("--scaling_cluster_source_error_factor=" +
                                FormatNumber(o.scaling_cluster_source_error_factor) +
                                " must be in [0, 1]");
  return plan;
}

StatusOr<ScalingSize> ParseScalingSize(const std::string& spec) {
  ScalingSize size;
  size.spec = spec;
  const std::string usage =
      "' must be a triangle count in 1..2e7 (1k, 1M, 1500) or "
      "STOREYSxROOMSXxROOMSZ[:WORKSTATIONS[:SEGMENTS]]";
  if (spec.find('x') != std::string::npos) {
    // "2x4x3", "2x4x3:2" or "2x4x3:2:12", nothing after.
    std::vector<int> numbers;
    const std::vector<std::string> parts = Split(spec, ':');
    const std::vector<std::string> dims = parts.empty() ? parts : Split(parts[0], 'x');
    bool well_formed = parts.size() >= 1 && parts.size() <= 3 && dims.size() == 3 &&
                       std::count(spec.begin(), spec.end(), ':') + 1 ==
                           static_cast<std::ptrdiff_t>(parts.size()) &&
                       std::count(parts[0].begin(), parts[0].end(), 'x') == 2;
    std::vector<std::string> items = dims;
    items.insert(items.end(), parts.begin() + std::min<size_t>(1, parts.size()), parts.end());
    for (const std::string& item : items) {
      double value = 0.0;
      well_formed = well_formed && ParseDouble(item, &value) && value == std::floor(value) &&
                    std::abs(value) < 1e6;
      numbers.push_back(well_formed ? static_cast<int>(value) : 0);
    }
    if (!well_formed) return InvalidArgumentError("'" + spec + usage);
    size.building.storeys = numbers[0];
    size.building.rooms_x = numbers[1];
    size.building.rooms_z = numbers[2];
    if (numbers.size() > 3) size.building.workstations_per_room = numbers[3];
    if (numbers.size() > 4) size.building.segments = numbers[4];
  } else {
    std::string number = spec;
    double scale = 1.0;
    if (!number.empty() && (number.back() == 'k' || number.back() == 'M')) {
      scale = number.back() == 'k' ? 1e3 : 1e6;
      number.pop_back();
    }
    double value = 0.0;
    if (!ParseDouble(number, &value) || !(value * scale >= 1 && value * scale <= 2e7))
      return InvalidArgumentError("'" + spec + usage);
    size.building = BuildingForTriangles(static_cast<int64_t>(std::llround(value * scale)));
  }
  const Status valid = size.building.Validate();
  if (!valid.ok()) return InvalidArgumentError("'" + spec + "': " + valid.message());
  size.triangles = BuildingTriangles(size.building);
  return size;
}

}  // namespace radiopt
