#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "radiopt/output/points_file.h"
#include "radiopt/output/solution_json.h"

namespace radiopt {
namespace {

TEST(PointsFile, ParsesAndNormalisesNormals) {
  StatusOr<std::vector<CalculationPoint>> points = ParsePoints(
      R"({"points": [{"name": "A", "position": [1, 2, 3], "normal": [0, 2, 0]}]})", "p.json");
  ASSERT_TRUE(points.ok()) << points.status();
  ASSERT_EQ(points->size(), 1u);
  EXPECT_EQ((*points)[0].name, "A");
  EXPECT_EQ((*points)[0].position_m, Vec3(1, 2, 3));
  EXPECT_EQ((*points)[0].normal, Vec3(0, 1, 0));
}

TEST(PointsFile, BadInputNamesFileIndexAndKey) {
  struct Case {
    const char* text;
    const char* needle;
  } cases[] = {
      {"{", "p.json: not valid JSON"},
      {R"({"pts": []})", "unknown key 'pts'"},
      {R"({"points": [{"name": "A", "position": [0, 0], "normal": [0, 1, 0]}]})",
       "points[0]: 'position'"},
      {R"({"points": [{"name": "A", "position": [0, 0, 0], "normal": [0, 0, 0]}]})",
       "points[0]: 'normal'"},
      {R"({"points": [{"name": "A", "position": [0, 0, 0], "normal": [0, 1, 0], "nrm": 1}]})",
       "points[0]: unknown key 'nrm'"},
      {R"({"points": [{"position": [0, 0, 0], "normal": [0, 1, 0]}]})", "points[0]: 'name'"},
  };
  for (const Case& c : cases) {
    StatusOr<std::vector<CalculationPoint>> points = ParsePoints(c.text, "p.json");
    ASSERT_FALSE(points.ok()) << c.text;
    EXPECT_EQ(points.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(points.status().message().find(c.needle), std::string::npos)
        << points.status().message();
  }
}

TEST(SolutionJson, HasEverySchemaFieldAndBalancesEnergy) {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb::Constant(0.5), Rgb::Constant(1.0 / kPi));
  b.AddBox("box", m, Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/true);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok());
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  nlohmann::json j = nlohmann::json::parse(SolutionToJson(*solution, summary, {}));
  ASSERT_EQ(j["surfaces"].size(), 6u);
  for (const char* key :
       {"name", "area_m2", "mean_illuminance_lux", "min_illuminance_lux", "max_illuminance_lux",
        "mean_radiosity_lm_per_m2", "mean_luminance_cd_per_m2"})
    EXPECT_TRUE(j["surfaces"][0].contains(key)) << key;
  EXPECT_NEAR(j["surfaces"][0]["mean_radiosity_lm_per_m2"].get<double>(), 2.0, 2e-3);
  EXPECT_NEAR(j["surfaces"][0]["mean_luminance_cd_per_m2"].get<double>(), 2.0 / kPi, 2e-3);
  // Closed box: everything emitted is absorbed.
  EXPECT_NEAR(j["totals"]["emitted_flux_lm"].get<double>(), 6.0, 1e-9);
  EXPECT_NEAR(j["totals"]["absorbed_flux_lm"].get<double>(), 6.0, 6e-3);
  for (const char* key : {"setup", "lights", "refine", "solve", "total"})
    EXPECT_TRUE(j["totals"]["time_s"].contains(key)) << key;
  // The summary's counters are copied, not recomputed.
  summary.leaf_visibility_pairs = 12345;
  summary.direct_light_pieces = 678;
  summary.unresolved_direct_light_pieces = 9;
  j = nlohmann::json::parse(SolutionToJson(*solution, summary, {}));
  EXPECT_EQ(j["totals"]["leaf_visibility_pairs"].get<int64_t>(), 12345);
  EXPECT_EQ(j["totals"]["direct_light_pieces"].get<int64_t>(), 678);
  EXPECT_EQ(j["totals"]["unresolved_direct_light_pieces"].get<int64_t>(), 9);
}

}  // namespace
}  // namespace radiopt
