#include "radiopt/output/grid_picture.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>
#include <utility>

#include "radiopt/base/format.h"
#include "radiopt/base/option_check.h"
#include "radiopt/output/false_colour.h"

namespace radiopt {
namespace {

constexpr int kTextScale = 2;
constexpr int kLineHeightPx = 9 * kTextScale;
constexpr int kMarginPx = 8;
constexpr Rgb8 kOutside = {128, 128, 128};
constexpr Rgb8 kIsolux = {0, 0, 0};
constexpr Rgb8 kPanel = {255, 255, 255};
constexpr Rgb8 kText = {0, 0, 0};

// stb_easy_font's quads, scaled and filled.
void DrawEasyFontText(const std::string& text, int x, int y, const Rgb8& colour, Image* image) {
  std::vector<char> buffer(64 * 1024);
  std::string copy = text;
  const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    const float* v = reinterpret_cast<const float*>(buffer.data() + q * 4 * 16);
    // Vertices 0 and 2 are opposite corners (x, y, z, colour: 16 bytes each).
    const float x0 = v[0], y0 = v[1], x1 = v[8], y1 = v[9];
    for (int py = static_cast<int>(std::lround(y0 * kTextScale));
         py < static_cast<int>(std::lround(y1 * kTextScale)); ++py)
      for (int px = static_cast<int>(std::lround(x0 * kTextScale));
           px < static_cast<int>(std::lround(x1 * kTextScale)); ++px)
        image->SetClipped(x + px, y + py, colour);
  }
}

}  // namespace

Status GridPictureOptions::Validate() const {
  return OptionCheck("GridPictureOptions")
      .InRange("plan_size_px", plan_size_px, 64, 4096)
      .ToStatus();
}

double IsoluxStepLux(double min_lux, double max_lux) {
  double span = max_lux - min_lux;
  if (!(span > 1e-3 * max_lux)) span = max_lux;
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double rough = span / 6.0;
  const double decade = std::pow(10.0, std::floor(std::log10(rough)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * decade >= rough) return m * decade;
  return 10.0 * decade;
}

StatusOr<Image> RenderGridPicture(const GridResult& result, const GridPictureOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  const Grid& grid = result.grid;
  if (result.illuminance_lux.size() != grid.points.size() ||
      grid.cell.size() != grid.points.size() || grid.nx < 1 || grid.nz < 1)
    return InvalidArgumentError("grid '" + grid.name + "': values do not match its points");
  const int nx = grid.nx, nz = grid.nz;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> cell(static_cast<size_t>(nx) * nz, nan);
  for (size_t i = 0; i < grid.points.size(); ++i) cell[grid.cell[i]] = result.illuminance_lux[i];
  const double width_m = nx * grid.spacing_u_m, height_m = nz * grid.spacing_v_m;
  const double px_per_m = options.plan_size_px / std::max(width_m, height_m);
  const int plan_w = std::max(1, static_cast<int>(std::lround(width_m * px_per_m)));
  const int plan_h = std::max(1, static_cast<int>(std::lround(height_m * px_per_m)));
  const GridStatistics& s = result.statistics;
  const double step = IsoluxStepLux(s.min_lux, s.max_lux);
  // The colours span whole isolux steps around the values.
  const double bottom = std::floor(s.min_lux / step) * step;
  const double top = std::max(std::ceil(s.max_lux / step) * step, bottom + step);
  const std::vector<std::string> lines = {
      grid.name + "  Em " + FormatFixed(s.mean_lux, 0) + " lx  Emin " + FormatFixed(s.min_lux, 0) +
          " lx  Emax " + FormatFixed(s.max_lux, 0) + " lx  U0 " + FormatFixed(s.u0, 2) + "  Ud " +
          FormatFixed(s.ud, 2),
      std::to_string(s.points) + " points (" + std::to_string(nx) + " x " + std::to_string(nz) +
          "), spacing " + FormatFixed(grid.spacing_m(), 2) + " m, isolux every " + FormatLux(step),
      "colour " + FormatLux(bottom) + " (blue) to " + FormatLux(top) +
          " (red); as installed, no maintenance factor"};
  int text_w = 0;
  for (const std::string& line : lines) {
    std::string copy = line;
    text_w = std::max(text_w, stb_easy_font_width(copy.data()) * kTextScale);
  }
  const int image_w = std::max(plan_w, text_w) + 2 * kMarginPx;
  const int image_h =
      plan_h + 2 * kMarginPx + static_cast<int>(lines.size()) * kLineHeightPx + kMarginPx;
  Image image(image_w, image_h, kPanel);
  // Value at a pixel: bilinear between cell centres; vertical grids have v
  // up, so their rows are flipped.
  const bool flip = grid.type != GridType::kHorizontal;
  std::vector<double> field(static_cast<size_t>(plan_w) * plan_h, nan);
  for (int py = 0; py < plan_h; ++py) {
    for (int px = 0; px < plan_w; ++px) {
      const double u = (px + 0.5) / plan_w * nx - 0.5;
      const double row = (py + 0.5) / plan_h * nz - 0.5;
      const double v = flip ? nz - 1 - row : row;
      const int iu = static_cast<int>(std::floor(u + 0.5)),
                iv = static_cast<int>(std::floor(v + 0.5));
      if (std::isnan(cell[std::clamp(iv, 0, nz - 1) * nx + std::clamp(iu, 0, nx - 1)])) continue;
      const double cu = std::clamp(u, 0.0, nx - 1.0), cv = std::clamp(v, 0.0, nz - 1.0);
      const int u0 = std::min(static_cast<int>(cu), nx - 1),
                v0 = std::min(static_cast<int>(cv), nz - 1);
      const int u1 = std::min(u0 + 1, nx - 1), v1 = std::min(v0 + 1, nz - 1);
      const double fu = cu - u0, fv = cv - v0;
      double sum = 0.0, weight = 0.0;
      for (const auto& [cu_i, cv_i, w] : {std::tuple<int, int, double>{u0, v0, (1 - fu) * (1 - fv)},
                                          {u1, v0, fu * (1 - fv)},
                                          {u0, v1, (1 - fu) * fv},
                                          {u1, v1, fu * fv}}) {
        const double value = cell[cv_i * nx + cu_i];
        if (std::isnan(value) || w == 0.0) continue;
        sum += w * value;
        weight += w;
      }
      if (weight > 0.0) field[py * plan_w + px] = sum / weight;
    }
  }
  for (int py = 0; py < plan_h; ++py) {
    for (int px = 0; px < plan_w; ++px) {
      const double value = field[py * plan_w + px];
      Rgb8 colour =
          std::isnan(value) ? kOutside : FalseColourRamp((value - bottom) / (top - bottom));
      if (!std::isnan(value)) {
        // On an isolux line where the level band changes to the right or below.
        const int band = static_cast<int>(std::floor(value / step));
        for (const auto& [dx, dy] : {std::pair<int, int>{1, 0}, {0, 1}}) {
          if (px + dx >= plan_w || py + dy >= plan_h) continue;
          const double next = field[(py + dy) * plan_w + px + dx];
          if (!std::isnan(next) && static_cast<int>(std::floor(next / step)) != band)
            colour = kIsolux;
        }
      }
      image.Set(kMarginPx + px, kMarginPx + py, colour);
    }
  }
  // Cell centres as small dots, so the grid's raster is visible.
  for (size_t i = 0; i < grid.points.size(); ++i) {
    const int ix = grid.cell[i] % nx, iz = grid.cell[i] / nx;
    const int row = flip ? nz - 1 - iz : iz;
    const int cx = kMarginPx + static_cast<int>((ix + 0.5) / nx * plan_w);
    const int cy = kMarginPx + static_cast<int>((row + 0.5) / nz * plan_h);
    image.SetClipped(cx, cy, kIsolux);
  }
  const int text_y = plan_h + 2 * kMarginPx;
  for (size_t k = 0; k < lines.size(); ++k)
    DrawEasyFontText(lines[k], kMarginPx, text_y + static_cast<int>(k) * kLineHeightPx, kText,
                     &image);
  return image;
}

StatusOr<std::vector<std::string>> WriteGridPictures(const std::vector<GridResult>& results,
                                                     const std::string& directory,
                                                     const GridPictureOptions& options) {
  std::vector<std::string> paths;
  for (const GridResult& r : results) {
    RADIOPT_ASSIGN_OR_RETURN(Image image, RenderGridPicture(r, options));
    std::string name = r.grid.name;
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    const std::string path = directory + "/grid_" + name + ".png";
    RADIOPT_RETURN_IF_ERROR(WritePng(image, path));
    paths.push_back(path);
  }
  return paths;
}

}  // namespace radiopt
