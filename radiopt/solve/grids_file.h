// Reading calculation-grid definitions (solve/): the `grids` key of a grids
// file for radiopt_solve --grids, and of goals.json.
//
//   {"grids": [
//     {"name": "Task", "type": "horizontal", "height_m": 0.75,
//      "rectangle": {"min": [1.0, 1.0], "max": [2.6, 1.8]},       x, z in metres
//      "spacing_m": "en12464", "border_m": 0},
//     {"name": "Room", "type": "horizontal", "height_m": 0.75,
//      "area": {"surface": "Office_floor"}, "border_m": 0.5},     a floor outline
//     {"name": "Surround", "rectangle": {"min": [0.5, 0.5], "max": [3.1, 2.3]},
//      "exclude": {"min": [1, 1], "max": [2.6, 1.8]}},           a band around a task
//     {"name": "WallN", "type": "vertical", "surface": "Office_wall_z0"},
//     {"name": "Ceiling", "type": "surface", "surface": "Office_ceiling"}]}
//
// Keys: name (REQUIRED, unique, non-empty); type (default "horizontal");
// horizontal grids need height_m (default 0.75) and exactly one of
// rectangle / area, and may leave out an `exclude` rectangle; vertical and
// surface grids need surface and take no height_m, rectangle, area or
// exclude; spacing_m a number > 0 (the largest cell,
// metres) or "en12464" (the default: grids.h's rule); border_m >= 0
// (default 0). Unknown keys are errors naming the key, the grid and the
// file; every problem is reported at once (base/error_list.h). Surfaces are
// resolved later, by LayOutGrid, against the scene.
#ifndef RADIOPT_SOLVE_GRIDS_FILE_H_
#define RADIOPT_SOLVE_GRIDS_FILE_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/grids.h"

namespace radiopt {

// NotFound for a missing file; InvalidArgument (naming file, grid index and
// key) for malformed content.
StatusOr<std::vector<GridDefinition>> ReadGridsFile(const std::string& path);

// The same from the text of a JSON object whose only key is "grids";
// `context` names the source in messages.
StatusOr<std::vector<GridDefinition>> ParseGrids(const std::string& text,
                                                 const std::string& context);

// LayOutGrid for every definition; InvalidArgument listing every failure.
StatusOr<std::vector<Grid>> LayOutGrids(const Scene& scene,
                                        const std::vector<GridDefinition>& definitions);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_GRIDS_FILE_H_
