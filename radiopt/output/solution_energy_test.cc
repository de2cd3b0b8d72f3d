// solution.json's "energy" and "warnings" keys on the Blender
// office: a closed room that balances, and the same room inside out.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "radiopt/output/solution_json.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

nlohmann::json SolveToJson(const Scene& scene) {
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, RadiosityOptions(), &summary);
  EXPECT_TRUE(solution.ok()) << solution.status();
  return nlohmann::json::parse(SolutionToJson(*solution, summary, {}));
}

TEST(SolutionEnergy, BalancedOfficeHasNoWarnings) {
  StatusOr<Scene> scene = ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/blender/office.glb");
  ASSERT_TRUE(scene.ok()) << scene.status();
  const nlohmann::json j = SolveToJson(*scene);
  const nlohmann::json& e = j.at("energy");
  const double emitted = e.at("emitted_flux_lm");
  EXPECT_DOUBLE_EQ(emitted, j.at("totals").at("emitted_flux_lm").get<double>());
  EXPECT_NEAR(e.at("absorbed_front_lm").get<double>() + e.at("absorbed_back_lm").get<double>() +
                  e.at("escaped_lm").get<double>(),
              emitted, 0.01 * emitted);
  EXPECT_EQ(e.at("rays").get<int>(), 1 << 16);
  EXPECT_TRUE(j.at("warnings").empty()) << j.at("warnings");
}

TEST(SolutionEnergy, InsideOutOfficeWarnsInTheFile) {
  StatusOr<Scene> scene = ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/blender/office.glb");
  ASSERT_TRUE(scene.ok()) << scene.status();
  Scene one_sided = *scene;
  one_sided.surfaces.clear();
  for (Surface s : scene->surfaces) {
    if (s.back_side) continue;
    s.twin = -1;
    one_sided.surfaces.push_back(std::move(s));
  }
  const nlohmann::json j = SolveToJson(one_sided);
  const nlohmann::json& e = j.at("energy");
  EXPECT_GT(e.at("absorbed_back_lm").get<double>(), 0.8 * e.at("emitted_flux_lm").get<double>());
  ASSERT_FALSE(e.at("back_faces").empty());
  EXPECT_EQ(e.at("back_faces")[0].at("surface").get<std::string>().rfind("Room/", 0), 0u);
  ASSERT_EQ(j.at("warnings").size(), 1u);
  EXPECT_NE(j.at("warnings")[0].get<std::string>().find("is the mesh inside out?"),
            std::string::npos);
}

}  // namespace
}  // namespace radiopt
