// Calculation grids of EN 12464-1 (solve/): the points a lighting designer's
// statistics are computed on, beside the free calculation points of
// calculation_points.h, which evaluate them (direct light from the lights,
// indirect light from the radiosity).
//
// A grid covers a planar area with a regular raster of cells and has one
// point at each cell centre. EN 12464-1:2011 §4.4 gives the largest cell:
//   p = 0.2 × 5^log10(d) m,  p <= 10 m,
// d the longer side of the area, or its shorter side when the longer is at
// least twice as long. Each side of length L gets n = ⌈L/p⌉ cells, so the
// spacing L/n never exceeds p. Examples: d = 1 m -> p = 0.2 m, 5 cells;
// d = 10 m -> p = 1 m; d = 4.8 m (a 4.8 × 3.6 m office) -> p = 0.599 m,
// 9 × 7 cells of 0.533 × 0.514 m.
//
// Kinds of area (glTF frame: metres, +Y up):
//  * horizontal: the plane y = height_m facing up, over an x,z rectangle
//    or over the outline of a named (floor) surface projected onto it;
//  * surface: the plane of a named planar surface (a wall, a ceiling),
//    facing where the surface faces; "vertical" asks that it be a wall.
// A border (border_m >= 0) leaves out the band along the outline, as
// EN 12464-1 does for the task area's surround near walls; a point stays
// when its distance to every outline edge is at least border_m.
//
// Statistics (equal weights: all cells of a grid have the same area):
//   Ē = Σ E_p / N,  Emin, Emax,  U0 = Emin / Ē,  Ud = Emin / Emax.
//
// Example:
//   GridDefinition task;
//   task.name = "Task";
//   task.height_m = 0.75;
//   task.rectangle_min_xz = {1.0, 1.0};
//   task.rectangle_max_xz = {2.6, 1.8};
//   StatusOr<Grid> grid = LayOutGrid(scene, task);
//   StatusOr<std::vector<GridResult>> r = EvaluateGrids(solution, {*grid}, {});
//   // r->front().statistics.u0 ...
//
// Thread safety: pure functions; the scene and solution are only read.
#ifndef RADIOPT_SOLVE_GRIDS_H_
#define RADIOPT_SOLVE_GRIDS_H_

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

enum class GridType { kHorizontal, kVertical, kSurface };
const char* ToString(GridType type);  // "horizontal", "vertical", "surface".
bool ParseGridType(const std::string& text, GridType* type);

struct GridDefinition {
  std::string name;
  GridType type = GridType::kHorizontal;
  // Horizontal: the plane's height, metres.
  double height_m = 0.75;
  // Horizontal: an x,z rectangle (min < max on both axes), or, when
  // area_surface is set, that surface's outline projected onto the plane.
  Eigen::Vector2d rectangle_min_xz = Eigen::Vector2d::Zero();
  Eigen::Vector2d rectangle_max_xz = Eigen::Vector2d::Zero();
  std::string area_surface;
  // Horizontal: an optional x,z rectangle left out (the task area inside
  // its surround); a cell whose centre lies inside it has no point.
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> exclude_xz;
  // Vertical / surface: the planar surface the grid lies on.
  std::string surface;
  // Cell size limit in metres (> 0), or empty for the EN 12464-1 rule.
  std::optional<double> spacing_m;
  // Band along the outline left out, metres, >= 0.
  double border_m = 0.0;
  // Where it came from, for messages: "grids.json: grids[0]".
  std::string source;
};

// EN 12464-1's largest cell size p for an area with sides a and b (metres,
// > 0), see the header comment.
double En12464MaxCellM(double side_a_m, double side_b_m);
// Cells along a side of length L for a cell size limit p: ⌈L/p⌉ >= 1
// (a side within 1e-9 relative of a multiple of p takes the lower count).
int GridCellCount(double side_m, double max_cell_m);

// A grid laid out on its plane: origin + s u_axis + t v_axis spans the
// bounding rectangle, s in [0, nx spacing_u_m], t in [0, nz spacing_v_m];
// horizontal grids have u = +X, v = +Z. Points lie at the centres of the
// cells inside the area, row-major (cell ix + nx iz).
struct Grid {
  std::string name;
  GridType type = GridType::kHorizontal;
  Vec3 origin_m = Vec3::Zero();
  Vec3 u_axis = Vec3::UnitX(), v_axis = Vec3::UnitZ();
  Vec3 normal = Vec3::UnitY();  // The side that receives light.
  int nx = 0, nz = 0;
  double spacing_u_m = 0.0, spacing_v_m = 0.0;
  double max_cell_m = 0.0;  // The limit p the cells were sized by.
  // Area inside the border, m² (the area a power density divides by when
  // the grid is a room's floor).
  double area_m2 = 0.0;
  std::vector<CalculationPoint> points;  // Named "<grid>[ix,iz]".
  std::vector<int> cell;                 // Parallel to points: ix + nx iz.
  std::string source;

  double spacing_m() const { return std::max(spacing_u_m, spacing_v_m); }
};

// InvalidArgument naming the definition's source and name: a missing or
// non-planar surface, a wall that is not vertical, an empty rectangle, a
// border that leaves no point, a bad spacing, more than 1e6 points.
StatusOr<Grid> LayOutGrid(const Scene& scene, const GridDefinition& definition);

struct GridStatistics {
  int points = 0;
  double mean_lux = 0.0, min_lux = 0.0, max_lux = 0.0;
  double u0 = 0.0;  // min / mean (0 when the mean is 0).
  double ud = 0.0;  // min / max (0 when the max is 0).
};
GridStatistics ComputeGridStatistics(const std::vector<double>& illuminance_lux);

struct GridResult {
  Grid grid;
  std::vector<double> illuminance_lux;         // Per point, Y; direct + indirect.
  std::vector<double> direct_illuminance_lux;  // Per point, from the lights.
  GridStatistics statistics;
};

// Evaluates every grid's points with ComputePointIlluminance.
StatusOr<std::vector<GridResult>> EvaluateGrids(const RadiositySolution& solution,
                                                const std::vector<Grid>& grids,
                                                const CalculationPointOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_GRIDS_H_
