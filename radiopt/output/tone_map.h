// Display mapping of rendered luminance (output/): RasterImage (cd/m²) ->
// sRGB bytes for render.png and COLOR_0 of the baked glTF.
//
// Tumblin & Rushmeier, "Tone Reproduction for Realistic Images", IEEE CG&A
// 13(6), 1993: the display luminance L_d is chosen so that the viewer of
// the display perceives the brightness a viewer of the room would,
// with the brightness model of perception/brightness.h (lamberts, brils):
//   world:    P = 10^beta_w L_w^alpha_w,   adaptation w_w = a + 0.84 from the
//             room's area-weighted log-mean luminance a (ComputeAdaptation
//             over all leaves: view independent, as in the objective),
//   display:  the same power law at w_d = log10 of the display viewer's white
//             adapting luminance (ToneMapOptions; see its default),
//   so        L_d = (10^(beta_w - beta_d) L_w^alpha_w)^(1 / alpha_d)
// and the display value is L_d / L_dmax (1 = the display's maximum),
// clipped to [0, 1] and sRGB encoded (IEC 61966-2-1). Colour: every channel
// is scaled by L_d / L_w of the pixel's luminance Y, which keeps hue.
// The map is a power law with exponent alpha_w / alpha_d > 0, so it is
// strictly increasing before clipping (alpha_w is held at >= 0.05 for rooms
// darker than 7e-5 lm/m², where the Stevens fit would turn it negative).
//
// kExposure mode: plain linear scaling, display value = exposure × L.
//
//   StatusOr<ToneMapper> mapper = ToneMapper::ForSolution(solution, ToneMapOptions());
//   Image png = mapper->Apply(raster);   // raster of LeafLuminanceCdPerM2
//
// Units: luminance in cd/m² at the interface (lamberts inside, as the
// brightness model); display values are linear in [0, 1].
// Thread safety: a ToneMapper is an immutable value.
#ifndef RADIOPT_OUTPUT_TONE_MAP_H_
#define RADIOPT_OUTPUT_TONE_MAP_H_

#include <array>
#include <cstdint>
#include <string>

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/output/image.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

enum class ToneMapMode { kTumblinRushmeier, kExposure };
const char* ToString(ToneMapMode mode);
// "tumblin_rushmeier" or "exposure"; InvalidArgument otherwise.
StatusOr<ToneMapMode> ParseToneMapMode(const std::string& text);

struct ToneMapOptions {
  ToneMapMode mode = ToneMapMode::kTumblinRushmeier;
  // White adapting luminance of the display viewer, cd/m², finite and > 0:
  // the display-side counterpart of the world's L_w = 10^(a + 0.84).
  //
  // Default: Tumblin & Rushmeier's viewing conditions, a viewer adapted to
  // a log-mean of 30 cd/m² in front of a 100 cd/m² display, expressed the
  // way the world side is (brightness.h: the white adapting luminance is
  // 0.84 decades above the log mean), i.e. 30 × 10^0.84 = 207.5 cd/m².
  // Feeding the log mean itself (30) in place of a white adapting value
  // compares unlike quantities and darkens every render by ~7× in
  // luminance: the default conference room (L_w ≈ 200 cd/m²) had its walls
  // at sRGB ~75/255. With the matched definition a room whose L_w is near
  // 207 cd/m² is shown at its own luminance (L_d ≈ L, walls of 47 cd/m² at
  // display value 0.47, sRGB ~180, the ~2700 cd/m² panels clipped to
  // white), as a normally exposed photograph shows a well-lit room; dimmer
  // or brighter rooms still look dimmer or brighter (the map's exponent
  // alpha_w / alpha_d and scale follow the world adaptation).
  double display_adaptation_cd_per_m2 = 30.0 * 6.918309709189366;  // 10^0.84.
  // Luminance of the display's white (display value 1), cd/m², finite, >
  // 0 and >= display_adaptation_cd_per_m2 / 100. Default: a typical
  // monitor's white, T&R's L_dmax (sRGB's reference display is 80).
  double max_display_luminance_cd_per_m2 = 100.0;
  // kExposure: display value per cd/m², finite and > 0 (0.01: 100 cd/m² is white).
  double exposure_per_cd_per_m2 = 0.01;
  // Colour of pixels that see no surface.
  Rgb8 background = {0, 0, 0};

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

// Linear -> sRGB transfer function on [0, 1] (input clipped), and the
// rounded 8-bit code.
double SrgbEncode(double linear);
uint8_t SrgbByte(double linear);

// SrgbByte without a pow per call, for many pixels (frames): the 255 linear
// values at which the code steps up are found once, by bisection on
// SrgbByte itself to the nearest double, so the result is SrgbByte's for
// every input; a call is a binary search (8 comparisons). Immutable.
class SrgbByteTable {
 public:
  SrgbByteTable();
  uint8_t operator()(double linear) const;

 private:
  // step_[k - 1]: the smallest double whose code is >= k, k = 1..255.
  std::array<double, 255> step_;
};

class ToneMapper {
 public:
  // World adaptation from the solution's leaves (area-weighted log mean of
  // Y radiosity, perception/ComputeAdaptation).
  static StatusOr<ToneMapper> ForSolution(const RadiositySolution& solution,
                                          const ToneMapOptions& options);
  // The same for per-leaf linear-RGB radiosity (lm/m², leaves × 3) and leaf
  // areas (m²) given directly, e.g. a design's lighting on a fixed
  // hierarchy. InvalidArgument if the row counts differ.
  static StatusOr<ToneMapper> ForLeafRadiosity(const Eigen::MatrixX3d& leaf_radiosity_lm_per_m2,
                                               const Eigen::VectorXd& leaf_area_m2,
                                               const ToneMapOptions& options);
  // World adaptation given directly: w = log10 of the white adapting
  // luminance in lamberts (brightness.h).
  static StatusOr<ToneMapper> ForWorldAdaptation(double log10_white_luminance_lambert,
                                                 const ToneMapOptions& options);

  // Linear display value of a luminance, before clipping (>= 0).
  double DisplayValue(double luminance_cd_per_m2) const;
  // Linear display RGB in [0, 1] of a linear RGB luminance (cd/m² per channel).
  Rgb MapLinear(const Rgb& luminance_cd_per_m2) const;
  Rgb8 MapToSrgb8(const Rgb& luminance_cd_per_m2) const;
  // A whole raster of luminance (cd/m²); background pixels get
  // options.background.
  Image Apply(const RasterImage& raster) const;

  const ToneMapOptions& options() const { return options_; }
  double world_log10_white_luminance_lambert() const { return world_w_; }
  // The exponent alpha_w / alpha_d of the power law (1 in exposure mode).
  double exponent() const { return exponent_; }

 private:
  ToneMapper() = default;
  ToneMapOptions options_;
  double world_w_ = 0.0;
  double exponent_ = 1.0;
  // display value = scale × L_cd_per_m2^exponent.
  double scale_ = 1.0;
};

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_TONE_MAP_H_
