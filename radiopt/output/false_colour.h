// Illuminance false colour with a labelled lux legend (output/):
// RadiositySolution -> rasterised illuminance -> colour ramp -> falsecolor.png.
//
// Each pixel shows the incident illuminance H (lux, the Y of
// leaf_irradiance(), Gouraud-interpolated as in rasterizer.h) of the surface
// it sees, through a blue - cyan - green - yellow - red ramp of the position
//   f = (H - H_min) / (H_max - H_min)                       (linear scale)
//   f = log10(H / H_min) / log10(H_max / H_min)             (log scale)
// clipped to [0, 1]. The range is the data range of the visible pixels
// (min/max over covered pixels) unless given; on the log scale H_min is
// raised to at least H_max / 10^log_max_decades (a black surface would
// otherwise stretch the scale without end). A legend panel to the right of
// the view holds the colour bar and tick_count labels ("123 lx", a built-in
// 5×7 bitmap font drawn at 2×) at scale positions k / (tick_count - 1): the
// first is H_min, the last H_max.
//
//   StatusOr<FalseColourImage> fc =
//       RenderFalseColour(solution, camera, RasterOptions(), FalseColourOptions());
//   Status s = WritePng(fc->image, "out/falsecolor.png");
//   // fc->legend.ticks_lux: the numbers the labels show (before rounding).
//
// Units: lux. Thread safety: reentrant; results are values.
#ifndef RADIOPT_OUTPUT_FALSE_COLOUR_H_
#define RADIOPT_OUTPUT_FALSE_COLOUR_H_

#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/output/image.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

enum class FalseColourScale { kLinear, kLog };
const char* ToString(FalseColourScale scale);
// "linear" or "log"; InvalidArgument otherwise.
StatusOr<FalseColourScale> ParseFalseColourScale(const std::string& text);

struct FalseColourOptions {
  FalseColourScale scale = FalseColourScale::kLog;
  // Fixed range in lux (both > 0 and min < max), or 0 for the data range.
  double min_lux = 0.0;
  double max_lux = 0.0;
  // Labels on the legend, in [2, 20].
  int tick_count = 5;
  // Log scale: at most this many decades below the maximum, in [0.5, 12].
  double log_max_decades = 4.0;
  // Colour of pixels that see no surface and of the legend panel.
  Rgb8 background = {0, 0, 0};
  Rgb8 text = {255, 255, 255};

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

struct FalseColourLegend {
  FalseColourScale scale = FalseColourScale::kLog;
  double min_lux = 0.0;
  double max_lux = 0.0;
  std::vector<double> ticks_lux;    // tick_count values, min_lux first, max_lux last.
  std::vector<std::string> labels;  // FormatLux of each tick.
};

// Tick values at scale positions k / (tick_count - 1).
std::vector<double> FalseColourTicks(double min_lux, double max_lux, FalseColourScale scale,
                                     int tick_count);
// Three significant digits without an exponent, then " lx": "0.0123 lx",
// "4.56 lx", "789 lx", "12346 lx".
std::string FormatLux(double lux);
// Ramp colour at position f in [0, 1] (clipped).
Rgb8 FalseColourRamp(double fraction);

// The range and ticks for a raster of illuminance (values in lux per
// channel; Y is used). InvalidArgument for bad options.
StatusOr<FalseColourLegend> ComputeFalseColourLegend(const RasterImage& illuminance,
                                                     const FalseColourOptions& options);

struct FalseColourImage {
  Image image;  // View (raster width) + legend panel to its right.
  FalseColourLegend legend;
  int view_width_px = 0;
};

StatusOr<FalseColourImage> RenderFalseColour(const RasterImage& illuminance,
                                             const FalseColourOptions& options);
// Rasterises solution.leaf_irradiance() from `camera` and renders it.
StatusOr<FalseColourImage> RenderFalseColour(const RadiositySolution& solution,
                                             const Camera& camera,
                                             const RasterOptions& raster_options,
                                             const FalseColourOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_FALSE_COLOUR_H_
