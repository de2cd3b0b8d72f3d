#include "radiopt/output/tone_map.h"

#include <algorithm>
#include <cmath>

#include "radiopt/base/option_check.h"
#include "radiopt/perception/brightness.h"

namespace radiopt {
namespace {

constexpr double kLambertPerCdPerM2 = kPi * 1e-4;
// Below this the Stevens fit's exponent is not meaningful (and at <= 0 the
// map would stop being monotone); see the header.
constexpr double kMinWorldAlpha = 0.05;

}  // namespace

const char* ToString(ToneMapMode mode) {
  return mode == ToneMapMode::kExposure ? "exposure" : "tumblin_rushmeier";
}

StatusOr<ToneMapMode> ParseToneMapMode(const std::string& text) {
  if (text == "tumblin_rushmeier") return ToneMapMode::kTumblinRushmeier;
  if (text == "exposure") return ToneMapMode::kExposure;
  return InvalidArgumentError("tone map mode '" + text +
                              "': must be 'tumblin_rushmeier' or 'exposure'");
}

Status ToneMapOptions::Validate() const {
  OptionCheck check("ToneMapOptions");
  check.FiniteGreater("display_adaptation_cd_per_m2", display_adaptation_cd_per_m2, 0);
  check.Require(std::isfinite(max_display_luminance_cd_per_m2) &&
                    max_display_luminance_cd_per_m2 > 0.0 &&
                    max_display_luminance_cd_per_m2 >= display_adaptation_cd_per_m2 / 100.0,
                "max_display_luminance_cd_per_m2", max_display_luminance_cd_per_m2,
                "finite, > 0 and >= display_adaptation_cd_per_m2 / 100");
  check.FiniteGreater("exposure_per_cd_per_m2", exposure_per_cd_per_m2, 0);
  return check.ToStatus();
}

double SrgbEncode(double linear) {
  const double c = std::clamp(std::isnan(linear) ? 0.0 : linear, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

uint8_t SrgbByte(double linear) {
  return static_cast<uint8_t>(std::lround(255.0 * SrgbEncode(linear)));
}

SrgbByteTable::SrgbByteTable() {
  for (int k = 1; k <= 255; ++k) {
    // Invariant: SrgbByte(lo) < k <= SrgbByte(hi); SrgbByte is monotone.
    double lo = 0.0, hi = 1.0;
    while (true) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;  // Adjacent doubles.
      (SrgbByte(mid) >= k ? hi : lo) = mid;
    }
    step_[k - 1] = hi;
  }
}

uint8_t SrgbByteTable::operator()(double linear) const {
  if (std::isnan(linear)) return 0;  // As SrgbEncode.
  return static_cast<uint8_t>(std::upper_bound(step_.begin(), step_.end(), linear) - step_.begin());
}

StatusOr<ToneMapper> ToneMapper::ForSolution(const RadiositySolution& solution,
                                             const ToneMapOptions& options) {
  const std::vector<int>& leaves = solution.transport().leaves();
  Eigen::VectorXd area(leaves.size());
  for (size_t s = 0; s < leaves.size(); ++s) area[s] = solution.forest()[leaves[s]].area_m2;
  return ForLeafRadiosity(solution.leaf_radiosity(), area, options);
}

StatusOr<ToneMapper> ToneMapper::ForLeafRadiosity(const Eigen::MatrixX3d& leaf_radiosity_lm_per_m2,
                                                  const Eigen::VectorXd& leaf_area_m2,
                                                  const ToneMapOptions& options) {
  if (leaf_radiosity_lm_per_m2.rows() != leaf_area_m2.size())
    return InvalidArgumentError("ToneMapper: " + std::to_string(leaf_radiosity_lm_per_m2.rows()) +
                                " leaf radiosities for " + std::to_string(leaf_area_m2.size()) +
                                " leaf areas");
  const Eigen::VectorXd radiosity = leaf_radiosity_lm_per_m2 * LuminanceWeights().matrix();
  StatusOr<AdaptationState> adaptation = ComputeAdaptation(radiosity, leaf_area_m2);
  if (!adaptation.ok())
    return Status(adaptation.status().code(),
                  "ToneMapper: world adaptation: " + adaptation.status().message());
  return ForWorldAdaptation(adaptation->log10_white_luminance_lambert, options);
}

StatusOr<ToneMapper> ToneMapper::ForWorldAdaptation(double log10_white_luminance_lambert,
                                                    const ToneMapOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  if (!std::isfinite(log10_white_luminance_lambert))
    return InvalidArgumentError("ToneMapper: the world adaptation is not finite");
  ToneMapper m;
  m.options_ = options;
  m.world_w_ = log10_white_luminance_lambert;
  if (options.mode == ToneMapMode::kExposure) {
    m.exponent_ = 1.0;
    m.scale_ = options.exposure_per_cd_per_m2;
    return m;
  }
  const AdaptationState world = AdaptationFromLog10WhiteLuminance(log10_white_luminance_lambert);
  const AdaptationState display = AdaptationFromLog10WhiteLuminance(
      std::log10(options.display_adaptation_cd_per_m2 * kLambertPerCdPerM2));
  const double alpha_w = std::max(world.alpha, kMinWorldAlpha);
  // L_d[lambert] = 10^((beta_w - beta_d) / alpha_d) × (k L)^(alpha_w / alpha_d),
  // with k converting cd/m² to lamberts; divided by L_dmax in lamberts.
  m.exponent_ = alpha_w / display.alpha;
  const double log10_scale =
      (world.beta - display.beta) / display.alpha + m.exponent_ * std::log10(kLambertPerCdPerM2) -
      std::log10(options.max_display_luminance_cd_per_m2 * kLambertPerCdPerM2);
  m.scale_ = std::pow(10.0, log10_scale);
  return m;
}

double ToneMapper::DisplayValue(double luminance_cd_per_m2) const {
  if (!(luminance_cd_per_m2 > 0.0)) return 0.0;
  return scale_ * std::pow(luminance_cd_per_m2, exponent_);
}

Rgb ToneMapper::MapLinear(const Rgb& luminance_cd_per_m2) const {
  const Rgb c = luminance_cd_per_m2.max(0.0);
  const double y = Luminance(c);
  if (!(y > 0.0)) return Rgb::Zero();
  return (c * (DisplayValue(y) / y)).min(1.0);
}

Rgb8 ToneMapper::MapToSrgb8(const Rgb& luminance_cd_per_m2) const {
  const Rgb d = MapLinear(luminance_cd_per_m2);
  return {SrgbByte(d[0]), SrgbByte(d[1]), SrgbByte(d[2])};
}

Image ToneMapper::Apply(const RasterImage& raster) const {
  Image image(raster.width_px, raster.height_px, options_.background);
  for (int y = 0; y < raster.height_px; ++y)
    for (int x = 0; x < raster.width_px; ++x)
      if (raster.covered(x, y))
        image.Set(x, y, MapToSrgb8(raster.value[raster.index(x, y)].cast<double>()));
  return image;
}

}  // namespace radiopt
