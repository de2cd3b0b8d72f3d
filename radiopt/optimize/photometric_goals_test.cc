// goals.json for photometric luminaires: "dimming" (fractions of the rated
// flux) and "direction" (aim), against the example room of
// testdata/photometry/ and its goals file.
#include <gtest/gtest.h>

#include <string>

#include "radiopt/objective/design_space.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

const std::string kDir = std::string(RADIOPT_TESTDATA_DIR) + "/photometry/";

Scene Example() {
  StatusOr<Scene> scene = ReadGltfScene(kDir + "conference_room_deko.gltf");
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

TEST(PhotometricGoals, ExampleFreesDimmingAndAim) {
  const Scene scene = Example();
  StatusOr<Goals> goals = ReadGoalsFile(kDir + "deko_goals.json", scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  int dimmed = 0, aimed = 0;
  for (const VariableSpec& v : goals->variables) {
    if (v.kind == VariableKind::kFlux) {
      ++dimmed;
      EXPECT_EQ(v.lower, 0.0);
      EXPECT_DOUBLE_EQ(v.upper, scene.lights[v.target].rated_flux_lm);
    }
    if (v.kind == VariableKind::kDirection) {
      ++aimed;
      EXPECT_EQ(scene.lights[v.target].type, LightType::kPhotometric);
    }
  }
  EXPECT_EQ(dimmed, 3);
  EXPECT_EQ(aimed, 3);
  EXPECT_TRUE(DesignSpace::Create(scene, goals->variables).ok());
}

TEST(PhotometricGoals, DimmingBoundsAndTargetsAreChecked) {
  const Scene scene = Example();
  struct Case {
    const char* variable;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"light": "Downlight1", "dimming": {"min": 0.2, "max": 1.5}})",
       "g.json: variables[0].dimming.max: 1.5 is outside [0, 1] (a fraction of the rated flux)"},
      {R"({"light": "Downlight1", "dimming": {"min": 0.6, "max": 0.5}})",
       "g.json: variables[0].dimming.min: 0.6 must be less than max 0.5"},
      {R"({"light": "Downlight1", "dimming": {"min": 0, "max": 1}, "flux": {"max": 400}})",
       "g.json: variables[0].dimming: flux of light 'Downlight1' is already free "
       "(variables[0].flux)"},
      {R"({"light": "Downlight1", "dimming": {"max": 1}, "exponent": {"max": 9}})",
       "g.json: variables[0].exponent: light 'Downlight1' is a photometric light; exponent "
       "applies only to spot lights"},
  };
  for (const Case& c : cases) {
    const std::string text = std::string(R"({"variables": [)") + c.variable + "]}";
    StatusOr<Goals> goals = ParseGoals(text, "g.json", scene);
    ASSERT_FALSE(goals.ok()) << c.variable;
    EXPECT_EQ(goals.status().message(), c.expected) << c.variable;
  }
  // Dimming 25-75 %: the flux bounds follow the rated flux.
  StatusOr<Goals> partial = ParseGoals(
      R"({"variables": [{"light": "Downlight2", "dimming": {"min": 0.25, "max": 0.75}}],
          "objective": {"energy": 1}})",
      "g.json", scene);
  ASSERT_TRUE(partial.ok()) << partial.status();
  const double rated = scene.lights[scene.FindLight("Downlight2")].rated_flux_lm;
  EXPECT_DOUBLE_EQ(partial->variables[0].lower, 0.25 * rated);
  EXPECT_DOUBLE_EQ(partial->variables[0].upper, 0.75 * rated);
}

TEST(PhotometricGoals, DimmingNeedsAPhotometricLight) {
  StatusOr<Scene> scene =
      ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/default/conference_room.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<Goals> goals =
      ParseGoals(R"({"variables": [{"light": "Spot1", "dimming": {"max": 1}}]})", "g.json", *scene);
  ASSERT_FALSE(goals.ok());
  EXPECT_EQ(goals.status().message(),
            "g.json: variables[0].dimming: light 'Spot1' is a spot light; dimming applies only to "
            "photometric luminaires (extras.radiopt.photometry); free its 'flux' instead");
}

}  // namespace
}  // namespace radiopt
