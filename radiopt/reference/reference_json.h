// reference.json for the light tracer's results, and the engine's values
// read back from a radiopt_solve solution.json to compare with them
// (reference/).
//
//   {"photons": 4000000, "batches": 32, "seed": 1, "time_s": 3.1,
//    "energy": {"emitted_lm": ..., "absorbed_front_lm": ..., "absorbed_back_lm": ...,
//               "escaped_lm": ..., "lost_lm": ...},
//    "surfaces": [{"name": "Floor", "area_m2": 12, "mean_illuminance_lux": 210.4,
//                  "standard_error_lux": 0.3, "engine_lux": 205.1,
//                  "relative_error": -0.0252}],
//    "comparison": {"l1_relative": 0.0178, "signed_relative": -0.0031,
//                   "reference_standard_error_relative": 0.0002},
//    "points": [{"name": "Task[0,0]", "illuminance_lux": 512.3, "standard_error_lux": 1.1,
//                "direct_illuminance_lux": 401.0, "engine_lux": 508.0,
//                "relative_error": -0.0084}],
//    "point_comparison": {"rms_relative": 0.009, "max_abs_relative": 0.024,
//                         "max_point": "Task[3,1]", "compared": 24,
//                         "reference_standard_error_rms_relative": 0.002}}
// `engine_lux`, `relative_error`, `comparison` and `point_comparison` appear
// only when an engine solution was compared; `points` only when points were
// traced.
#ifndef RADIOPT_REFERENCE_REFERENCE_JSON_H_
#define RADIOPT_REFERENCE_REFERENCE_JSON_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/reference/light_tracer.h"

namespace radiopt {

// The engine's values and comparisons may be null (no comparison).
struct EngineValues {
  const std::vector<double>* surface_lux = nullptr;
  const ReferenceComparison* surfaces = nullptr;
  const std::vector<double>* point_lux = nullptr;  // Parallel to reference.points.
  const PointComparison* points = nullptr;
};
std::string ReferenceToJson(const ReferenceResult& reference, const LightTracerOptions& options,
                            const EngineValues& engine);

// The `surfaces[].mean_illuminance_lux` of a solution.json, in the order of
// reference.surfaces, matched by name. Errors name the file and the surface.
StatusOr<std::vector<double>> ReadSolutionSurfaceLux(const std::string& path,
                                                     const ReferenceResult& reference);

// The illuminance of each of reference.points in a solution.json, matched by
// name among `points[]` and `grids[].values[]` (both written by
// radiopt_solve). Errors name the file and the point.
StatusOr<std::vector<double>> ReadSolutionPointLux(const std::string& path,
                                                   const ReferenceResult& reference);

}  // namespace radiopt

#endif  // RADIOPT_REFERENCE_REFERENCE_JSON_H_
