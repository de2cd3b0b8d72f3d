// The plan-view picture of a calculation grid (output/): what a designer
// pastes into a report. The grid's cells in false colour (linear,
// output/false_colour.h's ramp, from the isolux level below Emin in blue to
// the one above Emax in red), interpolated bilinearly between the cell
// centres; isolux lines at round levels (1, 2 or 5 × 10^k lux apart, about
// six over Emin..Emax) drawn in black; cell centres as black dots; cells
// outside the area grey; and below the plan the grid's name and statistics:
//   "Task  Em 512 lx  Emin 320 lx  Emax 700 lx  U0 0.62  Ud 0.46"
//   "63 points (9 x 7), spacing 0.53 m, isolux every 50.0 lx"
//   "colour 300 lx (blue) to 700 lx (red); as installed, no maintenance factor"
// Horizontal grids are seen from above: +x to the right, +z down. Other
// grids are drawn in their own (u, v) frame (solve/grids.h), v up.
//
// Thread safety: pure functions.
#ifndef RADIOPT_OUTPUT_GRID_PICTURE_H_
#define RADIOPT_OUTPUT_GRID_PICTURE_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/output/image.h"
#include "radiopt/solve/grids.h"

namespace radiopt {

struct GridPictureOptions {
  // Pixels along the plan's longer side, in [64, 4096].
  int plan_size_px = 480;

  Status Validate() const;
};

// The isolux step for a range: 1, 2 or 5 × 10^k lux, about (max − min)/6
// (max/6 when the range is flat).
double IsoluxStepLux(double min_lux, double max_lux);

// InvalidArgument for bad options or a result whose values do not match
// its points.
StatusOr<Image> RenderGridPicture(const GridResult& result, const GridPictureOptions& options);

// Writes one PNG per grid, DIR/grid_<name>.png (characters other than
// letters, digits, '-' and '_' become '_'), each atomically; returns the
// paths written.
StatusOr<std::vector<std::string>> WriteGridPictures(const std::vector<GridResult>& results,
                                                     const std::string& directory,
                                                     const GridPictureOptions& options = {});

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_GRID_PICTURE_H_
