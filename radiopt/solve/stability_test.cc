// The engine's stability suite: stiff and extreme scenes with a
// closed-form answer. Each test prints the numbers it measured on one
// "[ numbers  ]" line and records them as test properties (they go into
// the gtest XML report), so the README table can be regenerated with
//   build/<dir>/radiopt/solve/solve_test --gtest_filter='Stability*'
//
// Cases: reflectance 0.999 in closed boxes (a furnace per leaf, a lamp and
// a light inside with absorbed = emitted); a black room; 1e-6 .. 1e7 lux in
// one scene; spot exponents 0 and 10 000; a 1 mm² patch over a 100 m floor;
// coplanar overlapping and nearly coincident (1e-6 m) surfaces; sliver
// triangles of aspect ratio 1e-4 .. 1e-6.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "radiopt/base/internal/test_numbers.h"
#include "radiopt/hierarchy/analytic_form_factors.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/internal/test_box.h"
#include "radiopt/solve/internal/test_surface_stats.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

using testing_internal::Numbers;

// What RefinementOptions (links.h) documents for its default
// bf_threshold_relative of 1e-4: surface means within about 2 % of a dense
// reference. Comparisons of default-settings solves use it.
constexpr double kDefaultAccuracy = 0.02;

double RelativeError(double value, double expected) {
  return std::abs(value - expected) / std::abs(expected);
}

// Every per-leaf output of a solution is finite and no radiosity or
// illuminance is negative; returns a description of the first offender.
std::string CheckLeavesFiniteAndNonNegative(const RadiositySolution& solution) {
  const Eigen::MatrixX3d* arrays[] = {&solution.leaf_radiosity(), &solution.leaf_irradiance(),
                                      &solution.leaf_direct_irradiance()};
  const char* names[] = {"radiosity", "irradiance", "direct irradiance"};
  for (int a = 0; a < 3; ++a) {
    const Eigen::MatrixX3d& m = *arrays[a];
    for (int i = 0; i < m.rows(); ++i) {
      for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(m(i, c)) || m(i, c) < 0.0) {
          std::ostringstream os;
          os << names[a] << " of leaf slot " << i << " channel " << c << " is " << m(i, c);
          return os.str();
        }
      }
    }
  }
  return "";
}

// Five triangles covering the parallelogram o, o+u, o+u+v, o+v (front along
// u × v) with two slivers whose shortest altitude is ~`aspect` × their
// longest edge: a cap (A, B, M) over edge AB with M = A + u/2 + aspect v,
// a needle (M, B, N) with N = B + aspect v, and three ordinary triangles.
std::vector<Triangle> SliverQuad(const Vec3& o, const Vec3& u, const Vec3& v, double aspect) {
  const Vec3 a = o, b = o + u, c = o + u + v, d = o + v;
  const Vec3 m = o + 0.5 * u + aspect * v, n = b + aspect * v;
  return {{a, b, m}, {m, b, n}, {m, n, c}, {m, c, d}, {m, d, a}};
}

// The quad o, o+u, o+u+v, o+v split into k × k quads (2 k² triangles).
std::vector<Triangle> GridQuad(const Vec3& o, const Vec3& u, const Vec3& v, int k) {
  std::vector<Triangle> t;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      const Vec3 p = o + (u * i + v * j) / k, du = u / k, dv = v / k;
      t.push_back({p, p + du, p + du + dv});
      t.push_back({p, p + du + dv, p + dv});
    }
  }
  return t;
}

// The six inward faces of the box [0, size] as parallelograms (origin, u, v
// with u × v pointing into the box).
// Σ A (1 − ρ) H over the named surfaces' leaves (all when `names` is
// empty), from the per-surface statistics: flux absorbed, lm.
double AbsorbedBy(const RadiositySolution& solution, const std::vector<std::string>& skip) {
  double absorbed = 0.0;
  const Scene& scene = solution.scene();
  for (const SurfaceStatistics& s : ComputeSurfaceStatistics(solution)) {
    if (std::find(skip.begin(), skip.end(), s.name) != skip.end()) continue;
    const Surface& surface = scene.surfaces[scene.FindSurface(s.name)];
    const double rho = Luminance(scene.materials[surface.material].reflectance);
    absorbed += (1.0 - rho) * s.mean_illuminance_lux * s.area_m2;
  }
  return absorbed;
}

// --------------------------------------------------------------------------
// Reflectance 0.999.

// A furnace far from a cube: a 6 × 1 × 0.5 m corridor, each face meshed as
// a grid of 32 triangles, ρ = 0.999 and E = 1 everywhere: every leaf must
// reach B = E / (1 − ρ) = 1000 lm/m², where any error of the transport is
// multiplied by 1000.
TEST(StabilityFurnace, LongCorridorAtReflectance0999ReachesEOverOneMinusRhoPerLeaf) {
  const double rho = 0.999, exitance = 1.0, expected = exitance / (1.0 - rho);
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(rho), Rgb::Constant(exitance / kPi));
  for (const BoxFace& f : InwardBoxFaces(Vec3(6.0, 1.0, 0.5)))
    b.AddSurface(f.name, m, GridQuad(f.o, f.u, f.v, 4));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiosityOptions options;
  options.tolerance_relative = 1e-10;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  // The default is clustered, non-flat clusters included; this exercises it.
  EXPECT_GT(summary.cluster_links, 0) << summary.FullReport();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  const Eigen::VectorXd bl = solution->leaf_radiosity().col(0);
  Numbers numbers("furnace corridor rho=0.999");
  numbers.Add("leaves", summary.leaves);
  numbers.Add("B_min", bl.minCoeff());
  numbers.Add("B_max", bl.maxCoeff());
  numbers.Add("expected", expected);
  numbers.Add("sweeps", summary.sweeps);
  EXPECT_NEAR(bl.minCoeff(), expected, 1e-3 * expected) << summary.FullReport();
  EXPECT_NEAR(bl.maxCoeff(), expected, 1e-3 * expected) << summary.FullReport();
}

// A closed 2 m box at ρ = 0.999 lit by (a) a 1000 lm point light inside,
// (b) an emitting 0.5 m ceiling tile (also ρ = 0.999). Closed enclosure, one
// reflectance: every radiated lumen lands on a surface, so
//   Σ A H = Φ / (1 − ρ) = 1000 Φ   and   absorbed Σ A (1 − ρ) H = Φ.
class StabilityLitBox : public ::testing::TestWithParam<bool> {};

TEST_P(StabilityLitBox, AbsorbedEqualsEmitted) {
  const bool point_light = GetParam();
  const double rho = 0.999;
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb::Constant(rho));
  double flux_lm = 0.0;
  if (point_light) {
    for (const BoxFace& f : InwardBoxFaces(Vec3(2, 2, 2))) b.AddQuad(f.name, wall, f.o, f.u, f.v);
    flux_lm = 1000.0;
    b.AddPointLight("Bulb", Vec3(0.7, 1.3, 1.1), flux_lm);
  } else {
    const double exitance = 4000.0;  // lm/m² on 0.25 m²: 1000 lm.
    const int lamp = b.AddMaterial("lamp", Rgb::Constant(rho), Rgb::Constant(exitance / kPi));
    AddLampBox(&b, wall, lamp);
    flux_lm = exitance * 0.25;
  }
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_NEAR(scene->EmittedFluxLm(), flux_lm, 1e-9 * flux_lm);
  RadiosityOptions options;
  options.tolerance_relative = 1e-10;
  // At ρ = 0.999 the answer is the transport's Perron mode, which weights
  // the direct light by the operator's left eigenvector: rows exact (the
  // furnace tests) are not enough, the area-weighted columns must be exact
  // too, or the bright, finely refined region near the source carries their
  // error into the absorbed flux (2.9 % short for the point light, 1.5 %
  // for the tile at the default threshold before columns were balanced).
  // Balanced (the default), the default threshold conserves energy to the
  // linear solve's tolerance times 1 / (1 − ρ).
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  double incident = 0.0;
  for (const SurfaceStatistics& s : ComputeSurfaceStatistics(*solution))
    incident += s.mean_illuminance_lux * s.area_m2;
  const double absorbed = solution->AbsorbedFluxLm();
  Numbers numbers(point_light ? "box rho=0.999 point light" : "box rho=0.999 emitting tile");
  numbers.Add("leaves", summary.leaves);
  numbers.Add("sum_HA_lm", incident);
  numbers.Add("expected_sum_HA_lm", flux_lm / (1 - rho));
  numbers.Add("absorbed_lm", absorbed);
  numbers.Add("emitted_lm", flux_lm);
  numbers.Add("absorbed_rel_err", RelativeError(absorbed, flux_lm));
  numbers.Add("sweeps", summary.sweeps);
  numbers.Add("balance_iterations", summary.balance_iterations);
  // A transport that loses a fraction ε of the radiated flux per bounce
  // would show here as ε ρ/(1 − ρ) ≈ 1000 ε.
  EXPECT_TRUE(summary.columns_balanced) << summary.FullReport();
  EXPECT_NEAR(absorbed, flux_lm, 1e-6 * flux_lm) << summary.FullReport();
  EXPECT_NEAR(incident, flux_lm / (1 - rho), 1e-6 * flux_lm / (1 - rho)) << summary.FullReport();
}

INSTANTIATE_TEST_SUITE_P(Sources, StabilityLitBox, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "PointLight" : "EmittingTile");
                         });

// --------------------------------------------------------------------------
// No light anywhere.

TEST(StabilityBlackRoom, EverythingIsFiniteAndZero) {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb(0.6, 0.55, 0.5));
  const int panel = b.AddMaterial("panel", Rgb::Constant(0.2), Rgb::Zero());
  for (const BoxFace& f : InwardBoxFaces(Vec3(4, 2.5, 3))) b.AddQuad(f.name, wall, f.o, f.u, f.v);
  b.AddQuad("Desk", wall, Vec3(1.5, 0.75, 1.0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  b.AddQuad("Panel", panel, Vec3(1.7, 2.45, 1.2), Vec3(0.6, 0, 0), Vec3(0, 0, 0.6));
  b.AddPointLight("Lamp", Vec3(2.0, 2.0, 1.5), 0.0);
  b.AddSpotLight("Spot", Vec3(3.0, 2.4, 2.0), Vec3(-0.5, -1.0, -0.3).normalized(), 8.0, 0.0);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->EmittedFluxLm(), 0.0);

  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  EXPECT_TRUE(std::isfinite(summary.relative_residual)) << summary.FullReport();
  EXPECT_EQ(summary.BriefReport().find("nan"), std::string::npos) << summary.BriefReport();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  EXPECT_EQ(solution->leaf_radiosity().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(solution->leaf_irradiance().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(solution->AbsorbedFluxLm(), 0.0);
  // Nothing to resolve: a black room is not refined.
  EXPECT_EQ(summary.leaves, scene->TriangleCount()) << summary.FullReport();
  for (const SurfaceStatistics& s : ComputeSurfaceStatistics(*solution)) {
    EXPECT_EQ(s.mean_illuminance_lux, 0.0) << s.name;
    EXPECT_EQ(s.max_illuminance_lux, 0.0) << s.name;
    EXPECT_EQ(s.mean_luminance_cd_per_m2, 0.0) << s.name;
  }
  StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
      *solution,
      {{"desk", Vec3(2.0, 0.76, 1.5), Vec3(0, 1, 0)}, {"free", Vec3(1, 1, 1), Vec3(1, 0, 0)}},
      CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  for (const PointIlluminance& p : *points) EXPECT_EQ(p.illuminance_lux(), 0.0) << p.name;

  // Perception of the black room is checked in optimize/stability_test.cc
  // (solve/ may not depend on perception/, which comes after it).
  Numbers numbers("black room");
  numbers.Add("leaves", summary.leaves);
  numbers.Add("residual", summary.relative_residual);
  numbers.Add("sweeps", summary.sweeps);
}

// --------------------------------------------------------------------------
// 1e-6 .. 1e7 lux in one scene.

// Flux a cos^n spot at height h sends onto a centred square of half-width w
// (n < 0: an isotropic point light): the polar integral of I(θ) over the
// solid angle the square subtends, with the inner integral in closed form,
//   ∫_0^Θ Φ (n+1)/(2π) cos^n θ sin θ dθ = Φ/(2π) (1 − cos^{n+1} Θ),
// and the azimuth by the midpoint rule (errors ~1e-10 at 2e5 steps).
double FluxOnCentredSquare(double flux_lm, double n, double h, double w) {
  const int steps = 200000;
  double sum = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double phi = (k + 0.5) * 2 * kPi / steps;
    const double d = w / std::max(std::abs(std::cos(phi)), std::abs(std::sin(phi)));
    const double cos_edge = h / std::sqrt(h * h + d * d);
    sum += n < 0 ? 0.5 * (1 - cos_edge) : (1 - std::pow(cos_edge, n + 1));
  }
  return flux_lm / (2 * kPi) * sum * (2 * kPi / steps);
}

// Two black patches, each under its own cos¹ spot 0.5 m away: one gets 1e7
// lx on its centre, the other 1e-6 lx (a 1e13 range). The spots point in
// opposite directions (down onto the floor patch, up onto the ceiling patch)
// so neither reaches the other's patch; black surfaces reflect nothing.
TEST(StabilityDynamicRange, From1e7DownTo1eMinus6LuxBothEndsMatchClosedForms) {
  const double h = 0.5, w = 0.1, n = 1.0;
  const double bright_lux = 1e7, dim_lux = 1e-6;
  // Centre illuminance I0/h² with I0 = Φ (n+1)/(2π).
  const double bright_flux = bright_lux * h * h * 2 * kPi / (n + 1);
  const double dim_flux = dim_lux * h * h * 2 * kPi / (n + 1);
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Bright", black, Vec3(-w, 0, -w), Vec3(0, 0, 2 * w), Vec3(2 * w, 0, 0));   // Faces up.
  b.AddQuad("Dim", black, Vec3(10 - w, 3, -w), Vec3(2 * w, 0, 0), Vec3(0, 0, 2 * w));  // Down.
  b.AddSpotLight("BrightSpot", Vec3(0, h, 0), Vec3(0, -1, 0), n, bright_flux);
  b.AddSpotLight("DimSpot", Vec3(10, 3 - h, 0), Vec3(0, 1, 0), n, dim_flux);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  const double bright_mean = Stats(stats, "Bright").mean_illuminance_lux;
  const double dim_mean = Stats(stats, "Dim").mean_illuminance_lux;
  const double bright_expected = FluxOnCentredSquare(bright_flux, n, h, w) / (4 * w * w);
  const double dim_expected = FluxOnCentredSquare(dim_flux, n, h, w) / (4 * w * w);
  StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
      *solution,
      {{"bright", Vec3(0, 0, 0), Vec3(0, 1, 0)}, {"dim", Vec3(10, 3, 0), Vec3(0, -1, 0)}},
      CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  const double bright_point = (*points)[0].illuminance_lux(),
               dim_point = (*points)[1].illuminance_lux();

  Numbers numbers("dynamic range");
  numbers.Add("bright_mean_lux", bright_mean);
  numbers.Add("bright_mean_rel_err", RelativeError(bright_mean, bright_expected));
  numbers.Add("dim_mean_lux", dim_mean);
  numbers.Add("dim_mean_rel_err", RelativeError(dim_mean, dim_expected));
  numbers.Add("bright_point_rel_err", RelativeError(bright_point, bright_lux));
  numbers.Add("dim_point_rel_err", RelativeError(dim_point, dim_lux));
  numbers.Add("leaves", summary.leaves);
  EXPECT_GT(dim_mean, 0.0);
  EXPECT_NEAR(bright_mean, bright_expected, 1e-3 * bright_expected) << summary.FullReport();
  EXPECT_NEAR(dim_mean, dim_expected, 1e-3 * dim_expected) << summary.FullReport();
  // Points are evaluated directly from the lights: exact up to rounding.
  EXPECT_NEAR(bright_point, bright_lux, 1e-9 * bright_lux);
  EXPECT_NEAR(dim_point, dim_lux, 1e-9 * dim_lux);
}

// --------------------------------------------------------------------------
// Spot exponents 0 and 10 000.

// A spot 2 m above the centre of a black 20 m floor whose central tile
// (half-width w, about where the beam is half its peak for n = 10 000)
// is a surface of its own: the tile's and the whole floor's flux have
// closed forms, and so have the centre and an off-axis point.
class StabilitySpotExponent : public ::testing::TestWithParam<double> {};

TEST_P(StabilitySpotExponent, TileFloorAndPointsMatchClosedForms) {
  const double n = GetParam(), h = 2.0, flux_lm = 1000.0, half_floor = 10.0;
  // The beam's half-angle at half peak: cos^n θ = 1/2.
  const double half_peak_rad = std::acos(std::pow(0.5, 1.0 / std::max(n, 1.0)));
  const double w = n > 0 ? h * std::tan(half_peak_rad) : 1.0;
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Tile", black, Vec3(-w, 0, -w), Vec3(0, 0, 2 * w), Vec3(2 * w, 0, 0));
  const double f = half_floor;
  // Four rectangles around the tile, all facing up.
  b.AddQuad("AroundX0", black, Vec3(-f, 0, -f), Vec3(0, 0, 2 * f), Vec3(f - w, 0, 0));
  b.AddQuad("AroundX1", black, Vec3(w, 0, -f), Vec3(0, 0, 2 * f), Vec3(f - w, 0, 0));
  b.AddQuad("AroundZ0", black, Vec3(-w, 0, -f), Vec3(0, 0, f - w), Vec3(2 * w, 0, 0));
  b.AddQuad("AroundZ1", black, Vec3(-w, 0, w), Vec3(0, 0, f - w), Vec3(2 * w, 0, 0));
  b.AddSpotLight("Spot", Vec3(0, h, 0), Vec3(0, -1, 0), n, flux_lm);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  double floor_flux = 0.0, tile_flux = 0.0;
  for (const SurfaceStatistics& s : ComputeSurfaceStatistics(*solution)) {
    floor_flux += s.mean_illuminance_lux * s.area_m2;
    if (s.name == "Tile") tile_flux = s.mean_illuminance_lux * s.area_m2;
  }
  const double tile_expected = FluxOnCentredSquare(flux_lm, n, h, w);
  const double floor_expected = FluxOnCentredSquare(flux_lm, n, h, half_floor);
  // Centre: I0 / h²; off axis at the half-peak angle θ: I0 cos^n θ cos θ / r².
  const double i0 = flux_lm * (n + 1) / (2 * kPi);
  const double off_x = w;  // tan θ = w / h.
  const double r2 = h * h + off_x * off_x, c = h / std::sqrt(r2);
  const double off_expected = i0 * std::pow(c, n) * c / r2;
  StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
      *solution,
      {{"centre", Vec3(0, 0, 0), Vec3(0, 1, 0)}, {"off", Vec3(off_x, 0, 0), Vec3(0, 1, 0)}},
      CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  const double centre = (*points)[0].illuminance_lux(), off = (*points)[1].illuminance_lux();

  Numbers numbers("spot n=" + std::to_string(static_cast<int>(n)));
  numbers.Add("tile_half_width_m", w);
  numbers.Add("tile_flux_lm", tile_flux);
  numbers.Add("tile_rel_err", RelativeError(tile_flux, tile_expected));
  numbers.Add("floor_flux_lm", floor_flux);
  numbers.Add("floor_rel_err", RelativeError(floor_flux, floor_expected));
  numbers.Add("centre_lux", centre);
  numbers.Add("centre_rel_err", RelativeError(centre, i0 / (h * h)));
  numbers.Add("off_rel_err", RelativeError(off, off_expected));
  numbers.Add("leaves", summary.leaves);
  numbers.Add("light_links", summary.light_links);
  EXPECT_NEAR(tile_flux, tile_expected, 5e-3 * tile_expected) << summary.FullReport();
  EXPECT_NEAR(floor_flux, floor_expected, 5e-3 * floor_expected) << summary.FullReport();
  EXPECT_NEAR(centre, i0 / (h * h), 1e-9 * i0 / (h * h));
  EXPECT_NEAR(off, off_expected, 1e-9 * off_expected);
}

INSTANTIATE_TEST_SUITE_P(Extremes, StabilitySpotExponent, ::testing::Values(0.0, 10000.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "N" + std::to_string(static_cast<int>(info.param));
                         });

// --------------------------------------------------------------------------
// A 1 mm² patch and a 100 m floor.

// The patch, 1 m above the centre of a 100 m × 100 m floor and facing it,
// sees the floor with the Howell B-3 factor F = 4 F_B3(50, 50, 1) ≈ 0.9998.
TEST(StabilityScale, MillimetrePatchOverHundredMetreFloorFormFactor) {
  const double s = 1e-3, h = 1.0, half = 50.0;
  const Vec3 po(-0.5 * s, h, -0.5 * s);
  // Patch facing down: u × v = −Y.
  const Triangle patch[2] = {{po, po + Vec3(s, 0, 0), po + Vec3(s, 0, s)},
                             {po, po + Vec3(s, 0, s), po + Vec3(0, 0, s)}};
  const Vec3 fo(-half, 0, -half);
  const Triangle floor[2] = {{fo, fo + Vec3(0, 0, 2 * half), fo + Vec3(2 * half, 0, 2 * half)},
                             {fo, fo + Vec3(2 * half, 0, 2 * half), fo + Vec3(2 * half, 0, 0)}};
  ASSERT_LT(patch[0].Normal().y(), 0.0);
  ASSERT_GT(floor[0].Normal().y(), 0.0);
  const double expected = 4.0 * PointToParallelRectangleFormFactor(half, half, h);
  double patch_to_floor = 0.0, floor_to_patch_times_area = 0.0;
  for (const Triangle& p : patch) {
    for (const Triangle& f : floor) {
      const double pf = TriangleToTriangleFormFactor(p, f, 7);
      const double fp = TriangleToTriangleFormFactor(f, p, 7);
      EXPECT_TRUE(std::isfinite(pf) && pf >= 0.0 && pf <= 1.0) << pf;
      EXPECT_TRUE(std::isfinite(fp) && fp >= 0.0 && fp <= 1.0) << fp;
      patch_to_floor += pf * p.AreaM2();
      floor_to_patch_times_area += fp * f.AreaM2();
    }
  }
  patch_to_floor /= s * s;
  // Reciprocity: A_floor F_floor,patch = A_patch F_patch,floor. The floor's
  // 7-point rule spans 50 m per triangle, so this is the unrefined
  // element-level answer the hierarchy must improve on (checked below).
  const double reciprocal = floor_to_patch_times_area / (s * s);
  Numbers numbers("1 mm2 patch over 100 m floor (form factors)");
  numbers.Add("F_patch_floor", patch_to_floor);
  numbers.Add("F_expected", expected);
  numbers.Add("rel_err", RelativeError(patch_to_floor, expected));
  numbers.Add("root_level_reciprocal", reciprocal);
  // The patch spans 1e-3 of the distance: F varies by ~1e-6 across it.
  EXPECT_NEAR(patch_to_floor, expected, 1e-6 * expected);
  EXPECT_TRUE(std::isfinite(reciprocal));
}

// The same pair through the solver, both ways: (a) the floor emits, the
// patch receives H = E F; (b) the patch emits 1 lm, the floor receives
// Φ F in total, and under the patch H = E_patch F(point -> patch).
class StabilityScaleSolve : public ::testing::TestWithParam<bool> {};

TEST_P(StabilityScaleSolve, BothDirectionsMatchTheClosedForm) {
  const bool floor_emits = GetParam();
  const double s = 1e-3, h = 1.0, half = 50.0;
  const double floor_exitance = 100.0, patch_exitance = 1.0 / (s * s);  // 1 lm from the patch.
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  const int floor_m =
      floor_emits ? b.AddMaterial("glow", Rgb::Zero(), Rgb::Constant(floor_exitance / kPi)) : black;
  const int patch_m =
      floor_emits ? black : b.AddMaterial("glow", Rgb::Zero(), Rgb::Constant(patch_exitance / kPi));
  b.AddQuad("Floor", floor_m, Vec3(-half, 0, -half), Vec3(0, 0, 2 * half), Vec3(2 * half, 0, 0));
  b.AddQuad("Patch", patch_m, Vec3(-0.5 * s, h, -0.5 * s), Vec3(s, 0, 0), Vec3(0, 0, s));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  const double f = 4.0 * PointToParallelRectangleFormFactor(half, half, h);
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  Numbers numbers(floor_emits ? "1 mm2 patch lit by 100 m floor"
                              : "100 m floor lit by 1 mm2 patch");
  numbers.Add("leaves", summary.leaves);
  numbers.Add("links", static_cast<double>(summary.links));
  if (floor_emits) {
    const double patch_lux = Stats(stats, "Patch").mean_illuminance_lux;
    numbers.Add("patch_lux", patch_lux);
    numbers.Add("rel_err", RelativeError(patch_lux, floor_exitance * f));
    EXPECT_NEAR(patch_lux, floor_exitance * f, 1e-4 * floor_exitance * f) << summary.FullReport();
  } else {
    const SurfaceStatistics& fl = Stats(stats, "Floor");
    const double floor_flux = fl.mean_illuminance_lux * fl.area_m2;
    StatusOr<std::vector<PointIlluminance>> points = ComputePointIlluminance(
        *solution, {{"under", Vec3(0, 0, 0), Vec3(0, 1, 0)}}, CalculationPointOptions());
    ASSERT_TRUE(points.ok()) << points.status();
    const double under = (*points)[0].illuminance_lux();
    const double under_expected =
        patch_exitance * 4.0 * PointToParallelRectangleFormFactor(s / 2, s / 2, h);
    numbers.Add("floor_flux_lm", floor_flux);
    numbers.Add("rel_err", RelativeError(floor_flux, f));
    numbers.Add("under_lux", under);
    numbers.Add("under_rel_err", RelativeError(under, under_expected));
    numbers.Add("floor_max_lux", fl.max_illuminance_lux);
    EXPECT_NEAR(floor_flux, f, 5e-3 * f) << summary.FullReport();
    EXPECT_NEAR(under, under_expected, 1e-3 * under_expected);
    // No leaf can see more of the patch than the point right under it.
    EXPECT_LE(fl.max_illuminance_lux, under_expected * (1 + 1e-6)) << summary.FullReport();
  }
}

INSTANTIATE_TEST_SUITE_P(Directions, StabilityScaleSolve, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "FloorEmits" : "PatchEmits");
                         });

// --------------------------------------------------------------------------
// Coplanar overlapping and nearly coincident surfaces.

// A closed 2 m room (ρ = 0.5) with a 1000 lm bulb; `extras` adds surfaces.
Scene RoomWith(const std::function<void(SceneBuilder&, int wall, int black)>& extras) {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb::Constant(0.5));
  const int black = b.AddMaterial("black", Rgb::Zero());
  for (const BoxFace& f : InwardBoxFaces(Vec3(2, 2, 2))) b.AddQuad(f.name, wall, f.o, f.u, f.v);
  b.AddPointLight("Bulb", Vec3(0.9, 1.7, 1.2), 1000.0);
  extras(b, wall, black);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *std::move(scene);
}

// A black rug exactly in the floor's plane, covering the whole floor (a
// coincident duplicate) and a second one covering a part of it. Coplanar
// surfaces do not see or shadow each other: the room must light exactly as
// without them, every rug must receive what the floor receives beneath it,
// and the room (rugs excluded, they absorb a copy) must absorb the 1000 lm.
TEST(StabilityCoincident, CoplanarOverlappingRugsChangeNothing) {
  const Scene base = RoomWith([](SceneBuilder&, int, int) {});
  const Scene rugs = RoomWith([](SceneBuilder& b, int, int black) {
    b.AddQuad("RugFull", black, Vec3(0, 0, 0), Vec3(0, 0, 2), Vec3(2, 0, 0));
    b.AddQuad("RugPart", black, Vec3(0.5, 0, 0.3), Vec3(0, 0, 1.2), Vec3(1.0, 0, 0));
  });
  RadiositySummary base_summary, summary;
  StatusOr<RadiositySolution> a = SolveRadiosity(base, RadiosityOptions(), &base_summary);
  StatusOr<RadiositySolution> r = SolveRadiosity(rugs, RadiosityOptions(), &summary);
  ASSERT_TRUE(a.ok() && r.ok());
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*r), "");
  const std::vector<SurfaceStatistics> sa = ComputeSurfaceStatistics(*a),
                                       sr = ComputeSurfaceStatistics(*r);
  const double floor_base = Stats(sa, "Floor").mean_illuminance_lux;
  const double floor_rugs = Stats(sr, "Floor").mean_illuminance_lux;
  const double rug_full = Stats(sr, "RugFull").mean_illuminance_lux;
  // The partial rug against the floor beneath it: the base solution's
  // point illuminance averaged over the rug (midpoint rule, 24 × 20 points).
  std::vector<CalculationPoint> grid;
  for (int i = 0; i < 20; ++i)
    for (int k = 0; k < 24; ++k)
      grid.push_back(
          {"p", Vec3(0.5 + (i + 0.5) * 1.0 / 20, 0, 0.3 + (k + 0.5) * 1.2 / 24), Vec3(0, 1, 0)});
  StatusOr<std::vector<PointIlluminance>> points =
      ComputePointIlluminance(*a, grid, CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  double beneath = 0.0;
  for (const PointIlluminance& p : *points) beneath += p.illuminance_lux() / grid.size();
  const double rug_part = Stats(sr, "RugPart").mean_illuminance_lux;
  const double absorbed_room = AbsorbedBy(*r, {"RugFull", "RugPart"});

  Numbers numbers("coplanar rugs");
  numbers.Add("floor_lux_base", floor_base);
  numbers.Add("floor_lux_with_rugs", floor_rugs);
  numbers.Add("rug_full_lux", rug_full);
  numbers.Add("rug_part_lux", rug_part);
  numbers.Add("floor_beneath_part_lux", beneath);
  numbers.Add("absorbed_room_lm", absorbed_room);
  EXPECT_NEAR(floor_rugs, floor_base, kDefaultAccuracy * floor_base) << summary.FullReport();
  EXPECT_NEAR(rug_full, floor_rugs, kDefaultAccuracy * floor_rugs) << summary.FullReport();
  EXPECT_NEAR(rug_part, beneath, kDefaultAccuracy * beneath) << summary.FullReport();
  EXPECT_NEAR(absorbed_room, 1000.0, kDefaultAccuracy * 1000.0) << summary.FullReport();
}

// Two closed slabs stacked with a 1e-6 m gap (the lower's top and the
// upper's bottom face each other 1e-6 m apart), and a one-sided sheet lying
// 1e-6 m above the upper slab's top, both facing up (parallel). Light
// reaches neither the gap nor the covered part of the slab's top except
// through 1e-6 m openings; everything else is closed, so absorbed = emitted.
//
// The ray caster resolves features down to ~1e-6 of the scene's coordinates
// (visibility.cc kRelativeNormalOffset, embree_ray_caster.cc
// kRelativeEndTolerance: ~3.5e-6 m here): a 1e-6 m gap is below that, so
// light leaks through it (reported, not asserted); a 1e-5 m gap must stay
// dark at calculation points. Finite, non-negative and energy balance are
// asserted for both. The leaves wholly under the sheet are reported, not
// asserted: they inherit their ancestors' partly visible links (the BF
// oracle does not refine for partial visibility), so their mean is a
// discretisation of the shadow, not a leak.
class StabilityNearlyCoincident : public ::testing::TestWithParam<double> {};

TEST_P(StabilityNearlyCoincident, GapsAreFiniteDarkAboveResolutionAndEnergyBalances) {
  const double gap = GetParam();
  const bool resolvable = gap >= 1e-5;
  auto slab = [](SceneBuilder& b, const std::string& name, int m, const Vec3& lo, const Vec3& hi) {
    b.AddBox(name, m, lo, hi, /*inward=*/false);
  };
  const Scene scene = RoomWith([&](SceneBuilder& b, int wall, int) {
    slab(b, "Lower", wall, Vec3(0.5, 0.5, 0.5), Vec3(1.5, 0.6, 1.5));
    slab(b, "Upper", wall, Vec3(0.5, 0.6 + gap, 0.5), Vec3(1.5, 0.7, 1.5));
    b.AddQuad("Sheet", wall, Vec3(0.7, 0.7 + gap, 0.7), Vec3(0, 0, 0.6), Vec3(0.6, 0, 0));
  });
  RadiositySummary summary;
  // Resolvable gaps at a finer threshold than the default, for the energy
  // balance: at 1e-4 the 1e-5 m gap's room absorbs 987 lm of 1000 (975 lm
  // before column balancing; at 1e-5: 991 lm).
  RadiosityOptions options;
  if (resolvable) options.refinement.bf_threshold_relative = 1e-5;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  // Which box face is which: AddBox names faces name + "_floor" (y = lo),
  // "_ceiling" (y = hi), ...; outward, so "_ceiling" faces up.
  const double lower_top = Stats(stats, "Lower_ceiling").mean_illuminance_lux;
  const double upper_bottom = Stats(stats, "Upper_floor").mean_illuminance_lux;
  const double sheet = Stats(stats, "Sheet").mean_illuminance_lux;
  const double side = Stats(stats, "Upper_wall_x0").mean_illuminance_lux;
  // The covered part of the upper slab's top, from points under the sheet.
  // Their lift before casting rays must stay below the 1e-6 m gap (the
  // default, 1e-6 m, would put them in the sheet's plane and see through it).
  CalculationPointOptions point_options;
  point_options.surface_offset_m = 0.1 * gap;
  // And from the leaves of the upper slab's top that lie wholly under the sheet.
  const int upper_top = scene.FindSurface("Upper_ceiling");
  double covered_area = 0.0, covered_flux = 0.0;
  for (int k = 0; k < solution->transport().leaf_count(); ++k) {
    const Element& e = solution->forest()[solution->transport().leaves()[k]];
    if (e.surface != upper_top) continue;
    bool inside = true;  // Wholly under the sheet.
    for (int v = 0; v < 3; ++v) {
      const Vec3& p = e.triangle.vertex(v);
      inside = inside && p.x() >= 0.7 && p.x() <= 1.3 && p.z() >= 0.7 && p.z() <= 1.3;
    }
    if (!inside) continue;
    covered_area += e.area_m2;
    covered_flux += e.area_m2 * Luminance(Rgb(solution->leaf_irradiance()(k, 0),
                                              solution->leaf_irradiance()(k, 1),
                                              solution->leaf_irradiance()(k, 2)));
  }
  ASSERT_GT(covered_area, 0.0);
  const double covered = covered_flux / covered_area;
  StatusOr<std::vector<PointIlluminance>> points =
      ComputePointIlluminance(*solution,
                              {{"under sheet", Vec3(1.0, 0.7, 1.0), Vec3(0, 1, 0)},
                               {"in gap", Vec3(1.0, 0.6, 1.0), Vec3(0, 1, 0)}},
                              point_options);
  ASSERT_TRUE(points.ok()) << points.status();
  const double absorbed = solution->AbsorbedFluxLm();
  Numbers numbers("gaps of " + std::to_string(gap) + " m");
  numbers.Add("sheet_lux", sheet);
  numbers.Add("side_lux", side);
  numbers.Add("gap_top_lux", lower_top);
  numbers.Add("gap_bottom_lux", upper_bottom);
  numbers.Add("covered_top_lux", covered);
  numbers.Add("under_sheet_point_lux", (*points)[0].illuminance_lux());
  numbers.Add("gap_point_lux", (*points)[1].illuminance_lux());
  numbers.Add("absorbed_lm", absorbed);
  numbers.Add("leaves", summary.leaves);
  ASSERT_GT(sheet, 10.0);
  if (resolvable) {
    // Through a slit of width `gap` over 1 m faces the light is ~gap/1 m of
    // the room's; 1e-3 leaves room for the hierarchy's coarse visibility.
    EXPECT_LT(lower_top, 1e-3 * sheet) << summary.FullReport();
    EXPECT_LT(upper_bottom, 1e-3 * sheet) << summary.FullReport();
    EXPECT_LT((*points)[0].illuminance_lux(), 1e-3 * sheet);
    EXPECT_LT((*points)[1].illuminance_lux(), 1e-3 * sheet);
    EXPECT_NEAR(absorbed, 1000.0, kDefaultAccuracy * 1000.0) << summary.FullReport();
  }
  // Below the ray caster's resolution light passes through the sheet, so the
  // room is not closed for it and its energy balance is no claim of ours:
  // the absorbed flux is reported (1008 lm at the default threshold, 1021 at
  // 1e-5), and only finiteness and non-negativity are required.
}

INSTANTIATE_TEST_SUITE_P(Gaps, StabilityNearlyCoincident, ::testing::Values(1e-6, 1e-5),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "Gap1em" + std::to_string(static_cast<int>(
                                                 std::lround(-std::log10(info.param))));
                         });

// --------------------------------------------------------------------------
// Sliver triangles.

// Closed-form point factor from a point (x, 0, z) facing up to the unit
// square [0,1]² at height 1 facing down: four Howell B-3 rectangles.
double PointToUnitSquareAbove(double x, double z) {
  return PointToParallelRectangleFormFactor(x, z, 1) +
         PointToParallelRectangleFormFactor(1 - x, z, 1) +
         PointToParallelRectangleFormFactor(x, 1 - z, 1) +
         PointToParallelRectangleFormFactor(1 - x, 1 - z, 1);
}

// The area mean of the point factor over a sliver from a to b whose width
// grows linearly from 0 at a to its maximum at b (a needle) or peaks at the
// middle (a cap): a 1-D integral along the long edge (Simpson, 4000
// intervals); the sliver's width adds O(aspect) to it.
double SliverMeanFormFactor(const Vec3& a, const Vec3& b, bool cap) {
  const int steps = 4000;
  double sum = 0.0, weight_sum = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const double simpson = (k == 0 || k == steps) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    const double width = cap ? (t < 0.5 ? t : 1 - t) : t;
    const Vec3 p = a + t * (b - a);
    sum += simpson * width * PointToUnitSquareAbove(p.x(), p.z());
    weight_sum += simpson * width;
  }
  return sum / weight_sum;
}

class StabilitySliver : public ::testing::TestWithParam<double> {};

TEST_P(StabilitySliver, FormFactorsAreFiniteAndMatchTheLineIntegral) {
  const double aspect = GetParam();
  // Long edge from a to b on the floor under the unit square at y = 1.
  const Vec3 a(0.1, 0, 0.2), b(0.9, 0, 0.7);
  const Vec3 along = b - a, across = Vec3(0, 1, 0).cross(along);  // In the floor plane.
  // Needle (a, apex near b) and cap (apex over the middle), facing up.
  Triangle needle{a, b + aspect * across, b};
  Triangle cap{a, a + 0.5 * along + aspect * across, b};
  for (Triangle* t : {&needle, &cap})
    if (t->ScaledNormal().y() < 0) std::swap(t->p1, t->p2);
  const Vec3 so(0, 1, 0);
  const Triangle square[2] = {{so, so + Vec3(1, 0, 0), so + Vec3(1, 0, 1)},
                              {so, so + Vec3(1, 0, 1), so + Vec3(0, 0, 1)}};
  ASSERT_LT(square[0].Normal().y(), 0.0);
  // Bounds: the area mean lies between the point factor's extremes on the
  // sliver, which for this convex, symmetric field are at its ends and the
  // point of the edge nearest the square's centre.
  double lo = 1.0, hi = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    const Vec3 p = a + (k / 1000.0) * along;
    const double f = PointToUnitSquareAbove(p.x(), p.z());
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  Numbers numbers("sliver aspect=" + std::to_string(aspect));
  for (bool is_cap : {false, true}) {
    const Triangle& t = is_cap ? cap : needle;
    double f = 0.0, reciprocal = 0.0;
    for (const Triangle& s : square) {
      const double ts = TriangleToTriangleFormFactor(t, s, 7);
      const double st = TriangleToTriangleFormFactor(s, t, 7);
      ASSERT_TRUE(std::isfinite(ts) && std::isfinite(st)) << ts << " " << st;
      f += ts;
      reciprocal += st * s.AreaM2();
    }
    reciprocal /= t.AreaM2();
    const double expected = SliverMeanFormFactor(a, b, is_cap);
    const std::string kind = is_cap ? "cap" : "needle";
    numbers.Add(kind + "_F", f);
    numbers.Add(kind + "_rel_err", RelativeError(f, expected));
    numbers.Add(kind + "_reciprocity_rel_err", RelativeError(reciprocal, f));
    EXPECT_GE(f, lo) << kind;
    EXPECT_LE(f, hi) << kind;
    // 7 points along a smooth field: ~1e-6; the width adds O(aspect).
    EXPECT_NEAR(f, expected, 1e-4 * expected) << kind << " aspect " << aspect;
    // The square's 7-point rule against a line source 1 m away: smooth.
    EXPECT_NEAR(reciprocal, f, 1e-3 * f) << kind << " aspect " << aspect;
  }
}

// A furnace (ρ = 0.9, E = 1) whose six faces are each meshed with a cap,
// a needle and three ordinary triangles: B = 10 on every leaf, slivers
// included, and refinement terminates.
TEST_P(StabilitySliver, SliverMeshedFurnaceReachesEOverOneMinusRho) {
  const double aspect = GetParam(), rho = 0.9, expected = 1.0 / (1.0 - rho);
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(rho), Rgb::Constant(1.0 / kPi));
  for (const BoxFace& f : InwardBoxFaces(Vec3(1, 1, 1)))
    b.AddSurface(f.name, m, SliverQuad(f.o, f.u, f.v, aspect));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiosityOptions options;
  options.tolerance_relative = 1e-9;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  const Eigen::VectorXd bl = solution->leaf_radiosity().col(0);
  Numbers numbers("sliver furnace aspect=" + std::to_string(aspect));
  numbers.Add("leaves", summary.leaves);
  numbers.Add("passes", summary.refinement_passes);
  numbers.Add("B_min", bl.minCoeff());
  numbers.Add("B_max", bl.maxCoeff());
  EXPECT_NEAR(bl.minCoeff(), expected, 1e-3 * expected) << summary.FullReport();
  EXPECT_NEAR(bl.maxCoeff(), expected, 1e-3 * expected) << summary.FullReport();
}

// An emitting unit square 1 m above a black unit square meshed with
// slivers: the receiver's mean is E F (Howell C-11) and every leaf lies
// between E × the corner and E × the centre point factors.
TEST_P(StabilitySliver, SliverReceiverMatchesHowell) {
  const double aspect = GetParam(), exitance = 100.0;
  SceneBuilder b;
  const int emitter = b.AddMaterial("emitter", Rgb::Zero(), Rgb::Constant(exitance / kPi));
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Emitter", emitter, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));
  b.AddSurface("Receiver", black, SliverQuad(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0), aspect));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-5;
  options.refinement.min_element_area_m2 = 1e-4;
  options.refinement.form_factor_quadrature_points = 7;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(CheckLeavesFiniteAndNonNegative(*solution), "");
  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  const SurfaceStatistics& r = Stats(stats, "Receiver");
  const double expected = exitance * ParallelRectanglesFormFactor(1, 1, 1);
  const double corner = exitance * PointToUnitSquareAbove(0, 0);
  const double centre = exitance * PointToUnitSquareAbove(0.5, 0.5);
  Numbers numbers("sliver receiver aspect=" + std::to_string(aspect));
  numbers.Add("mean_lux", r.mean_illuminance_lux);
  numbers.Add("rel_err", RelativeError(r.mean_illuminance_lux, expected));
  numbers.Add("min_lux", r.min_illuminance_lux);
  numbers.Add("max_lux", r.max_illuminance_lux);
  numbers.Add("leaves", summary.leaves);
  EXPECT_NEAR(r.mean_illuminance_lux, expected, 5e-3 * expected) << summary.FullReport();
  EXPECT_GE(r.min_illuminance_lux, corner * (1 - 1e-3)) << summary.FullReport();
  EXPECT_LE(r.max_illuminance_lux, centre * (1 + 1e-3)) << summary.FullReport();
}

INSTANTIATE_TEST_SUITE_P(Aspects, StabilitySliver, ::testing::Values(1e-4, 1e-5, 1e-6),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "Aspect1em" + std::to_string(static_cast<int>(
                                                    std::lround(-std::log10(info.param))));
                         });

}  // namespace
}  // namespace radiopt
