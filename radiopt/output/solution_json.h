// solution.json: radiopt_solve's result file (output/).
//
// Schema (documented in the README):
//   {"surfaces": [{"name", "area_m2", "mean_illuminance_lux",
//                  "min_illuminance_lux", "max_illuminance_lux",
//                  "mean_radiosity_lm_per_m2", "mean_luminance_cd_per_m2"}],
//    "points":   [{"name", "illuminance_lux", "direct_illuminance_lux"}],
//    "grids":    [{"name", "type", "spacing_m", "points", "nx", "nz",
//                  "mean_lux", "min_lux", "max_lux", "u0", "ud",
//                  "values": [{"name", "position", "illuminance_lux",
//                              "direct_illuminance_lux"}]}],   (solve/grids.h)
//    "totals":   {"emitted_flux_lm", "absorbed_flux_lm", "elements", "leaves",
//                 "links", "light_links", "sweeps", "solver_iterations",
//                 "refinement_passes", "channels", "outcome",
//                 "relative_residual", "rows_normalized", "columns_balanced",
//                 "time_s": {"setup", "lights", "refine", "solve", "total"}},
//    "energy":   {"emitted_flux_lm", "absorbed_front_lm", "absorbed_back_lm",
//                 "escaped_lm", "rays",
//                 "back_faces": [{"surface", "flux_lm"}]},   (energy_balance.h)
//    "warnings": ["...", ...]}                            (SolveWarnings)
// Photometric values are Y of linear RGB.
#ifndef RADIOPT_OUTPUT_SOLUTION_JSON_H_
#define RADIOPT_OUTPUT_SOLUTION_JSON_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/grids.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

// The solution as JSON text (2-space indented).
std::string SolutionToJson(const RadiositySolution& solution, const RadiositySummary& summary,
                           const std::vector<PointIlluminance>& points,
                           const std::vector<GridResult>& grids = {});

// Writes SolutionToJson atomically to `path`.
Status WriteSolutionJson(const std::string& path, const RadiositySolution& solution,
                         const RadiositySummary& summary,
                         const std::vector<PointIlluminance>& points,
                         const std::vector<GridResult>& grids = {});

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_SOLUTION_JSON_H_
