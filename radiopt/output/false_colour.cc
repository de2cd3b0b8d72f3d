#include "radiopt/output/false_colour.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "radiopt/base/format.h"
#include "radiopt/base/option_check.h"

namespace radiopt {
namespace {

// 5×7 glyphs, one byte per row, bit 4 = leftmost column. Only what the
// labels need: digits, '.', 'l', 'x' and space.
struct Glyph {
  char c;
  std::array<uint8_t, 7> rows;
};
constexpr Glyph kGlyphs[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {'l', {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'x', {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},
};
constexpr int kFontScale = 2;
constexpr int kAdvancePx = 6 * kFontScale;
constexpr int kGlyphHeightPx = 7 * kFontScale;

void DrawGlyphText(const std::string& text, int x, int y_top, const Rgb8& colour, Image* image) {
  for (char c : text) {
    for (const Glyph& g : kGlyphs) {
      if (g.c != c) continue;
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (g.rows[row] & (0x10 >> col))
            for (int dy = 0; dy < kFontScale; ++dy)
              for (int dx = 0; dx < kFontScale; ++dx)
                image->SetClipped(x + col * kFontScale + dx, y_top + row * kFontScale + dy, colour);
    }
    x += kAdvancePx;
  }
}

double ScalePosition(double lux, const FalseColourLegend& legend) {
  const double span_lin = legend.max_lux - legend.min_lux;
  double f = 0.0;
  if (legend.scale == FalseColourScale::kLog) {
    const double span = std::log10(legend.max_lux / legend.min_lux);
    f = lux > 0.0 && span > 0.0 ? std::log10(lux / legend.min_lux) / span : 0.0;
  } else {
    f = span_lin > 0.0 ? (lux - legend.min_lux) / span_lin : 0.0;
  }
  return std::clamp(std::isnan(f) ? 0.0 : f, 0.0, 1.0);
}

}  // namespace

const char* ToString(FalseColourScale scale) {
  return scale == FalseColourScale::kLinear ? "linear" : "log";
}

StatusOr<FalseColourScale> ParseFalseColourScale(const std::string& text) {
  if (text == "linear") return FalseColourScale::kLinear;
  if (text == "log") return FalseColourScale::kLog;
  return InvalidArgumentError("false colour scale '" + text + "': must be 'linear' or 'log'");
}

Status FalseColourOptions::Validate() const {
  OptionCheck check("FalseColourOptions");
  const bool fixed = min_lux != 0.0 || max_lux != 0.0;
  check.Require(!fixed || (std::isfinite(min_lux) && std::isfinite(max_lux) && min_lux > 0.0 &&
                           max_lux > min_lux),
                "min_lux", min_lux,
                "0 together with max_lux = 0 (data range), or finite, > 0 and < max_lux = " +
                    FormatNumber(max_lux));
  check.InRange("tick_count", tick_count, 2, 20);
  check.InRange("log_max_decades", log_max_decades, 0.5, 12);
  return check.ToStatus();
}

std::vector<double> FalseColourTicks(double min_lux, double max_lux, FalseColourScale scale,
                                     int tick_count) {
  std::vector<double> ticks(std::max(tick_count, 2));
  const int n = static_cast<int>(ticks.size());
  for (int k = 0; k < n; ++k) {
    const double f = static_cast<double>(k) / (n - 1);
    ticks[k] = scale == FalseColourScale::kLog && min_lux > 0.0
                   ? min_lux * std::pow(max_lux / min_lux, f)
                   : min_lux + f * (max_lux - min_lux);
  }
  ticks.front() = min_lux;  // Exactly, not through pow.
  ticks.back() = max_lux;
  return ticks;
}

std::string FormatLux(double lux) {
  if (!(lux > 0.0) || !std::isfinite(lux)) return "0 lx";
  const int decimals = std::clamp(2 - static_cast<int>(std::floor(std::log10(lux))), 0, 8);
  return FormatFixed(lux, decimals) + " lx";
}

Rgb8 FalseColourRamp(double fraction) {
  static constexpr double kStops[5][3] = {
      {0, 0, 255}, {0, 255, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}};
  const double f = std::clamp(std::isnan(fraction) ? 0.0 : fraction, 0.0, 1.0) * 4.0;
  const int i = std::min(static_cast<int>(f), 3);
  const double t = f - i;
  Rgb8 c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<uint8_t>(std::lround(kStops[i][k] + t * (kStops[i + 1][k] - kStops[i][k])));
  return c;
}

StatusOr<FalseColourLegend> ComputeFalseColourLegend(const RasterImage& illuminance,
                                                     const FalseColourOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  FalseColourLegend legend;
  legend.scale = options.scale;
  if (options.max_lux > 0.0) {
    legend.min_lux = options.min_lux;
    legend.max_lux = options.max_lux;
  } else {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (size_t i = 0; i < illuminance.leaf_slot.size(); ++i) {
      if (illuminance.leaf_slot[i] < 0) continue;
      const double y = Luminance(illuminance.value[i].cast<double>());
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    if (!(hi > 0.0)) {  // Nothing visible or all black: a unit scale.
      lo = 0.0;
      hi = 1.0;
    }
    legend.min_lux = std::max(lo, 0.0);
    legend.max_lux = hi;
    if (options.scale == FalseColourScale::kLog)
      legend.min_lux = std::max(legend.min_lux, hi * std::pow(10.0, -options.log_max_decades));
    if (!(legend.max_lux > legend.min_lux)) {
      // A uniform view: widen around the value so that it sits mid-scale.
      legend.min_lux = hi * 0.5;
      legend.max_lux = hi * 2.0;
    }
  }
  legend.ticks_lux =
      FalseColourTicks(legend.min_lux, legend.max_lux, legend.scale, options.tick_count);
  for (double t : legend.ticks_lux) legend.labels.push_back(FormatLux(t));
  return legend;
}

StatusOr<FalseColourImage> RenderFalseColour(const RasterImage& illuminance,
                                             const FalseColourOptions& options) {
  RADIOPT_ASSIGN_OR_RETURN(FalseColourLegend legend,
                           ComputeFalseColourLegend(illuminance, options));
  size_t longest = 0;
  for (const std::string& l : legend.labels) longest = std::max(longest, l.size());
  constexpr int kMarginPx = 10, kBarWidthPx = 20, kTickPx = 6;
  const int legend_width =
      kMarginPx + kBarWidthPx + kTickPx + 4 + static_cast<int>(longest) * kAdvancePx + kMarginPx;
  const int w = illuminance.width_px, h = illuminance.height_px;
  FalseColourImage out;
  out.view_width_px = w;
  out.image = Image(w + legend_width, std::max(h, 4 * kGlyphHeightPx), options.background);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (illuminance.covered(x, y))
        out.image.Set(
            x, y,
            FalseColourRamp(ScalePosition(
                Luminance(illuminance.value[illuminance.index(x, y)].cast<double>()), legend)));

  // Colour bar: maximum at the top.
  const int top = kGlyphHeightPx, bottom = out.image.height_px() - 1 - kGlyphHeightPx;
  const int bar_x = w + kMarginPx;
  for (int y = top; y <= bottom; ++y) {
    const double f = bottom > top ? static_cast<double>(bottom - y) / (bottom - top) : 0.0;
    for (int x = bar_x; x < bar_x + kBarWidthPx; ++x) out.image.Set(x, y, FalseColourRamp(f));
  }
  const int n = static_cast<int>(legend.ticks_lux.size());
  for (int k = 0; k < n; ++k) {
    const double f = static_cast<double>(k) / (n - 1);
    const int y = static_cast<int>(std::lround(bottom - f * (bottom - top)));
    for (int x = bar_x + kBarWidthPx; x < bar_x + kBarWidthPx + kTickPx; ++x)
      out.image.SetClipped(x, y, options.text);
    DrawGlyphText(legend.labels[k], bar_x + kBarWidthPx + kTickPx + 4, y - kGlyphHeightPx / 2,
                  options.text, &out.image);
  }
  out.legend = std::move(legend);
  return out;
}

StatusOr<FalseColourImage> RenderFalseColour(const RadiositySolution& solution,
                                             const Camera& camera,
                                             const RasterOptions& raster_options,
                                             const FalseColourOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  RADIOPT_ASSIGN_OR_RETURN(RasterImage raster, RasterizeLeaves(solution, solution.leaf_irradiance(),
                                                               camera, raster_options));
  return RenderFalseColour(raster, options);
}

}  // namespace radiopt
