#include "radiopt/output/solution_json.h"

#include <nlohmann/json.hpp>

#include "radiopt/base/file_util.h"
#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {

std::string SolutionToJson(const RadiositySolution& solution, const RadiositySummary& summary,
                           const std::vector<PointIlluminance>& points,
                           const std::vector<GridResult>& grids) {
  using nlohmann::json;
  json root;
  json surfaces = json::array();
  for (const SurfaceStatistics& s : ComputeSurfaceStatistics(solution)) {
    surfaces.push_back({{"name", s.name},
                        {"area_m2", s.area_m2},
                        {"leaves", s.leaves},
                        {"mean_illuminance_lux", s.mean_illuminance_lux},
                        {"min_illuminance_lux", s.min_illuminance_lux},
                        {"max_illuminance_lux", s.max_illuminance_lux},
                        {"mean_radiosity_lm_per_m2", s.mean_radiosity_lm_per_m2},
                        {"mean_luminance_cd_per_m2", s.mean_luminance_cd_per_m2}});
  }
  root["surfaces"] = surfaces;
  json point_rows = json::array();
  for (const PointIlluminance& p : points) {
    point_rows.push_back({{"name", p.name},
                          {"illuminance_lux", p.illuminance_lux()},
                          {"direct_illuminance_lux", Luminance(p.direct_lux)}});
  }
  root["points"] = point_rows;
  json grid_rows = json::array();
  for (const GridResult& g : grids) {
    json values = json::array();
    for (size_t i = 0; i < g.grid.points.size(); ++i) {
      const Vec3& p = g.grid.points[i].position_m;
      values.push_back({{"name", g.grid.points[i].name},
                        {"position", {p.x(), p.y(), p.z()}},
                        {"illuminance_lux", g.illuminance_lux[i]},
                        {"direct_illuminance_lux", g.direct_illuminance_lux[i]}});
    }
    const GridStatistics& s = g.statistics;
    grid_rows.push_back({{"name", g.grid.name},
                         {"type", ToString(g.grid.type)},
                         {"spacing_m", g.grid.spacing_m()},
                         {"points", s.points},
                         {"nx", g.grid.nx},
                         {"nz", g.grid.nz},
                         {"mean_lux", s.mean_lux},
                         {"min_lux", s.min_lux},
                         {"max_lux", s.max_lux},
                         {"u0", s.u0},
                         {"ud", s.ud},
                         {"values", values}});
  }
  root["grids"] = grid_rows;
  double emitted = 0.0;
  const LightingParameters& params = solution.parameters();
  for (size_t s = 0; s < solution.scene().surfaces.size(); ++s)
    emitted +=
        Luminance(params.surface_exitance_lm_per_m2[s]) * solution.scene().surfaces[s].AreaM2();
  for (double flux : params.light_flux_lm) emitted += flux;
  root["totals"] = {{"emitted_flux_lm", emitted},
                    {"absorbed_flux_lm", solution.AbsorbedFluxLm()},
                    {"elements", summary.elements},
                    {"leaves", summary.leaves},
                    {"links", summary.links},
                    {"light_links", summary.light_links},
                    {"clusters", summary.clusters},
                    {"cluster_links", summary.cluster_links},
                    {"link_budget_reached", summary.link_budget_reached},
                    {"sweeps", summary.sweeps},
                    {"solver_iterations", summary.solver_iterations},
                    {"refinement_passes", summary.refinement_passes},
                    {"channels", summary.channels},
                    {"outcome", ToString(summary.outcome)},
                    {"relative_residual", summary.relative_residual},
                    {"rows_normalized", summary.rows_normalized},
                    {"columns_balanced", summary.columns_balanced},
                    {"leaf_visibility_pairs", summary.leaf_visibility_pairs},
                    {"direct_light_pieces", summary.direct_light_pieces},
                    {"unresolved_direct_light_pieces", summary.unresolved_direct_light_pieces},
                    {"time_s",
                     {{"setup", summary.setup_time_s},
                      {"lights", summary.light_time_s},
                      {"refine", summary.refine_time_s},
                      {"solve", summary.solve_time_s},
                      {"total", summary.total_time_s}}}};
  // Where the light went, and what the user should know (energy_balance.h).
  const EnergyBalance energy = ComputeEnergyBalance(solution);
  json back_faces = json::array();
  for (const BackFaceFlux& b : energy.back_faces)
    back_faces.push_back(
        {{"surface", solution.scene().surfaces[b.surface].name}, {"flux_lm", b.flux_lm}});
  root["energy"] = {{"emitted_flux_lm", energy.emitted_lm},
                    {"absorbed_front_lm", energy.absorbed_front_lm},
                    {"absorbed_back_lm", energy.absorbed_back_lm},
                    {"escaped_lm", energy.escaped_lm},
                    {"rays", energy.rays},
                    {"back_faces", back_faces}};
  root["warnings"] = SolveWarnings(solution, summary, energy);
  return root.dump(2) + "\n";
}

Status WriteSolutionJson(const std::string& path, const RadiositySolution& solution,
                         const RadiositySummary& summary,
                         const std::vector<PointIlluminance>& points,
                         const std::vector<GridResult>& grids) {
  return WriteFileAtomically(path, SolutionToJson(solution, summary, points, grids));
}

}  // namespace radiopt
