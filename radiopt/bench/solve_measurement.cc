// SolveAndMeasure and its JSON (internal/bench_util.h): what the accuracy
// and scaling suites' children measure and send back.
#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>

#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace bench_internal {

using nlohmann::json;

json SurfacesJson(const std::vector<SurfaceMeans>& surfaces) {
  json out = json::array();
  for (const SurfaceMeans& s : surfaces) {
    out.push_back({{"name", s.name},
                   {"area_m2", s.area_m2},
                   {"radiosity_rgb", s.radiosity_rgb},
                   {"radiosity_y", s.radiosity_y},
                   {"illuminance_y", s.illuminance_y}});
  }
  return out;
}

// The keys of bench.json's rows; also what crosses the child's pipe.
json MeasurementJson(const SolveMeasurement& m) {
  if (!m.ok) return {{"ok", false}, {"message", m.message}};
  const RadiositySummary& b = m.summary;
  return {{"ok", true},
          {"outcome", m.outcome},
          {"channels", b.channels},
          {"refinement_passes", b.refinement_passes},
          {"elements", b.elements},
          {"leaves", b.leaves},
          {"links", b.links},
          {"light_links", b.light_links},
          {"clusters", b.clusters},
          {"cluster_links", b.cluster_links},
          {"link_budget_reached", b.link_budget_reached},
          {"visibility_tests", b.visibility_tests},
          {"solver_iterations", b.solver_iterations},
          {"sweeps", b.sweeps},
          {"relative_residual", b.relative_residual},
          {"rows_normalized", b.rows_normalized},
          {"setup_s", b.setup_time_s},
          {"lights_s", b.light_time_s},
          {"refine_s", b.refine_time_s},
          {"solve_s", b.solve_time_s},
          {"total_s", b.total_time_s},
          {"wall_s", m.wall_s},
          {"element_element_links", m.census.element_element},
          {"input_pair_links", m.input_pair_links},
          {"element_cluster_links", m.census.element_cluster},
          {"cluster_element_links", m.census.cluster_element},
          {"cluster_cluster_links", m.census.cluster_cluster},
          {"surfaces", SurfacesJson(m.surfaces)}};
}

// The parent's side of the pipe: the row keys back into the typed result.
SolveMeasurement MeasurementFromJson(const json& j) {
  SolveMeasurement m;
  m.ok = j.value("ok", false);
  m.message = j.value("message", std::string());
  if (!m.ok) return m;
  RadiositySummary& b = m.summary;
  m.outcome = j["outcome"];
  b.channels = j["channels"];
  b.refinement_passes = j["refinement_passes"];
  b.elements = j["elements"];
  b.leaves = j["leaves"];
  b.links = j["links"];
  b.light_links = j["light_links"];
  b.clusters = j["clusters"];
  b.cluster_links = j["cluster_links"];
  b.link_budget_reached = j["link_budget_reached"];
  b.visibility_tests = j["visibility_tests"];
  b.solver_iterations = j["solver_iterations"];
  b.sweeps = j["sweeps"];
  b.relative_residual = j["relative_residual"];
  b.rows_normalized = j["rows_normalized"];
  b.setup_time_s = j["setup_s"];
  b.light_time_s = j["lights_s"];
  b.refine_time_s = j["refine_s"];
  b.solve_time_s = j["solve_s"];
  b.total_time_s = j["total_s"];
  m.wall_s = j["wall_s"];
  m.census.element_element = j.value("element_element_links", int64_t{0});
  m.input_pair_links = j.value("input_pair_links", int64_t{0});
  m.census.element_cluster = j.value("element_cluster_links", int64_t{0});
  m.census.cluster_element = j.value("cluster_element_links", int64_t{0});
  m.census.cluster_cluster = j.value("cluster_cluster_links", int64_t{0});
  for (const json& s : j["surfaces"]) {
    SurfaceMeans means;
    means.name = s["name"];
    means.area_m2 = s["area_m2"];
    for (int c = 0; c < 3; ++c) means.radiosity_rgb[c] = s["radiosity_rgb"][c];
    means.radiosity_y = s["radiosity_y"];
    means.illuminance_y = s["illuminance_y"];
    m.surfaces.push_back(std::move(means));
  }
  return m;
}

// Solves `repeat` times and keeps the fastest run's numbers. Runs in the
// child: its VmHWM was reset when it started.
SolveMeasurement SolveAndMeasure(const Scene& scene, const RadiosityOptions& options, int repeat) {
  SolveMeasurement m;
  m.summary.total_time_s = std::numeric_limits<double>::infinity();
  double best_wall_s = std::numeric_limits<double>::infinity();
  std::optional<RadiositySolution> kept;
  for (int r = 0; r < repeat; ++r) {
    kept.reset();  // Free the last hierarchy first, so the peak is one solve's.
    RadiositySummary summary;
    const auto start = std::chrono::steady_clock::now();
    StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, &summary);
    const double wall_s = SecondsSince(start);
    if (!solution.ok()) {
      m.ok = false;
      m.message = solution.status().message();
      return m;
    }
    if (summary.total_time_s < m.summary.total_time_s) m.summary = summary;
    best_wall_s = std::min(best_wall_s, wall_s);
    kept.emplace(std::move(solution).value());
  }
  m.ok = true;
  m.outcome = ToString(m.summary.outcome);
  m.wall_s = best_wall_s;
  // Per-surface RGB means from the leaves: SurfaceStatistics has Y only, and
  // the peer comparison needs every channel.
  const RadiositySolution& solution = *kept;
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(solution);
  m.census = solution.transport().Census();
  if (!m.census.element_links_by_level.empty())
    m.input_pair_links = m.census.element_links_by_level[0];
  m.surfaces.resize(scene.surfaces.size());
  const std::vector<int>& leaves = solution.transport().leaves();
  for (size_t slot = 0; slot < leaves.size(); ++slot) {
    const Element& e = solution.forest()[leaves[slot]];
    SurfaceMeans& s = m.surfaces[e.surface];
    s.area_m2 += e.area_m2;
    for (int c = 0; c < 3; ++c)
      s.radiosity_rgb[c] += e.area_m2 * solution.leaf_radiosity()(slot, c);
  }
  for (size_t i = 0; i < m.surfaces.size(); ++i) {
    SurfaceMeans& s = m.surfaces[i];
    s.name = scene.surfaces[i].name;
    for (int c = 0; c < 3; ++c) s.radiosity_rgb[c] /= std::max(s.area_m2, 1e-300);
    s.radiosity_y = stats[i].mean_radiosity_lm_per_m2;
    s.illuminance_y = stats[i].mean_illuminance_lux;
  }
  return m;
}

}  // namespace bench_internal
}  // namespace radiopt
