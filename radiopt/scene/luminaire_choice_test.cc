// Choosing a luminaire's product: selectors and the photometry swap
// (scene/luminaire_choice.h), on real manufacturers' files.
#include "radiopt/scene/luminaire_choice.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "radiopt/photometry/photometry_reader.h"

namespace radiopt {
namespace {

const std::string kDir = std::string(RADIOPT_TESTDATA_DIR) + "/photometry/";

std::shared_ptr<const PhotometricTable> Table(const std::string& file) {
  StatusOr<PhotometricTable> t = ReadPhotometryFile(kDir + file);
  EXPECT_TRUE(t.ok()) << t.status();
  return std::make_shared<const PhotometricTable>(*t);
}

// A spot and three photometric lights (two 'Panel', one 'Down') over a floor.
Scene ThreeLuminaires() {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb(0.5, 0.5, 0.5));
  b.AddQuad("Floor", grey, {0, 0, 0}, {4, 0, 0}, {0, 0, -4});
  b.AddSpotLight("Spot", {1, 3, -1}, {0, -1, 0}, 10, 500);
  const std::shared_ptr<const PhotometricTable> deko = Table("DekoLight_acrux_565315.ldt");
  b.AddPhotometricLight("PanelA", {1, 3, -2}, {0, -1, 0}, {1, 0, 0}, deko, 0.5);
  b.AddPhotometricLight("PanelB", {2, 3, -2}, Vec3(0.3, -1, 0).normalized(), {1, 0, 0}, deko);
  b.AddPhotometricLight("Down", {3, 3, -2}, {0, -1, 0}, {1, 0, 0}, deko);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

TEST(MatchLights, NamesPrefixesAndListsSelectPhotometricLights) {
  const Scene scene = ThreeLuminaires();
  EXPECT_EQ(*MatchLights(scene, "Panel*", "b.json"), (std::vector<int>{1, 2}));
  EXPECT_EQ(*MatchLights(scene, "Down", "b.json"), (std::vector<int>{3}));
  EXPECT_EQ(*MatchLights(scene, "Down,PanelA", "b.json"), (std::vector<int>{1, 3}));
  EXPECT_EQ(*MatchLights(scene, "Panel*,PanelB", "b.json"), (std::vector<int>{1, 2}));
  struct Case {
    const char* selector;
    const char* expected;
  };
  for (const Case& c : {
           Case{"Panel",
                "b.json: 'Panel' names no light of the scene (its photometric lights: "
                "'PanelA', 'PanelB', 'Down')"},
           Case{"Spot", "b.json: light 'Spot' is a spot light, not a photometric luminaire"},
           Case{"*", "light 'Spot' is a spot light"},
           Case{"Down,", "b.json: 'Down,' has an empty part"},
           Case{"", "has an empty part"},
       }) {
    StatusOr<std::vector<int>> lights = MatchLights(scene, c.selector, "b.json");
    ASSERT_FALSE(lights.ok()) << c.selector;
    EXPECT_EQ(lights.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(lights.status().message().find(c.expected), std::string::npos)
        << c.selector << ": " << lights.status();
  }
}

// The new product keeps each light's multiplier, dimming fraction, aim and
// frame; flux, power and distribution are the new file's.
TEST(ReplaceLightPhotometry, KeepsMultiplierDimmingAndAimTakesTheFilesLight) {
  Scene scene = ThreeLuminaires();
  scene.lights[1].flux_lm *= 0.4;  // PanelA dimmed to 40 %.
  const Light before_a = scene.lights[1], before_b = scene.lights[2], down = scene.lights[3];
  const std::shared_ptr<const PhotometricTable> ledvance =
      Table("LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt");
  ASSERT_TRUE(ReplaceLightPhotometry(&scene, {1, 2}, ledvance, "ledvance.ldt").ok());
  const Light& a = scene.lights[1];
  EXPECT_EQ(a.photometry, ledvance);
  EXPECT_EQ(a.photometry_file, "ledvance.ldt");
  EXPECT_NEAR(a.rated_flux_lm, 0.5 * ledvance->flux_lm, 1e-9);
  EXPECT_NEAR(a.flux_lm, 0.4 * 0.5 * ledvance->flux_lm, 1e-9);
  EXPECT_NEAR(a.rated_power_w, 0.5 * 40.0, 1e-12);
  EXPECT_NEAR(*a.luminous_efficacy_lm_per_w, ledvance->flux_lm / 40.0, 1e-9);
  EXPECT_EQ(a.direction, before_a.direction);
  EXPECT_EQ(a.photometry_c0, before_a.photometry_c0);
  const Light& b = scene.lights[2];
  EXPECT_NEAR(b.flux_lm, ledvance->flux_lm, 1e-9);
  EXPECT_EQ(b.direction, before_b.direction);
  // The intensity is the new table's in the light's own frame.
  const Vec3 toward = Vec3(0.2, -1, 0.35).normalized();
  Vec3 c0, c90;
  PhotometricFrame(b.direction, b.photometry_c0, &c0, &c90);
  EXPECT_NEAR(
      b.IntensityTowardCd(toward),
      ledvance->IntensityCd(Vec3(toward.dot(c0), toward.dot(c90), -toward.dot(b.direction))), 1e-9);
  // Untouched: 'Down' and the spot.
  EXPECT_EQ(scene.lights[3].photometry, down.photometry);
  EXPECT_EQ(scene.lights[3].flux_lm, down.flux_lm);
  // A file without power drops the old file's efficacy (no watts to count).
  const std::shared_ptr<const PhotometricTable> no_power = [&] {
    PhotometricTable t = *ledvance;
    t.input_power_w = 0.0;
    return std::make_shared<const PhotometricTable>(t);
  }();
  ASSERT_TRUE(ReplaceLightPhotometry(&scene, {3}, no_power, "no_power.ldt").ok());
  EXPECT_FALSE(scene.lights[3].luminous_efficacy_lm_per_w.has_value());
  EXPECT_EQ(scene.lights[3].rated_power_w, 0.0);
  // Not a luminaire, no light: errors naming them.
  Status spot = ReplaceLightPhotometry(&scene, {0}, ledvance, "ledvance.ldt");
  EXPECT_NE(spot.message().find("light 'Spot' is not a photometric luminaire"), std::string::npos)
      << spot;
  PhotometricTable dark = *ledvance;
  dark.flux_lm = 0.0;
  EXPECT_FALSE(
      ReplaceLightPhotometry(&scene, {1}, std::make_shared<const PhotometricTable>(dark), "d.ldt")
          .ok());
}

}  // namespace
}  // namespace radiopt
