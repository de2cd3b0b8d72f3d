// Per-surface results of a radiosity solution (solve/): what radiopt_solve
// writes to solution.json and what design goals on surface groups read.
//
// Photometric values are Y of linear RGB. Means are area-weighted over the
// surface's leaf elements; min and max are over its leaves. Luminance of a
// diffuse surface is radiosity / π.
//
// Thread safety: pure function of the solution.
#ifndef RADIOPT_SOLVE_SURFACE_STATISTICS_H_
#define RADIOPT_SOLVE_SURFACE_STATISTICS_H_

#include <string>
#include <vector>

#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct SurfaceStatistics {
  std::string name;
  double area_m2 = 0.0;
  int leaves = 0;
  double mean_illuminance_lux = 0.0;
  double min_illuminance_lux = 0.0;
  double max_illuminance_lux = 0.0;
  double mean_radiosity_lm_per_m2 = 0.0;
  double mean_luminance_cd_per_m2 = 0.0;
};

// One entry per scene surface, in scene order.
std::vector<SurfaceStatistics> ComputeSurfaceStatistics(const RadiositySolution& solution);

// The same from any solver's leaves: per leaf its scene surface, area and
// photometric illuminance (lux) and radiosity (lm/m²).
std::vector<SurfaceStatistics> SurfaceStatisticsFromLeaves(
    const Scene& scene, const std::vector<int>& leaf_surface, const Eigen::VectorXd& leaf_area_m2,
    const Eigen::VectorXd& illuminance_lux, const Eigen::VectorXd& radiosity_lm_per_m2);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_SURFACE_STATISTICS_H_
