#include "radiopt/optimize/goals.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

const std::string kGoalsDir = std::string(RADIOPT_TESTDATA_DIR) + "/goals";

const Scene& DefaultScene() {
  static const Scene* scene = [] {
    StatusOr<Scene> s =
        ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/default/conference_room.gltf");
    EXPECT_TRUE(s.ok()) << s.status();
    return new Scene(s.ok() ? *s : Scene());
  }();
  return *scene;
}

// The number of specs of each kind.
std::map<VariableKind, int> CountKinds(const Goals& goals) {
  std::map<VariableKind, int> n;
  for (const VariableSpec& v : goals.variables) ++n[v.kind];
  return n;
}

const VariableSpec* Find(const Goals& goals, VariableKind kind, int target) {
  for (const VariableSpec& v : goals.variables)
    if (v.kind == kind && v.target == target) return &v;
  return nullptr;
}

// The office of the EN 12464-1 example (its goals name its panels).
const Scene& OfficeScene() {
  static const Scene* scene = [] {
    StatusOr<Scene> s =
        ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/office/en12464_office.gltf");
    EXPECT_TRUE(s.ok()) << s.status();
    return new Scene(s.ok() ? *s : Scene());
  }();
  return *scene;
}

TEST(Goals, EveryExampleFileParsesAgainstTheDefaultScene) {
  ASSERT_FALSE(DefaultScene().surfaces.empty());
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kGoalsDir)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const Scene& scene =
        entry.path().filename() == "en12464_office.json" ? OfficeScene() : DefaultScene();
    StatusOr<Goals> goals = ReadGoalsFile(entry.path().string(), scene);
    ASSERT_TRUE(goals.ok()) << goals.status();
    EXPECT_EQ(goals->variables.size(), goals->variable_sources.size());
    EXPECT_EQ(goals->objective_weights.size(), std::size(kGoalObjectiveTerms));
    for (const VariableSpec& v : goals->variables) {
      const bool surface =
          v.kind == VariableKind::kEmission || v.kind == VariableKind::kReflectance;
      const int count =
          surface ? static_cast<int>(scene.surfaces.size()) : static_cast<int>(scene.lights.size());
      EXPECT_GE(v.target, 0) << entry.path();
      EXPECT_LT(v.target, count) << entry.path();
      if (v.kind != VariableKind::kDirection) EXPECT_LT(v.lower, v.upper) << entry.path();
    }
  }
  EXPECT_EQ(files, 5) << "default, clear, private, emission_only, en12464_office";
}

// What ParseGoals accepts, DesignSpace must accept too (it re-checks the
// same rules: spots only, no parameter twice, bounds, reflectance channels).
TEST(Goals, ExampleVariablesAreAcceptedByDesignSpace) {
  const Scene& scene = DefaultScene();
  for (const char* name : {"default", "clear", "private", "emission_only"}) {
    StatusOr<Goals> goals = ReadGoalsFile(kGoalsDir + "/" + name + ".json", scene);
    ASSERT_TRUE(goals.ok()) << goals.status();
    StatusOr<DesignSpace> space = DesignSpace::Create(scene, goals->variables);
    ASSERT_TRUE(space.ok()) << name << ": " << space.status();
    EXPECT_EQ(space->IsLinear(), std::string(name) == "emission_only") << name;
  }
}

TEST(Goals, DefaultFileResolvesNamesBoundsAndDefaults) {
  const Scene& scene = DefaultScene();
  StatusOr<Goals> goals = ReadGoalsFile(kGoalsDir + "/default.json", scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  // 4 emissions + 3 × (flux, direction, exponent) + 1 reflectance.
  ASSERT_EQ(goals->variables.size(), 14u);
  std::map<VariableKind, int> kinds = CountKinds(*goals);
  EXPECT_EQ(kinds[VariableKind::kEmission], 4);
  EXPECT_EQ(kinds[VariableKind::kFlux], 3);
  EXPECT_EQ(kinds[VariableKind::kDirection], 3);
  EXPECT_EQ(kinds[VariableKind::kExponent], 3);
  EXPECT_EQ(kinds[VariableKind::kReflectance], 1);

  for (const char* panel : {"CeilingLight1", "CeilingLight2", "CeilingLight3", "CeilingLight4"}) {
    const int s = scene.FindSurface(panel);
    ASSERT_GE(s, 0) << panel;
    const VariableSpec* v = Find(*goals, VariableKind::kEmission, s);
    ASSERT_NE(v, nullptr) << panel;
    EXPECT_EQ(v->lower, 0.0);
    EXPECT_EQ(v->upper, 20000.0);
  }
  // Entries free their parameters in the order emission, reflectance,
  // flux, direction, exponent: Spot1's three come as 4, 5, 6.
  const int spot1 = scene.FindLight("Spot1");
  ASSERT_GE(spot1, 0);
  EXPECT_EQ(goals->variables[4].kind, VariableKind::kFlux);
  EXPECT_EQ(goals->variables[4].target, spot1);
  EXPECT_EQ(goals->variables[4].upper, 5000.0);
  EXPECT_EQ(goals->variables[5].kind, VariableKind::kDirection);
  EXPECT_EQ(goals->variables[6].kind, VariableKind::kExponent);
  EXPECT_EQ(goals->variables[6].lower, 1.0);
  EXPECT_EQ(goals->variables[6].upper, 200.0);
  EXPECT_NE(goals->variable_sources[5].find("default.json: variables[4].direction"),
            std::string::npos)
      << goals->variable_sources[5];
  const VariableSpec* wall =
      Find(*goals, VariableKind::kReflectance, scene.FindSurface("WallNorth"));
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(wall->lower, 0.1);
  EXPECT_EQ(wall->upper, 0.9);

  EXPECT_EQ(goals->ObjectiveWeight("energy"), 1e-4);
  EXPECT_EQ(goals->ObjectiveWeight("brightness"), 0.0);
  // The table's goals are on an EN 12464-1 grid over the table top
  // (2.4 x 1.2 m: ratio 2, so d = 1.2 m, p = 0.227 m, 11 x 6 points).
  EXPECT_TRUE(goals->constraints.empty());
  ASSERT_EQ(goals->grids.size(), 1u);
  EXPECT_EQ(goals->grids[0].name, "Table");
  EXPECT_EQ(goals->grids[0].nx, 11);
  EXPECT_EQ(goals->grids[0].nz, 6);
  EXPECT_EQ(goals->grids[0].points.size(), 66u);
  ASSERT_EQ(goals->grid_goals.size(), 2u);
  const GridGoal& mean = goals->grid_goals[0];
  EXPECT_EQ(mean.spec.quantity, GridQuantity::kMean);
  EXPECT_EQ(mean.spec.maintenance_factor, 1.0);
  ASSERT_TRUE(mean.spec.min.has_value());
  EXPECT_EQ(*mean.spec.min, 500.0);
  EXPECT_FALSE(mean.spec.max.has_value());
  EXPECT_EQ(mean.spec.weight, 10.0);
  EXPECT_EQ(mean.label, "table mean at least 500 lx");
  const GridGoal& uniformity = goals->grid_goals[1];
  EXPECT_EQ(uniformity.spec.quantity, GridQuantity::kUniformity);
  EXPECT_EQ(*uniformity.spec.min, 0.6);
  EXPECT_EQ(uniformity.spec.points, 66);
  EXPECT_EQ(uniformity.grid, 0);
  EXPECT_EQ(goals->optimizer.max_iterations, 1000);
  EXPECT_EQ(goals->optimizer.max_time_s, 600.0);
  EXPECT_EQ(goals->barrier_weight, 1e-4);
  EXPECT_FALSE(goals->adaptation_varies);
}

TEST(Goals, ImpressionFilesCarryOverridesClassesAndRanges) {
  const Scene& scene = DefaultScene();
  StatusOr<Goals> clear = ReadGoalsFile(kGoalsDir + "/clear.json", scene);
  ASSERT_TRUE(clear.ok()) << clear.status();
  EXPECT_EQ(clear->ObjectiveWeight("clear"), 1.0);
  ASSERT_EQ(clear->impressions.count("clear"), 1u);
  EXPECT_EQ(clear->impressions.at("clear").peripheral.value_or(-1), 0.2);
  EXPECT_EQ(clear->classes.at(scene.FindSurface("TelevisionScreen")), SurfaceClass::kOther);
  EXPECT_EQ(clear->classes.size(), 2u);
  ASSERT_EQ(clear->constraints.size(), 1u);
  EXPECT_EQ(clear->constraints[0].label, "DeskTop illuminance mean >= 300");
  EXPECT_GE(clear->variables.size(), 8u);

  StatusOr<Goals> priv = ReadGoalsFile(kGoalsDir + "/private.json", scene);
  ASSERT_TRUE(priv.ok()) << priv.status();
  EXPECT_EQ(priv->ObjectiveWeight("private"), 0.01);
  const ImpressionOverride& o = priv->impressions.at("private");
  EXPECT_FALSE(o.brightness.has_value());
  EXPECT_FALSE(o.non_uniform.has_value());
  const ImpressionCoefficients c = o.Apply({-1.0, -1.0, 1.0});
  EXPECT_EQ(c.brightness, -1.0) << "an absent coefficient keeps its default";
  EXPECT_EQ(c.peripheral, 1.5) << "a given coefficient replaces the default";
  ASSERT_EQ(priv->constraints.size(), 1u);
  EXPECT_EQ(*priv->constraints[0].spec.min, 100.0);
  EXPECT_EQ(*priv->constraints[0].spec.max, 400.0);
  EXPECT_EQ(priv->constraints[0].spec.penalty, PenaltyKind::kQuadratic);
  EXPECT_EQ(priv->constraints[0].spec.weight, 100.0);
  EXPECT_EQ(priv->constraints[0].label, "DeskTop illuminance mean in [100, 400]");
  EXPECT_TRUE(priv->adaptation_varies);
  EXPECT_GE(priv->variables.size(), 8u);
}

TEST(Goals, EmissionOnlyFileFreesOnlyOutputsWithDefaultLowerBounds) {
  const Scene& scene = DefaultScene();
  StatusOr<Goals> goals = ReadGoalsFile(kGoalsDir + "/emission_only.json", scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  ASSERT_EQ(goals->variables.size(), 7u);
  for (const VariableSpec& v : goals->variables) {
    EXPECT_TRUE(v.kind == VariableKind::kEmission || v.kind == VariableKind::kFlux);
    EXPECT_EQ(v.lower, 0.0) << "min defaults to 0";
  }
  EXPECT_EQ(goals->constraints[0].spec.weight, 10.0);
  EXPECT_EQ(goals->optimizer.max_iterations, OptimizerOptions().max_iterations);
}

TEST(Goals, OmittedKeysTakeTheirDocumentedDefaults) {
  const Scene& scene = DefaultScene();
  StatusOr<Goals> goals = ParseGoals(
      R"({"variables": [{"surface": "WallNorth", "reflectance": {}}],
          "constraints": [{"surfaces": ["DeskTop", "Floor"], "equal": 200}]})",
      "inline", scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  ASSERT_EQ(goals->variables.size(), 1u);
  EXPECT_EQ(goals->variables[0].lower, 0.05);
  EXPECT_EQ(goals->variables[0].upper, 0.9);
  for (const auto& [term, weight] : goals->objective_weights) EXPECT_EQ(weight, 0.0) << term;
  const ConstraintGoal& g = goals->constraints[0];
  EXPECT_EQ(g.spec.weight, 1.0);
  EXPECT_EQ(g.spec.quantity, ConstraintQuantity::kIlluminance);
  EXPECT_EQ(g.spec.aggregate, ConstraintAggregate::kMean);
  EXPECT_EQ(g.spec.penalty, PenaltyKind::kQuadratic);
  EXPECT_EQ(g.label, "DeskTop+Floor illuminance mean == 200");
  EXPECT_EQ(g.source, "inline: constraints[0]");
  EXPECT_EQ(goals->barrier_weight, 1e-4);
  EXPECT_FALSE(goals->adaptation_varies);
  EXPECT_TRUE(goals->impressions.empty());
  EXPECT_TRUE(goals->classes.empty());
}

// A goal may name a mesh node with several materials (the Blender office's
// one-object room): all its parts, front sides by default, back sides for
// "Room (back)"; one part by its own name.
TEST(Goals, ANodeNamesAllItsPartsAndOnePartNamesItself) {
  StatusOr<Scene> scene = ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/blender/office.glb");
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<Goals> goals = ParseGoals(
      R"json({"variables": [{"light": "Spot", "flux": {"max": 5000}}],
          "constraints": [{"surfaces": ["Room"], "min": 100},
                          {"surfaces": ["Room (back)"], "min": 100},
                          {"surfaces": ["Room/Floor"], "min": 100}]})json",
      "inline", *scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  auto names = [](const ConstraintGoal& g) {
    std::set<std::string> n(g.surface_names.begin(), g.surface_names.end());
    return n;
  };
  EXPECT_EQ(names(goals->constraints[0]),
            (std::set<std::string>{"Room/Wall", "Room/Floor", "Room/Ceiling"}));
  EXPECT_EQ(
      names(goals->constraints[1]),
      (std::set<std::string>{"Room/Wall (back)", "Room/Floor (back)", "Room/Ceiling (back)"}));
  EXPECT_EQ(names(goals->constraints[2]), (std::set<std::string>{"Room/Floor"}));
  // A part named beside its node is named twice.
  StatusOr<Goals> twice = ParseGoals(
      R"json({"variables": [{"light": "Spot", "flux": {"max": 5000}}],
          "constraints": [{"surfaces": ["Room", "Room/Wall"], "min": 100}]})json",
      "inline", *scene);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("surface 'Room/Wall' is named twice"), std::string::npos)
      << twice.status();
  // A name that is neither a surface nor a node with parts is still an error.
  StatusOr<Goals> unknown = ParseGoals(
      R"json({"variables": [{"light": "Spot", "flux": {"max": 5000}}],
          "constraints": [{"surfaces": ["Roo"], "min": 100}]})json",
      "inline", *scene);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("no surface named 'Roo'"), std::string::npos);
}

TEST(Goals, CollectsEveryErrorAndFailsOnce) {
  StatusOr<Goals> goals = ParseGoals(
      R"({"variables": [{"light": "Spot9", "flux": {"max": 10}},
                        {"surface": "Flor", "emission": {"min": 5, "max": 1}}],
          "objective": {"energy": 1, "glare": 2}})",
      "g.json", DefaultScene());
  ASSERT_FALSE(goals.ok());
  EXPECT_EQ(goals.status().code(), StatusCode::kInvalidArgument);
  const std::string& m = goals.status().message();
  EXPECT_NE(m.find("g.json: variables[0].light: no light named 'Spot9' (lights: Spot1, Spot2, "
                   "Spot3); did you mean 'Spot1'?"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("g.json: variables[1].surface: no surface named 'Flor'"), std::string::npos)
      << m;
  EXPECT_NE(m.find("did you mean 'Floor'?"), std::string::npos) << m;
  EXPECT_NE(m.find("g.json: variables[1].emission.min: 5 must be less than max 1"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("g.json: objective.glare: unknown objective term"), std::string::npos) << m;
  EXPECT_EQ(std::count(m.begin(), m.end(), '\n'), 3) << "four problems, one line each:\n" << m;
}

TEST(Goals, MissingFileIsNotFound) {
  StatusOr<Goals> goals = ReadGoalsFile(kGoalsDir + "/no_such_goals.json", DefaultScene());
  ASSERT_FALSE(goals.ok());
  EXPECT_EQ(goals.status().code(), StatusCode::kNotFound);
  EXPECT_NE(goals.status().message().find("no_such_goals.json"), std::string::npos);
}

// One row of testdata/goals/bad/README.md's table.
struct BadCase {
  std::string file, scene, code;
  std::vector<std::string> needles;
};

// The README is the single list of bad files and their messages: every row
// is checked here and every file in the folder must have a row.
std::vector<BadCase> ReadBadCases() {
  StatusOr<std::string> text = ReadFileToString(kGoalsDir + "/bad/README.md");
  EXPECT_TRUE(text.ok()) << text.status();
  std::vector<BadCase> cases;
  if (!text.ok()) return cases;
  std::istringstream in(*text);
  const std::regex row(R"(^\| `([a-z_]+\.json)` \| `([^`]+)` \| ([A-Z_]+) \| (.*) \|$)");
  const std::regex quoted("`([^`]+)`");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    BadCase c{m[1], m[2], m[3], {}};
    const std::string message = m[4];
    for (auto it = std::sregex_iterator(message.begin(), message.end(), quoted);
         it != std::sregex_iterator(); ++it)
      c.needles.push_back((*it)[1]);
    cases.push_back(c);
  }
  return cases;
}

TEST(Goals, EveryBadFileGivesItsDocumentedMessage) {
  const std::vector<BadCase> cases = ReadBadCases();
  std::set<std::string> documented;
  for (const BadCase& c : cases) {
    documented.insert(c.file);
    StatusOr<Scene> scene = ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/" + c.scene);
    ASSERT_TRUE(scene.ok()) << c.file << ": " << scene.status();
    StatusOr<Goals> goals = ReadGoalsFile(kGoalsDir + "/bad/" + c.file, *scene);
    ASSERT_FALSE(goals.ok()) << c.file << " parsed";
    EXPECT_STREQ(StatusCodeToString(goals.status().code()), c.code.c_str()) << c.file;
    ASSERT_FALSE(c.needles.empty()) << c.file;
    for (const std::string& needle : c.needles)
      EXPECT_NE(goals.status().message().find(needle), std::string::npos)
          << c.file << ": expected '" << needle << "' in:\n"
          << goals.status().message();
  }
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kGoalsDir + "/bad")) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    EXPECT_EQ(documented.count(entry.path().filename().string()), 1u)
        << entry.path() << " has no row in bad/README.md";
  }
  EXPECT_EQ(static_cast<int>(cases.size()), files);
  EXPECT_GE(files, 12);
}

}  // namespace
}  // namespace radiopt
