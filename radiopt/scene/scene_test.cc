#include "radiopt/scene/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace radiopt {
namespace {

TEST(SceneBuilder, BoxFacesPointInwardForARoom) {
  SceneBuilder b;
  int m = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddBox("room", m, Vec3(0, 0, 0), Vec3(2, 3, 4), /*inward=*/true);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->surfaces.size(), 6u);
  const Vec3 centre(1, 1.5, 2);
  for (const Surface& s : scene->surfaces) {
    for (const Triangle& t : s.triangles) {
      EXPECT_GT(t.Normal().dot(centre - t.Centroid()), 0.0) << s.name << " faces outward";
    }
  }
  EXPECT_NEAR(scene->TotalAreaM2(), 2 * (2 * 3 + 3 * 4 + 2 * 4), 1e-12);
  EXPECT_NEAR(scene->surfaces[scene->FindSurface("room_floor")].AreaM2(), 8.0, 1e-12);
  EXPECT_EQ(scene->FindSurface("nothing"), -1);
}

TEST(SceneBuilder, OutwardBoxFacesPointOut) {
  SceneBuilder b;
  int m = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddBox("block", m, Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/false);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  for (const Surface& s : scene->surfaces)
    for (const Triangle& t : s.triangles)
      EXPECT_LT(t.Normal().dot(Vec3(0.5, 0.5, 0.5) - t.Centroid()), 0.0) << s.name;
}

TEST(Light, SpotFluxIsIndependentOfExponent) {
  // ∫ I(θ) dω over the hemisphere = Φ for every n (the (n+1)/2π normalisation).
  for (double n : {0.0, 1.0, 10.0, 100.0, 1000.0}) {
    Light l;
    l.type = LightType::kSpot;
    l.exponent = n;
    l.flux_lm = 1000.0;
    // Midpoint rule in θ, fine enough for n = 1000 (beam ~ 0.04 rad wide).
    const int steps = 200000;
    double flux = 0.0;
    for (int k = 0; k < steps; ++k) {
      const double theta = (k + 0.5) * (kPi / 2) / steps;
      flux += l.IntensityCd(std::cos(theta)) * 2 * kPi * std::sin(theta) * (kPi / 2) / steps;
    }
    EXPECT_NEAR(flux, 1000.0, 1e-3 * 1000.0) << "n = " << n;
  }
}

TEST(Light, PointIsIsotropic) {
  Light l;
  l.type = LightType::kPoint;
  l.flux_lm = 4 * kPi;
  EXPECT_NEAR(l.IntensityCd(-0.5), 1.0, 1e-12);
  EXPECT_NEAR(l.OnAxisIntensityCd(), 1.0, 1e-12);
}

TEST(ValidateScene, CollectsEveryProblemWithItsSource) {
  SceneBuilder b;
  int bad = b.AddMaterial("bad", Rgb(-0.1, 0.5, 1.2));
  b.scene().materials[bad].source = "material 0 'bad'";
  b.AddQuad("A", bad, Vec3::Zero(), Vec3(1, 0, 0), Vec3(0, 1, 0));
  b.AddQuad("A", bad, Vec3::Zero(), Vec3(1, 0, 0), Vec3(0, 1, 0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  b.AddSurface("NaNs", bad, {Triangle{Vec3(nan, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}});
  b.AddSurface("Flat", bad, {Triangle{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}});
  b.AddSurface("NoMaterial", 7, {Triangle{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}});
  b.AddSpotLight("S", Vec3::Zero(), Vec3(0, -1, 0), -2.0, -5.0);
  StatusOr<Scene> scene = std::move(b).Build("test.gltf");
  ASSERT_FALSE(scene.ok());
  const std::string& msg = scene.status().message();
  EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument);
  for (const char* needle :
       {"test.gltf: material 0 'bad': reflectance", "duplicate surface name 'A'",
        "surface 2 'NaNs': 1 triangle(s) have NaN",
        "surface 3 'Flat': 1 triangle(s) have zero area",
        "surface 4 'NoMaterial': material index 7", "exponent", "flux"}) {
    EXPECT_NE(msg.find(needle), std::string::npos) << "missing '" << needle << "' in:\n" << msg;
  }
}

}  // namespace
}  // namespace radiopt
