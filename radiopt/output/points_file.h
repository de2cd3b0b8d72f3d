// Reading points.json: calculation points for radiopt_solve (output/).
//
//   {"points": [{"name": "A", "position": [x, y, z], "normal": [x, y, z]}]}
// Positions in metres; normals are normalised on reading (a zero or
// non-finite normal is an error). Unknown keys are errors that name the key,
// the point and the file.
#ifndef RADIOPT_OUTPUT_POINTS_FILE_H_
#define RADIOPT_OUTPUT_POINTS_FILE_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/solve/calculation_points.h"

namespace radiopt {

// NotFound for a missing file; InvalidArgument (naming file, point index and
// key) for malformed content.
StatusOr<std::vector<CalculationPoint>> ReadPointsFile(const std::string& path);

// The same from text; `context` names the source in messages.
StatusOr<std::vector<CalculationPoint>> ParsePoints(const std::string& text,
                                                    const std::string& context);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_POINTS_FILE_H_
