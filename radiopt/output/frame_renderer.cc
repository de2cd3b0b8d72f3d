#include "radiopt/output/frame_renderer.h"

#include <utility>

namespace radiopt {

StatusOr<FrameRenderer> FrameRenderer::Create(const RadiositySolution& solution,
                                              const Camera& camera, const RasterOptions& raster,
                                              const ToneMapOptions& tone) {
  RADIOPT_RETURN_IF_ERROR(tone.Validate());
  const std::vector<int>& leaves = solution.transport().leaves();
  // Unit corner values: the rasteriser's interpolated "value" is then the
  // vector of corner weights, computed by the very code that renders
  // render.png, so coverage and depth order are identical.
  const std::array<Eigen::Array3d, 3> unit = {Eigen::Array3d(1, 0, 0), Eigen::Array3d(0, 1, 0),
                                              Eigen::Array3d(0, 0, 1)};
  RADIOPT_ASSIGN_OR_RETURN(
      RasterImage weights,
      RasterizeCornerValues(solution, LeafCornerValues(leaves.size(), unit), camera, raster));
  FrameRenderer r;
  r.tone_ = tone;
  r.smooth_shading_ = raster.smooth_shading;
  if (raster.smooth_shading) r.smoother_.emplace(solution);
  r.leaf_area_m2_.resize(leaves.size());
  for (size_t s = 0; s < leaves.size(); ++s)
    r.leaf_area_m2_[s] = solution.forest()[leaves[s]].area_m2;
  r.width_px_ = weights.width_px;
  r.height_px_ = weights.height_px;
  r.leaf_slot_ = std::move(weights.leaf_slot);
  r.corner_weight_ = std::move(weights.value);
  return r;
}

StatusOr<Image> FrameRenderer::Render(const Eigen::MatrixX3d& leaf_radiosity_lm_per_m2) const {
  if (leaf_radiosity_lm_per_m2.rows() != leaf_area_m2_.size())
    return InvalidArgumentError(
        "FrameRenderer: " + std::to_string(leaf_radiosity_lm_per_m2.rows()) +
        " leaf radiosities for " + std::to_string(leaf_area_m2_.size()) + " leaves");
  RADIOPT_ASSIGN_OR_RETURN(ToneMapper mapper, ToneMapper::ForLeafRadiosity(leaf_radiosity_lm_per_m2,
                                                                           leaf_area_m2_, tone_));
  // Lambertian: luminance = B / π (LeafLuminanceCdPerM2).
  const Eigen::MatrixX3d luminance = leaf_radiosity_lm_per_m2 / kPi;
  LeafCornerValues corners;
  if (smooth_shading_) corners = smoother_->Apply(luminance);
  static const SrgbByteTable srgb;
  Image image(width_px_, height_px_, tone_.background);
  for (int y = 0; y < height_px_; ++y) {
    for (int x = 0; x < width_px_; ++x) {
      const size_t i = static_cast<size_t>(y) * width_px_ + x;
      const int slot = leaf_slot_[i];
      if (slot < 0) continue;
      Eigen::Array3d value;
      if (smooth_shading_) {
        const Eigen::Array3f& w = corner_weight_[i];
        value = w[0] * corners[slot][0] + w[1] * corners[slot][1] + w[2] * corners[slot][2];
      } else {
        value = luminance.row(slot).transpose().array();
      }
      // Through float, as RasterImage stores it, so frames match render.png;
      // the table gives MapToSrgb8's bytes without three pows per pixel.
      const Rgb display = mapper.MapLinear(value.cast<float>().cast<double>());
      image.Set(x, y, {srgb(display[0]), srgb(display[1]), srgb(display[2])});
    }
  }
  return image;
}

Status FrameRenderer::WritePng(const Eigen::MatrixX3d& leaf_radiosity_lm_per_m2,
                               const std::string& path) const {
  StatusOr<Image> image = Render(leaf_radiosity_lm_per_m2);
  if (!image.ok()) return Status(image.status().code(), path + ": " + image.status().message());
  return radiopt::WritePng(*image, path);
}

}  // namespace radiopt
