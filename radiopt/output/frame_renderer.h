// Display-mapped renders of many lighting states on one hierarchy
// (output/): the frames radiopt_optimize --frames writes after every BFGS
// iteration, one per design, without re-solving or re-rasterising.
//
// The geometry of a view does not change between designs; only the
// per-leaf radiosity does. Create therefore does the geometric work once:
// it rasterises the leaves (rasterizer.h) with the unit corner values
// (1,0,0), (0,1,0), (0,0,1), which yields at every pixel the visible leaf
// and the perspective-correct weights w_k of its three corners, and builds
// the corner smoother. A frame is then, per pixel,
//   L(pixel) = Σ_k w_k C_k(leaf),   C = smoothed corner values of B / π,
// followed by the Tumblin–Rushmeier display mapping (tone_map.h) adapted to
// that frame's own radiosity, as render.png / before.png / after.png are.
// Because the rasteriser interpolates linearly in 3-D, a frame is the image
// RasterizeLeaves + ToneMapper::ForLeafRadiosity would give for the same
// radiosity (to float rounding: within 1 in the 8-bit codes).
//
//   StatusOr<FrameRenderer> frames =
//       FrameRenderer::Create(solution, ViewCamera(solution.scene()), RasterOptions(),
//                             ToneMapOptions());
//   RADIOPT_RETURN_IF_ERROR(frames->WritePng(state.radiosity_rgb_lm_per_m2, "f/frame_0000.png"));
//
// Cost at 640 × 480 on the default scene: see the README (a few ms for the
// image, most of a frame is PNG encoding). Units: radiosity lm/m² per
// linear-RGB channel, leaves in TransportOperator slot order.
// Thread safety: an immutable value after Create; Render is reentrant. It
// keeps no reference to the solution.
#ifndef RADIOPT_OUTPUT_FRAME_RENDERER_H_
#define RADIOPT_OUTPUT_FRAME_RENDERER_H_

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/output/image.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/output/tone_map.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

class FrameRenderer {
 public:
  // Errors: InvalidArgument for bad raster or tone-map options or camera
  // (as RasterizeLeaves, ToneMapOptions::Validate).
  static StatusOr<FrameRenderer> Create(const RadiositySolution& solution, const Camera& camera,
                                        const RasterOptions& raster, const ToneMapOptions& tone);

  // The display-mapped image of `leaf_radiosity_lm_per_m2` (leaves × 3).
  // InvalidArgument if the row count is not leaf_count() or the world
  // adaptation cannot be formed.
  StatusOr<Image> Render(const Eigen::MatrixX3d& leaf_radiosity_lm_per_m2) const;
  // Render, then WritePng (atomic); errors name `path`.
  Status WritePng(const Eigen::MatrixX3d& leaf_radiosity_lm_per_m2, const std::string& path) const;

  int leaf_count() const { return static_cast<int>(leaf_area_m2_.size()); }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }

 private:
  FrameRenderer() = default;

  ToneMapOptions tone_;
  bool smooth_shading_ = true;
  std::optional<LeafCornerSmoother> smoother_;
  Eigen::VectorXd leaf_area_m2_;
  int width_px_ = 0;
  int height_px_ = 0;
  // Per pixel, row-major: visible leaf slot (-1 = background) and the
  // weights of its corners p0, p1, p2.
  std::vector<int> leaf_slot_;
  std::vector<Eigen::Array3f> corner_weight_;
};

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_FRAME_RENDERER_H_
