#include "radiopt/output/grid_picture.h"

#include <gtest/gtest.h>

#include "radiopt/output/false_colour.h"

namespace radiopt {
namespace {

// A 4 x 3 grid of 0.5 m cells, values 100 .. 400 lx rising with x, one
// cell (3, 2) outside the area.
GridResult RampGrid() {
  GridResult r;
  Grid& g = r.grid;
  g.name = "Task";
  g.nx = 4;
  g.nz = 3;
  g.spacing_u_m = g.spacing_v_m = 0.5;
  for (int iz = 0; iz < 3; ++iz) {
    for (int ix = 0; ix < 4; ++ix) {
      if (ix == 3 && iz == 2) continue;
      CalculationPoint p;
      p.position_m = Vec3(0.25 + 0.5 * ix, 0.75, 0.25 + 0.5 * iz);
      g.points.push_back(p);
      g.cell.push_back(ix + 4 * iz);
      r.illuminance_lux.push_back(100.0 * (ix + 1));
      r.direct_illuminance_lux.push_back(0.0);
    }
  }
  r.statistics = ComputeGridStatistics(r.illuminance_lux);
  return r;
}

TEST(GridPicture, IsoluxSteps) {
  EXPECT_EQ(IsoluxStepLux(0, 600), 100);
  EXPECT_EQ(IsoluxStepLux(0, 500), 100);
  EXPECT_EQ(IsoluxStepLux(0, 60), 10);
  EXPECT_EQ(IsoluxStepLux(100, 1300), 200);
  EXPECT_EQ(IsoluxStepLux(2000, 2300), 50);
  EXPECT_EQ(IsoluxStepLux(500, 500), 100) << "flat: max/6";
}

TEST(GridPicture, ColoursIsoluxLinesAndText) {
  GridPictureOptions options;
  options.plan_size_px = 400;
  StatusOr<Image> image = RenderGridPicture(RampGrid(), options);
  ASSERT_TRUE(image.ok()) << image.status();
  // 2 x 1.5 m plan at 200 px/m from an 8 px margin.
  const int margin = 8;
  // Values interpolate bilinearly between cell centres (100 px apart):
  // along x, E = 100 (1 + u) lx with u = (px + 0.5)/100 − 0.5, clamped to
  // [0, 3]; left of column 0's centre it stays 100 lx. Steps of 50 lx over
  // 100..400 lx: the colours run from 100 lx (blue) to 400 lx (red).
  EXPECT_EQ(image->Get(margin + 30, margin + 60), FalseColourRamp(0.0));
  EXPECT_EQ(image->Get(margin + 260, margin + 140),
            FalseColourRamp((100.0 * (1.0 + (260.5 / 100.0 - 0.5)) - 100.0) / 300.0));
  // Cell (3, 2) is outside: grey.
  EXPECT_EQ(image->Get(margin + 350, margin + 250), (Rgb8{128, 128, 128}));
  // Isolux every 50 lx: 200 lx is crossed between px 149 (199.5 lx) and
  // 150 (200.5 lx); one line pixel per level on a row (rows 0 and 1 are
  // whole): 150, 200, ..., 400 lx (reached at column 3's centre).
  EXPECT_EQ(image->Get(margin + 149, margin + 140), (Rgb8{0, 0, 0}));
  int black_on_row = 0;
  for (int x = margin; x < margin + 400; ++x)
    if (image->Get(x, margin + 140) == (Rgb8{0, 0, 0})) ++black_on_row;
  EXPECT_EQ(black_on_row, 6) << "lines at 150, 200, ..., 400 lx";
  // The statistics below the plan: dark text pixels on the white panel.
  int text = 0;
  for (int y = margin + 300 + margin; y < image->height_px(); ++y)
    for (int x = 0; x < image->width_px(); ++x) text += image->Get(x, y) == (Rgb8{0, 0, 0});
  EXPECT_GT(text, 200);
  GridResult broken = RampGrid();
  broken.illuminance_lux.pop_back();
  EXPECT_FALSE(RenderGridPicture(broken, options).ok());
  options.plan_size_px = 10;
  EXPECT_FALSE(RenderGridPicture(RampGrid(), options).ok());
}

}  // namespace
}  // namespace radiopt
