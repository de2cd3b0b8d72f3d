#include "radiopt/solve/surface_statistics.h"

#include <algorithm>
#include <limits>

namespace radiopt {

std::vector<SurfaceStatistics> SurfaceStatisticsFromLeaves(
    const Scene& scene, const std::vector<int>& leaf_surface, const Eigen::VectorXd& leaf_area_m2,
    const Eigen::VectorXd& illuminance_lux, const Eigen::VectorXd& radiosity_lm_per_m2) {
  std::vector<SurfaceStatistics> stats(scene.surfaces.size());
  for (size_t s = 0; s < stats.size(); ++s) {
    stats[s].name = scene.surfaces[s].name;
    stats[s].min_illuminance_lux = std::numeric_limits<double>::infinity();
    stats[s].max_illuminance_lux = -std::numeric_limits<double>::infinity();
  }
  for (size_t k = 0; k < leaf_surface.size(); ++k) {
    SurfaceStatistics& st = stats[leaf_surface[k]];
    const double area_m2 = leaf_area_m2[k], h = illuminance_lux[k];
    st.area_m2 += area_m2;
    ++st.leaves;
    st.mean_illuminance_lux += area_m2 * h;
    st.mean_radiosity_lm_per_m2 += area_m2 * radiosity_lm_per_m2[k];
    st.min_illuminance_lux = std::min(st.min_illuminance_lux, h);
    st.max_illuminance_lux = std::max(st.max_illuminance_lux, h);
  }
  for (SurfaceStatistics& st : stats) {
    if (st.area_m2 > 0.0) {
      st.mean_illuminance_lux /= st.area_m2;
      st.mean_radiosity_lm_per_m2 /= st.area_m2;
    }
    if (st.leaves == 0) st.min_illuminance_lux = st.max_illuminance_lux = 0.0;
    st.mean_luminance_cd_per_m2 = st.mean_radiosity_lm_per_m2 / kPi;
  }
  return stats;
}

std::vector<SurfaceStatistics> ComputeSurfaceStatistics(const RadiositySolution& solution) {
  const std::vector<int>& leaves = solution.transport().leaves();
  std::vector<int> surface(leaves.size());
  Eigen::VectorXd area(leaves.size());
  for (size_t k = 0; k < leaves.size(); ++k) {
    surface[k] = solution.forest()[leaves[k]].surface;
    area[k] = solution.forest()[leaves[k]].area_m2;
  }
  return SurfaceStatisticsFromLeaves(solution.scene(), surface, area,
                                     solution.leaf_irradiance() * LuminanceWeights().matrix(),
                                     solution.leaf_radiosity() * LuminanceWeights().matrix());
}

}  // namespace radiopt
