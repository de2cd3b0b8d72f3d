#include "radiopt/solve/surface_statistics.h"

#include <algorithm>
#include <limits>

namespace radiopt {

std::vector<SurfaceStatistics> ComputeSurfaceStatistics(const RadiositySolution& solution) {
  const Scene& scene = solution.scene();
  std::vector<SurfaceStatistics> stats(scene.surfaces.size());
  for (size_t s = 0; s < stats.size(); ++s) {
    stats[s].name = scene.surfaces[s].name;
    stats[s].min_illuminance_lux = std::numeric_limits<double>::infinity();
    stats[s].max_illuminance_lux = -std::numeric_limits<double>::infinity();
  }
  const std::vector<int>& leaves = solution.transport().leaves();
  const Eigen::VectorXd h = solution.leaf_irradiance() * LuminanceWeights().matrix();
  const Eigen::VectorXd b = solution.leaf_radiosity() * LuminanceWeights().matrix();
  for (size_t k = 0; k < leaves.size(); ++k) {
    const Element& e = solution.forest()[leaves[k]];
    SurfaceStatistics& st = stats[e.surface];
    st.area_m2 += e.area_m2;
    ++st.leaves;
    st.mean_illuminance_lux += e.area_m2 * h[k];
    st.mean_radiosity_lm_per_m2 += e.area_m2 * b[k];
    st.min_illuminance_lux = std::min(st.min_illuminance_lux, h[k]);
    st.max_illuminance_lux = std::max(st.max_illuminance_lux, h[k]);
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

}  // namespace radiopt
