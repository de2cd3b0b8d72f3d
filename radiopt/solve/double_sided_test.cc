// Double-sided surfaces: a Surface and its reversed twin must act
// as one opaque sheet that is lit, reflects and emits on both sides.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "radiopt/solve/internal/test_box.h"
#include "radiopt/solve/internal/test_surface_stats.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

std::vector<Triangle> Quad(const Vec3& o, const Vec3& u, const Vec3& v) {
  return {Triangle{o, o + u, o + u + v}, Triangle{o, o + u + v, o + v}};
}

// The six faces of the box [lo, hi], fronts facing out, each double-sided:
// "<name>_<face>" outside and "<name>_<face> (back)" inside.
void AddDoubleSidedBox(SceneBuilder* b, const std::string& name, int material, const Vec3& lo,
                       const Vec3& hi) {
  const Vec3 size = hi - lo;
  for (const BoxFace& f : InwardBoxFaces(size)) {
    // InwardBoxFaces' u × v points in; v × u points out.
    b->AddDoubleSidedSurface(name + "_" + f.name, material, Quad(lo + f.o, f.v, f.u));
  }
}

// A lit 4 x 3 x 4 m room with a closed double-sided box inside it, either
// floating or standing on the floor (its bottom face in the floor's plane).
Scene RoomWithBox(bool on_floor) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.7));
  const int lamp = b.AddMaterial("lamp", Rgb::Constant(0.5), Rgb::Constant(300.0));
  for (const BoxFace& f : InwardBoxFaces(Vec3(4, 3, 4))) b.AddQuad(f.name, grey, f.o, f.u, f.v);
  b.AddQuad("Lamp", lamp, Vec3(1.5, 2.99, 1.5), Vec3(1, 0, 0), Vec3(0, 0, 1));
  const double y0 = on_floor ? 0.0 : 0.5;
  AddDoubleSidedBox(&b, "Box", grey, Vec3(1.2, y0, 1.2), Vec3(2.8, y0 + 0.8, 2.8));
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

double MeanOver(const std::vector<SurfaceStatistics>& stats, const std::string& suffix,
                bool inside) {
  double flux = 0.0, area = 0.0;
  for (const SurfaceStatistics& s : stats) {
    if (s.name.rfind("Box_", 0) != 0) continue;
    const bool back = s.name.size() > 7 && s.name.compare(s.name.size() - 7, 7, " (back)") == 0;
    if (back != inside) continue;
    if (!suffix.empty() && s.name.find(suffix) == std::string::npos) continue;
    flux += s.mean_illuminance_lux * s.area_m2;
    area += s.area_m2;
  }
  return flux / area;
}

void ExpectInsideDark(bool on_floor) {
  const Scene scene = RoomWithBox(on_floor);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  const double outside = MeanOver(stats, "", /*inside=*/false);
  const double inside = MeanOver(stats, "", /*inside=*/true);
  double worst_inside = 0.0;
  std::string worst;
  for (const SurfaceStatistics& s : stats) {
    if (s.name.rfind("Box_", 0) == 0 && s.name.find(" (back)") != std::string::npos &&
        s.max_illuminance_lux > worst_inside) {
      worst_inside = s.max_illuminance_lux;
      worst = s.name;
    }
  }
  std::cout << "[ numbers  ] box " << (on_floor ? "on the floor" : "floating") << ": outside mean "
            << outside << " lx, inside mean " << inside << " lx, brightest inside leaf "
            << worst_inside << " lx on " << worst << "\n";
  EXPECT_GT(outside, 10.0);
  EXPECT_LT(inside, 1e-3 * outside);
  EXPECT_LT(worst_inside, 1e-3 * outside) << worst;
}

TEST(DoubleSided, ClosedFloatingBoxStaysDarkInside) { ExpectInsideDark(/*on_floor=*/false); }

TEST(DoubleSided, ClosedBoxStandingOnTheFloorStaysDarkInside) {
  ExpectInsideDark(/*on_floor=*/true);
}

// A double-sided emitting panel hanging in a closed grey room emits from
// both sides: each side's exitance reaches the room, absorbed = emitted.
TEST(DoubleSided, PanelEmitsAndReflectsOnBothSides) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  const int lamp = b.AddMaterial("lamp", Rgb::Constant(0.5), Rgb::Constant(100.0));
  for (const BoxFace& f : InwardBoxFaces(Vec3(3, 3, 3))) b.AddQuad(f.name, grey, f.o, f.u, f.v);
  b.AddDoubleSidedSurface("Panel", lamp, Quad(Vec3(1, 1.5, 1), Vec3(0, 0, 1), Vec3(1, 0, 0)));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  // Two sides of 1 m² at exitance π·100 lm/m².
  EXPECT_NEAR(scene->EmittedFluxLm(), 2 * kPi * 100.0, 1e-9);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  // Within 0.5 %: the row normalisation (transport.h) counts the view of
  // the ceiling behind the panel as unoccluded, which makes the room absorb
  // 0.16 % more than is emitted here (as with any single-sided occluder).
  EXPECT_NEAR(solution->AbsorbedFluxLm(), scene->EmittedFluxLm(), 5e-3 * scene->EmittedFluxLm())
      << summary.FullReport();
  // Symmetric room: floor and ceiling see the two sides alike.
  const double floor = Stats(stats, "Floor").mean_illuminance_lux;
  const double ceiling = Stats(stats, "Ceiling").mean_illuminance_lux;
  EXPECT_GT(floor, 10.0);
  EXPECT_NEAR(floor, ceiling, 0.02 * floor);
  // Both sides receive the room's reflected light.
  EXPECT_GT(Stats(stats, "Panel").mean_illuminance_lux, 1.0);
  EXPECT_NEAR(Stats(stats, "Panel").mean_illuminance_lux,
              Stats(stats, "Panel (back)").mean_illuminance_lux,
              0.03 * Stats(stats, "Panel").mean_illuminance_lux);
}

}  // namespace
}  // namespace radiopt
