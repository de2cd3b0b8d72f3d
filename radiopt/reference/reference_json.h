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
//                   "reference_standard_error_relative": 0.0002}}
// `engine_lux`, `relative_error` and `comparison` appear only when an engine
// solution was compared.
#ifndef RADIOPT_REFERENCE_REFERENCE_JSON_H_
#define RADIOPT_REFERENCE_REFERENCE_JSON_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/reference/light_tracer.h"

namespace radiopt {

// `engine_lux` and `comparison` may be null (no comparison).
std::string ReferenceToJson(const ReferenceResult& reference, const LightTracerOptions& options,
                            const std::vector<double>* engine_lux,
                            const ReferenceComparison* comparison);

// The `surfaces[].mean_illuminance_lux` of a solution.json, in the order of
// reference.surfaces, matched by name. Errors name the file and the surface.
StatusOr<std::vector<double>> ReadSolutionSurfaceLux(const std::string& path,
                                                     const ReferenceResult& reference);

}  // namespace radiopt

#endif  // RADIOPT_REFERENCE_REFERENCE_JSON_H_
