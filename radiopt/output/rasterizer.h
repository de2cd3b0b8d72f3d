// Software z-buffer rasteriser of the radiosity leaf elements (output/):
// turns a RadiositySolution into a linear (HDR) image of any per-leaf
// quantity, which tone_map.h maps to display bytes (render.png) and
// false_colour.h to an illuminance chart (falsecolor.png).
//
// Projection: a pinhole Camera (scene.h). With the camera frame
// r = forward × up, a point p at camera coordinates
//   x = (p - eye)·r,  y = (p - eye)·up,  z = (p - eye)·forward   (z > 0 ahead)
// lands on pixel
//   u = W/2 (1 + x / (z t a)),  v = H/2 (1 - y / (z t)),  t = tan(yfov/2),
// a = W/H (the image's own aspect: the vertical field of view is kept and
// Camera::aspect_ratio is ignored). Pixel (i, j) samples its centre
// (i + 0.5, j + 0.5). Values are interpolated perspective-correctly (linear in
// 1/z) and the nearest surface wins (z-buffer on 1/z).
//
// Shading (Gouraud): the value at a leaf corner is the area-weighted mean of
// the leaves of the same surface and plane that touch that point (vertices
// hashed by position at 1 µm), so shading is continuous across shared
// vertices. A T-junction vertex (a corner of a small leaf lying inside an
// edge of a larger neighbour, found with ElementForest::LeafNeighbours) then
// takes the value the larger edge interpolates there, so the shading has no
// cracks; edges are processed longest first so chains of T-junctions
// resolve. Remaining limitation: surfaces meet with a value discontinuity at
// creases and at boundaries between different surfaces (on purpose: a wall
// and the floor have different radiosities), and two triangles of one input
// surface whose shared vertices differ by more than 1 µm are not merged.
//
// Geometry: surfaces are one-sided (a triangle seen from behind is culled,
// as in the solver), triangles are clipped against the near plane
// z = near_plane_m, and the coverage test admits points within 1e-4 px
// outside an edge so that collinear T-junction edges leave no pinholes
// (overlaps are harmless under the z-buffer).
//
// Example:
//   Camera camera = scene.cameras.empty() ? AutomaticCamera(scene) : scene.cameras[0];
//   RasterOptions options;  // 640 × 480
//   StatusOr<RasterImage> view = RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution),
//                                                camera, options);
//
// Units: whatever the per-leaf values carry (LeafLuminanceCdPerM2: cd/m²,
// leaf_irradiance(): lux); lengths in metres, angles in radians.
// Thread safety: all functions are reentrant; results are values.
#ifndef RADIOPT_OUTPUT_RASTERIZER_H_
#define RADIOPT_OUTPUT_RASTERIZER_H_

#include <Eigen/Core>
#include <array>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct RasterOptions {
  // Image size in pixels, each in [1, 16384].
  int width_px = 640;
  int height_px = 480;
  // Distance of the near clipping plane in front of the eye, metres, > 0.
  double near_plane_m = 0.01;
  // true: Gouraud shading from the smoothed corner values; false: each leaf
  // flat with its own value (shows the element mesh).
  bool smooth_shading = true;

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

// A linear image of a per-leaf quantity.
struct RasterImage {
  int width_px = 0;
  int height_px = 0;
  // Row-major from the top-left, width × height entries.
  std::vector<Eigen::Array3f> value;  // Interpolated per-leaf values.
  std::vector<int> leaf_slot;         // Visible leaf slot, -1 = background.
  std::vector<float> depth_m;         // Camera z of the visible point (inf = background).

  int index(int x, int y) const { return y * width_px + x; }
  bool covered(int x, int y) const { return leaf_slot[index(x, y)] >= 0; }
  int CoveredPixelCount() const;
};

// A camera for scenes without one: from a corner of the scene's bounding box
// (inset by 5 % of each horizontal extent) at eye height (1.6 m above the
// lowest point, at most 80 % of the height), looking at the centre of the
// box, vertical field of view 1.1 rad, up = +Y.
Camera AutomaticCamera(const Scene& scene);

// The radiance of each leaf as seen by the eye, cd/m² per channel: B / π of
// leaf_radiosity() (Lambertian surfaces). Rows are leaf slots.
Eigen::MatrixX3d LeafLuminanceCdPerM2(const RadiositySolution& solution);

// Per leaf slot, a value at each of its three corners (triangle.p0, p1, p2).
using LeafCornerValues = std::vector<std::array<Eigen::Array3d, 3>>;

// The smoothing above as a linear map from per-leaf values to corner
// values, with the geometric work (matching vertices, finding T-junctions)
// done once in the constructor, so that many value sets on one hierarchy
// (the frames of an optimisation run) cost one pass over the leaves each.
// Apply gives bit-for-bit what SmoothLeafCornerValues gives. Holds no
// reference to the solution; immutable after construction.
class LeafCornerSmoother {
 public:
  explicit LeafCornerSmoother(const RadiositySolution& solution);
  // `leaf_values` must have one row per leaf slot of the solution the
  // smoother was built for (asserted).
  LeafCornerValues Apply(const Eigen::MatrixX3d& leaf_values) const;
  int leaf_count() const { return static_cast<int>(corner_vertex_.size()); }

 private:
  struct Snap {
    int vertex, a, b;
    double t;  // value[vertex] = (1 - t) value[a] + t value[b].
  };
  int vertex_count_ = 0;
  std::vector<std::array<int, 3>> corner_vertex_;  // Per leaf slot.
  std::vector<double> leaf_area_m2_;
  std::vector<Snap> snaps_;  // In application order (longest edge first).
};

// Values at the three corners of every leaf slot, continuous across shared
// vertices and T-junctions as described above. `leaf_values` has one row
// per leaf slot. The baked glTF uses the same values, so the render and the
// .glb agree.
LeafCornerValues SmoothLeafCornerValues(const RadiositySolution& solution,
                                        const Eigen::MatrixX3d& leaf_values);
// Each leaf's own value at all three corners (flat shading).
LeafCornerValues FlatLeafCornerValues(const Eigen::MatrixX3d& leaf_values);

// Renders `leaf_values` (one row per leaf slot of solution.transport()) as
// seen from `camera`. Errors (InvalidArgument): bad options, a camera frame
// that is not finite, unit and orthogonal, or a yfov outside (0, π), a row
// count that differs from the leaf count.
StatusOr<RasterImage> RasterizeLeaves(const RadiositySolution& solution,
                                      const Eigen::MatrixX3d& leaf_values, const Camera& camera,
                                      const RasterOptions& options);

// The same with the corner values given (options.smooth_shading is then
// not consulted): what RasterizeLeaves does after choosing its corners.
// Values are interpolated linearly over each leaf in 3-D (perspective-
// correct in the image), so an image of a linear combination of corner sets
// is that combination of their images — render_frames.h relies on it.
// Errors as RasterizeLeaves.
StatusOr<RasterImage> RasterizeCornerValues(const RadiositySolution& solution,
                                            const LeafCornerValues& corners, const Camera& camera,
                                            const RasterOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_RASTERIZER_H_
