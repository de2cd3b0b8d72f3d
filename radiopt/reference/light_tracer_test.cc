// The reference light tracer against closed forms: a furnace, a point light
// in a black cube and over a black square (solid angle), a cos^n spot over a
// floor (quadrature of I cos θ / d²), an inside-out box (all light on back
// faces), a two-sided sheet that lets nothing through, and repeatability.
// Each statistical check allows 4 standard errors and also bounds the error
// itself, so a biased tracer cannot pass by being noisy.
#include "radiopt/reference/light_tracer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/scene/scene.h"

namespace radiopt {
namespace {

constexpr double kSigmas = 4.0;

LightTracerOptions Options(int64_t photons) {
  LightTracerOptions options;
  options.photons = photons;
  options.batches = 16;
  options.threads = 2;
  return options;
}

// The flux a light at `position` (above y = 0) sends onto the floor square
// [−half, half]² at y = 0: the midpoint rule for ∫ I(d) cos θ_r / r² dA on an
// n × n grid, I(d) in cd towards the unit direction d.
template <typename Intensity>
double FloorFluxByQuadrature(const Vec3& position, double half, int n, Intensity intensity_cd) {
  const double cell = 2 * half / n;
  double flux = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      const Vec3 d = Vec3(-half + (i + 0.5) * cell, 0.0, -half + (k + 0.5) * cell) - position;
      const double dist = d.norm();
      flux += intensity_cd(d / dist) * (position.y() / dist) / (dist * dist) * cell * cell;
    }
  }
  return flux;
}

// Every face of a closed box emits E and reflects ρ: H = E/(1 − ρ) on every
// face, and all emitted flux is absorbed. The radiance is E/(π(1 − ρ))
// everywhere, so calculation points facing any way, in the middle as near a
// corner, receive H too.
TEST(LightTracer, FurnaceMatchesTheClosedForm) {
  const double luminance = 100.0, rho = 0.5;
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(rho), Rgb::Constant(luminance));
  b.AddBox("Box", m, Vec3(0, 0, 0), Vec3(2, 1, 3), /*inward=*/true);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const std::vector<ReferencePoint> points = {
      {"centre up", Vec3(1, 0.5, 1.5), Vec3(0, 1, 0)},
      {"centre tilted", Vec3(1, 0.5, 1.5), Vec3(1, -1, 2).normalized()},
      {"corner", Vec3(0.05, 0.95, 0.05), Vec3(1, 0, 0)},
      {"on the floor", Vec3(1.2, 0.0, 0.7), Vec3(0, 1, 0)}};
  LightTracerOptions options = Options(400'000);
  options.paths_per_point = 64'000;
  StatusOr<ReferenceResult> r = TraceReference(*scene, options, points);
  ASSERT_TRUE(r.ok()) << r.status();
  const double expected = kPi * luminance / (1.0 - rho);
  ASSERT_EQ(r->points.size(), points.size());
  for (const PointReference& p : r->points) {
    EXPECT_NEAR(p.illuminance_lux, expected, kSigmas * p.standard_error_lux) << p.name;
    EXPECT_NEAR(p.illuminance_lux, expected, 0.02 * expected) << p.name;
    EXPECT_GT(p.standard_error_lux, 0.0) << p.name;
    EXPECT_EQ(p.direct_illuminance_lux, 0.0) << p.name;  // No point-like lights.
  }
  EXPECT_EQ(r->point_paths, 4 * 64'000);
  for (const SurfaceReference& s : r->surfaces) {
    EXPECT_NEAR(s.mean_illuminance_lux, expected, kSigmas * s.standard_error_lux) << s.name;
    EXPECT_NEAR(s.mean_illuminance_lux, expected, 0.02 * expected) << s.name;
    EXPECT_GT(s.standard_error_lux, 0.0) << s.name;
  }
  EXPECT_NEAR(r->absorbed_front_lm, r->emitted_flux_lm, 1e-2 * r->emitted_flux_lm);
  EXPECT_EQ(r->escaped_lm, 0.0);
  EXPECT_EQ(r->absorbed_back_lm, 0.0);
  EXPECT_EQ(r->dropped_photons, 0);
}

// A point light at the centre of a black cube puts Φ/6 on each face.
TEST(LightTracer, PointLightInABlackCubeLightsEachFaceEqually) {
  const double flux = 6000.0;
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddBox("Cube", black, Vec3(-1, -1, -1), Vec3(1, 1, 1), /*inward=*/true);
  b.AddPointLight("Lamp", Vec3(0, 0, 0), flux);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<ReferenceResult> r = TraceReference(*scene, Options(600'000));
  ASSERT_TRUE(r.ok()) << r.status();
  const double expected = flux / 6.0 / 4.0;  // Each face is 2 × 2 m.
  for (const SurfaceReference& s : r->surfaces) {
    EXPECT_NEAR(s.mean_illuminance_lux, expected, kSigmas * s.standard_error_lux) << s.name;
    EXPECT_NEAR(s.mean_illuminance_lux, expected, 0.01 * expected) << s.name;
  }
  EXPECT_NEAR(r->absorbed_front_lm, flux, 1e-9 * flux);  // Black: all absorbed at once.
}

// A point light h above the centre of a black 2a × 2b square: the square
// receives Φ Ω/(4π) with Ω = 4 asin(ab / sqrt((a² + h²)(b² + h²))), the rest
// escapes.
TEST(LightTracer, PointLightOverASquareMatchesItsSolidAngle) {
  const double flux = 1000.0, a = 1.0, bb = 0.5, h = 0.8;
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-a, 0, bb), Vec3(2 * a, 0, 0), Vec3(0, 0, -2 * bb));
  b.AddPointLight("Lamp", Vec3(0, h, 0), flux);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<ReferenceResult> r = TraceReference(*scene, Options(800'000));
  ASSERT_TRUE(r.ok()) << r.status();
  const double omega = 4.0 * std::asin(a * bb / std::sqrt((a * a + h * h) * (bb * bb + h * h)));
  const double on_floor = flux * omega / (4.0 * kPi);
  const SurfaceReference& floor = r->surfaces[0];
  EXPECT_NEAR(floor.mean_illuminance_lux * floor.area_m2, on_floor,
              kSigmas * floor.standard_error_lux * floor.area_m2);
  EXPECT_NEAR(floor.mean_illuminance_lux * floor.area_m2, on_floor, 0.01 * on_floor);
  EXPECT_NEAR(r->escaped_lm, flux - on_floor, 0.01 * flux);
  EXPECT_NEAR(r->escaped_lm + r->absorbed_front_lm, flux, 1e-9 * flux);
}

// A cos^n spot aimed down over a black floor: the floor's flux is the
// integral of I(θ) cos θ_r / d² over it (midpoint rule on a fine grid).
TEST(LightTracer, SpotOverAFloorMatchesTheIntegralOfItsIntensity) {
  const double flux = 2000.0, exponent = 8.0, h = 1.5, half = 1.2;
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-half, 0, half), Vec3(2 * half, 0, 0), Vec3(0, 0, -2 * half));
  b.AddSpotLight("Spot", Vec3(0, h, 0), Vec3(0, -1, 0), exponent, flux);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<ReferenceResult> r = TraceReference(*scene, Options(800'000));
  ASSERT_TRUE(r.ok()) << r.status();
  // Evaluated through the cos^n law itself, not the light's own lookup.
  const Light& spot = scene->lights[0];
  const double integral = FloorFluxByQuadrature(spot.position_m, half, 800, [&](const Vec3& d) {
    return spot.IntensityCd(d.dot(spot.direction));
  });
  const SurfaceReference& floor = r->surfaces[0];
  const double traced = floor.mean_illuminance_lux * floor.area_m2;
  EXPECT_NEAR(traced, integral, kSigmas * floor.standard_error_lux * floor.area_m2);
  EXPECT_NEAR(traced, integral, 0.005 * integral);
  EXPECT_LT(integral, flux);  // Part of the beam misses the floor.
}

// A measured luminaire (the LEDVANCE 600 × 600 panel, EULUMDAT Isym 4),
// tilted so that no symmetry of the file hides a wrong C axis, over a black
// floor: the floor's flux is the integral of I(C, γ) cos θ_r / d².
TEST(LightTracer, PhotometricLuminaireMatchesTheIntegralOfItsTable) {
  StatusOr<PhotometricTable> table =
      ReadPhotometryFile(std::string(RADIOPT_TESTDATA_DIR) +
                         "/photometry/LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt");
  ASSERT_TRUE(table.ok()) << table.status();
  const double h = 1.2, half = 1.5;
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-half, 0, half), Vec3(2 * half, 0, 0), Vec3(0, 0, -2 * half));
  const Vec3 nadir = Vec3(0.5, -1.0, 0.2).normalized();
  const Vec3 x(1, 0, 0);
  const Vec3 c0 = (x - x.dot(nadir) * nadir).normalized();  // Orthogonal to the nadir.
  b.AddPhotometricLight("Panel", Vec3(0.3, h, -0.2), nadir, c0,
                        std::make_shared<const PhotometricTable>(std::move(table).value()));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<ReferenceResult> r = TraceReference(*scene, Options(800'000));
  ASSERT_TRUE(r.ok()) << r.status();
  const Light& panel = scene->lights[0];
  const double integral = FloorFluxByQuadrature(
      panel.position_m, half, 600, [&](const Vec3& d) { return panel.IntensityTowardCd(d); });
  const SurfaceReference& floor = r->surfaces[0];
  const double traced = floor.mean_illuminance_lux * floor.area_m2;
  EXPECT_NEAR(traced, integral, kSigmas * floor.standard_error_lux * floor.area_m2);
  EXPECT_NEAR(traced, integral, 0.005 * integral);
  EXPECT_NEAR(r->escaped_lm + r->absorbed_front_lm, panel.flux_lm, 1e-9 * panel.flux_lm);
}

// A box whose faces point outwards with the light inside: every photon lands
// on a back face and is absorbed there (what the engine's energy check
// reports as "inside out").
TEST(LightTracer, InsideOutBoxAbsorbsEverythingOnBackFaces) {
  SceneBuilder b;
  const int white = b.AddMaterial("white", Rgb::Constant(0.8));
  b.AddBox("Box", white, Vec3(-1, 0, -1), Vec3(1, 2, 1), /*inward=*/false);
  b.AddPointLight("Lamp", Vec3(0, 1, 0), 500.0);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<ReferenceResult> r = TraceReference(*scene, Options(50'000));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->absorbed_back_lm, 500.0, 1e-9 * 500.0);
  EXPECT_EQ(r->absorbed_front_lm, 0.0);
  for (const SurfaceReference& s : r->surfaces) EXPECT_EQ(s.mean_illuminance_lux, 0.0) << s.name;
}

// A closed black room divided at x = 0 by a grey sheet with two sides (two
// coincident, opposite copies, as a double-sided glTF surface becomes): the
// lamp's half is lit, nothing reaches the far wall or the sheet's back, and
// no photon is lost on a back face (a hit on either copy is the front of the
// side the photon comes from).
// Both orders of the two copies, since Embree breaks the tie between
// coincident triangles by their order.
TEST(LightTracer, TwoSidedSheetIsOneOpaqueSheet) {
  for (const bool back_first : {false, true}) {
    SCOPED_TRACE(back_first ? "back side added first" : "front side added first");
    SceneBuilder b;
    const int black = b.AddMaterial("black", Rgb::Zero());
    const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
    b.AddBox("Room", black, Vec3(-1, 0, 0), Vec3(1, 1, 1), /*inward=*/true);
    // Front faces −x (towards the lamp), back faces +x.
    auto add_front = [&] { b.AddQuad("Sheet", grey, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0)); };
    auto add_back = [&] {
      b.AddQuad("Sheet (back)", grey, Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));
    };
    if (back_first) {
      add_back();
      add_front();
    } else {
      add_front();
      add_back();
    }
    b.AddPointLight("Lamp", Vec3(-0.5, 0.5, 0.5), 1000.0);
    StatusOr<Scene> scene = std::move(b).Build();
    ASSERT_TRUE(scene.ok()) << scene.status();
    ASSERT_GT(
        scene->surfaces[scene->FindSurface("Sheet")].triangles[0].Normal().dot(Vec3(-1, 0, 0)),
        0.99);
    StatusOr<ReferenceResult> r = TraceReference(*scene, Options(400'000));
    ASSERT_TRUE(r.ok()) << r.status();
    const SurfaceReference& sheet = r->surfaces[scene->FindSurface("Sheet")];
    const SurfaceReference& back = r->surfaces[scene->FindSurface("Sheet (back)")];
    const SurfaceReference& far_wall = r->surfaces[scene->FindSurface("Room_wall_x1")];
    EXPECT_GT(sheet.mean_illuminance_lux, 0.0);
    EXPECT_EQ(back.mean_illuminance_lux, 0.0);
    EXPECT_EQ(far_wall.mean_illuminance_lux, 0.0);
    EXPECT_EQ(r->absorbed_back_lm, 0.0);
    // Closed: all is absorbed, to the roulette's noise.
    EXPECT_NEAR(r->absorbed_front_lm, 1000.0,
                kSigmas * r->absorbed_fraction_standard_error * 1000.0);
    // (Without the one-sheet rule 17 % of the flux died on a back face.)
    EXPECT_NEAR(r->absorbed_front_lm, 1000.0, 5e-3 * 1000.0);
  }
}

TEST(LightTracer, SameSeedRepeatsExactlyOnAnyThreadCount) {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb(0.7, 0.5, 0.3));
  b.AddBox("Room", m, Vec3(0, 0, 0), Vec3(3, 2.5, 4), /*inward=*/true);
  b.AddSpotLight("Spot", Vec3(1, 2.4, 1), Vec3(0, -1, 0), 5.0, 1000.0);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  LightTracerOptions one = Options(20'000), two = Options(20'000);
  one.threads = 1;
  two.threads = 2;
  one.paths_per_point = two.paths_per_point = 3'200;
  const std::vector<ReferencePoint> points = {{"A", Vec3(1, 0.8, 2), Vec3(0, 1, 0)}};
  StatusOr<ReferenceResult> a = TraceReference(*scene, one, points),
                            c = TraceReference(*scene, two, points);
  ASSERT_TRUE(a.ok() && c.ok());
  for (size_t s = 0; s < a->surfaces.size(); ++s)
    EXPECT_EQ(a->surfaces[s].mean_illuminance_lux, c->surfaces[s].mean_illuminance_lux);
  EXPECT_EQ(a->points[0].illuminance_lux, c->points[0].illuminance_lux);
  EXPECT_GT(a->points[0].standard_error_lux, 0.0);
  LightTracerOptions other = one;
  other.seed = 2;
  StatusOr<ReferenceResult> d = TraceReference(*scene, other);
  ASSERT_TRUE(d.ok());
  EXPECT_NE(a->surfaces[0].mean_illuminance_lux, d->surfaces[0].mean_illuminance_lux);
}

TEST(LightTracer, BadOptionsAndDarkScenesAreErrors) {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddBox("Room", m, Vec3(0, 0, 0), Vec3(1, 1, 1), true);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok());
  LightTracerOptions options;
  options.batches = 1;
  EXPECT_NE(TraceReference(*scene, options).status().message().find("batches"), std::string::npos);
  options = LightTracerOptions();
  options.photons = 3;
  EXPECT_NE(TraceReference(*scene, options).status().message().find("photons"), std::string::npos);
  EXPECT_EQ(TraceReference(*scene, LightTracerOptions()).status().code(),
            StatusCode::kFailedPrecondition);
  // A point with a non-unit normal is named; too few paths per point.
  std::vector<ReferencePoint> points = {{"A", Vec3(0.5, 0.5, 0.5), Vec3(0, 2, 0)}};
  const Status bad_point = TraceReference(*scene, LightTracerOptions(), points).status();
  EXPECT_EQ(bad_point.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_point.message().find("'A'"), std::string::npos) << bad_point.message();
  points[0].normal = Vec3(0, 1, 0);
  options = LightTracerOptions();
  options.paths_per_point = 3;
  EXPECT_NE(TraceReference(*scene, options, points).status().message().find("paths_per_point"),
            std::string::npos);
}

TEST(LightTracer, ComparisonIsTheAreaWeightedRelativeL1Error) {
  ReferenceResult reference;
  reference.surfaces = {{"A", 2.0, 100.0, 1.0, 0, 0}, {"B", 1.0, 50.0, 0.5, 0, 0}};
  // Σ A t = 250; engine A +10 lx, B −5 lx: L1 = (20 + 5) / 250, signed (20 − 5) / 250.
  StatusOr<ReferenceComparison> c = CompareWithReference(reference, {110.0, 45.0});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_DOUBLE_EQ(c->l1_relative, 25.0 / 250.0);
  EXPECT_DOUBLE_EQ(c->signed_relative, 15.0 / 250.0);
  EXPECT_DOUBLE_EQ(c->reference_standard_error_relative, 2.5 / 250.0);
  EXPECT_FALSE(CompareWithReference(reference, {1.0}).ok());
  EXPECT_FALSE(CompareWithReference(reference, {std::nan(""), 1.0}).ok());
}

}  // namespace
}  // namespace radiopt
