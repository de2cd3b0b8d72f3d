// Runs radiopt_optimize as a user would: a short emission-only optimisation
// of the default scene (every report.json key, the baked glTF re-read), every
// broken goals file, bad flags and a missing goals file.
#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "radiopt/base/types.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/scene.h"
#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using radiopt_testing::RunTool;
using radiopt_testing::Slurp;
using radiopt_testing::ToolRun;

const std::string kTool = radiopt_testing::ToolPath("radiopt_optimize");
const std::string kSceneInfo = radiopt_testing::ToolPath("radiopt_scene_info");
const std::string kTestdata = RADIOPT_TESTDATA_DIR;
const std::string kScene = kTestdata + "/default/conference_room.gltf";
const std::string kGoals = kTestdata + "/goals/emission_only.json";

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("radiopt_optimize_tool_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

// The keys of a JSON object, for diagnostics.
std::string Keys(const json& j) {
  std::string keys;
  if (!j.is_object()) return "(not an object: " + j.dump() + ")";
  for (auto it = j.begin(); it != j.end(); ++it) keys += (keys.empty() ? "" : ", ") + it.key();
  return keys;
}

// Expects `j` to be an object with exactly the keys `expected`.
void ExpectExactKeys(const json& j, const std::set<std::string>& expected,
                     const std::string& where) {
  ASSERT_TRUE(j.is_object()) << where << " is not an object: " << j.dump();
  std::set<std::string> got;
  for (auto it = j.begin(); it != j.end(); ++it) got.insert(it.key());
  EXPECT_EQ(got, expected) << where << " has keys " << Keys(j);
}

TEST(OptimizeTool, EmissionOnlyGoalsWriteEveryOutputAndLeaveInputsAlone) {
  ASSERT_TRUE(fs::exists(kTool)) << kTool;
  const std::string scene_before = Slurp(kScene), goals_before = Slurp(kGoals);
  ASSERT_FALSE(scene_before.empty());
  ASSERT_FALSE(goals_before.empty());
  const std::string out = TempDir("emission_only");
  // The default refinement: ~6 s on two cores (emission-only problems
  // solve once, whatever the iteration count).
  const ToolRun run = RunTool(kTool, {"--goals=" + kGoals, "--max_iterations=5", "--out=" + out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find(out + "/report.json"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("BFGS iteration 0/5  "), std::string::npos) << "no progress lines:\n"
                                                                     << run.err;
  EXPECT_NE(run.err.find("influence factors "), std::string::npos) << "no set-up progress:\n"
                                                                   << run.err;

  // report.json: every key of the schema (radiopt/output/report_json.h).
  std::ifstream in(out + "/report.json");
  ASSERT_TRUE(in) << "no report.json in " << out;
  const json report = json::parse(in, nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(report.is_discarded()) << "report.json is not JSON";
  ExpectExactKeys(report,
                  {"variables", "objective", "constraints", "iterations", "termination", "time_s",
                   "evaluations", "radiosity_solves", "influence_solves",
                   "unconverged_radiosity_solves", "unconverged_influence_solves"},
                  "report");

  // Variables: four panel emissions then three spot fluxes, in goals order.
  const json& variables = report["variables"];
  ASSERT_TRUE(variables.is_array());
  ASSERT_EQ(variables.size(), 7u) << variables.dump(1);
  const std::vector<std::string> targets = {"CeilingLight1", "CeilingLight2", "CeilingLight3",
                                            "CeilingLight4", "Spot1",         "Spot2",
                                            "Spot3"};
  std::map<std::string, double> final_value;
  for (size_t i = 0; i < variables.size(); ++i) {
    const json& v = variables[i];
    const std::string where = "variables[" + std::to_string(i) + "]";
    ExpectExactKeys(v, {"target", "kind", "initial", "final"}, where);
    EXPECT_EQ(v["target"], targets[i]) << where;
    EXPECT_EQ(v["kind"], i < 4 ? "emission" : "flux") << where;
    ASSERT_TRUE(v["initial"].is_number()) << where << ": " << v.dump();
    ASSERT_TRUE(v["final"].is_number()) << where << ": " << v.dump();
    const double upper = i < 4 ? 20000.0 : 5000.0;
    EXPECT_GE(v["final"].get<double>(), 0.0) << where;
    EXPECT_LE(v["final"].get<double>(), upper) << where;
    final_value[targets[i]] = v["final"].get<double>();
  }

  // Objective: totals and the weighted terms, which sum to the totals.
  const json& objective = report["objective"];
  ExpectExactKeys(objective, {"initial", "final", "terms"}, "objective");
  ASSERT_TRUE(objective["initial"].is_number());
  ASSERT_TRUE(objective["final"].is_number());
  EXPECT_LE(objective["final"].get<double>(), objective["initial"].get<double>())
      << "the optimiser made the objective worse";
  const json& terms = objective["terms"];
  ASSERT_TRUE(terms.is_object());
  EXPECT_TRUE(terms.contains("energy")) << Keys(terms);
  EXPECT_TRUE(terms.contains("barrier")) << Keys(terms);
  EXPECT_EQ(terms.size(), 3u) << "energy, the desk goal and the barrier: " << Keys(terms);
  double initial_sum = 0.0, final_sum = 0.0;
  for (auto it = terms.begin(); it != terms.end(); ++it) {
    ExpectExactKeys(it.value(), {"initial", "final"}, "objective.terms." + it.key());
    initial_sum += it.value()["initial"].get<double>();
    final_sum += it.value()["final"].get<double>();
  }
  EXPECT_NEAR(initial_sum, objective["initial"].get<double>(),
              1e-9 * std::abs(objective["initial"].get<double>()));
  EXPECT_NEAR(final_sum, objective["final"].get<double>(),
              1e-9 * std::abs(objective["final"].get<double>()));

  // Constraints: the desk minimum of 500 lx.
  const json& constraints = report["constraints"];
  ASSERT_TRUE(constraints.is_array());
  ASSERT_EQ(constraints.size(), 1u);
  const json& c = constraints[0];
  ExpectExactKeys(
      c,
      {"surfaces", "quantity", "aggregate", "target", "initial", "model", "achieved", "satisfied"},
      "constraints[0]");
  EXPECT_EQ(c["surfaces"], json::array({"DeskTop"}));
  EXPECT_EQ(c["quantity"], "illuminance");
  EXPECT_EQ(c["aggregate"], "mean");
  EXPECT_EQ(c["target"], json({{"min", 500.0}}));
  ASSERT_TRUE(c["initial"].is_number());
  ASSERT_TRUE(c["achieved"].is_number());
  EXPECT_GT(c["initial"].get<double>(), 0.0);
  EXPECT_GT(c["achieved"].get<double>(), 0.0);
  ASSERT_TRUE(c["satisfied"].is_boolean());
  // `satisfied` means within 1 % of the goal (radiopt_optimize.cc).
  EXPECT_EQ(c["satisfied"].get<bool>(), c["achieved"].get<double>() >= 0.99 * 500.0) << c.dump();

  ASSERT_TRUE(report["iterations"].is_number_integer());
  EXPECT_GE(report["iterations"].get<int>(), 1);
  EXPECT_LE(report["iterations"].get<int>(), 5) << "--max_iterations=5 was ignored";
  ASSERT_TRUE(report["termination"].is_string());
  EXPECT_FALSE(report["termination"].get<std::string>().empty());
  ASSERT_TRUE(report["time_s"].is_number());
  EXPECT_GT(report["time_s"].get<double>(), 0.0);
  ASSERT_TRUE(report["evaluations"].is_number_integer());
  EXPECT_GT(report["evaluations"].get<int64_t>(), 0);
  ASSERT_TRUE(report["radiosity_solves"].is_number_integer());
  ASSERT_TRUE(report["influence_solves"].is_number_integer());
  // At the default tolerances every solve of this run converges.
  EXPECT_EQ(report["unconverged_radiosity_solves"], 0);
  EXPECT_EQ(report["unconverged_influence_solves"], 0);
  EXPECT_GE(report["radiosity_solves"].get<int64_t>(), 1) << "the set-up solves B";
  // Emission-only: the influence vectors are solved once, one per design
  // entry (per channel at most), however many iterations ran.
  EXPECT_GE(report["influence_solves"].get<int64_t>(), 7);
  EXPECT_LE(report["influence_solves"].get<int64_t>(), 3 * 7);

  // solution.json of the final design.
  std::ifstream solution_in(out + "/solution.json");
  ASSERT_TRUE(solution_in) << "no solution.json";
  const json solution = json::parse(solution_in, nullptr, false);
  ASSERT_FALSE(solution.is_discarded()) << "solution.json is not JSON";
  ASSERT_TRUE(solution.contains("surfaces")) << Keys(solution);
  EXPECT_EQ(solution["surfaces"].size(), 21u);
  // The report's achieved value is the fresh solve's (the one in
  // solution.json), with the optimiser's model value beside it.
  ASSERT_TRUE(c["model"].is_number());
  bool desk_found = false;
  for (const json& surface : solution["surfaces"]) {
    if (surface["name"] != "DeskTop") continue;
    desk_found = true;
    const double fresh = surface["mean_illuminance_lux"].get<double>();
    EXPECT_NEAR(c["achieved"].get<double>(), fresh, 1e-9 * fresh) << c.dump();
    EXPECT_NEAR(c["model"].get<double>(), fresh, 0.05 * fresh) << c.dump();
  }
  EXPECT_TRUE(desk_found);

  // The before/after pictures and the baked mesh.
  for (const char* png : {"/before.png", "/after.png", "/falsecolor_after.png"}) {
    const std::string bytes = radiopt_testing::Slurp(out + png);
    ASSERT_GT(bytes.size(), 8u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  EXPECT_EQ(radiopt_testing::Slurp(out + "/baked.glb").substr(0, 4), "glTF");

  // optimized.gltf: valid for radiopt_scene_info, and it carries the final
  // design.
  const std::string gltf = out + "/optimized.gltf";
  ASSERT_TRUE(fs::exists(gltf));
  const ToolRun info = RunTool(kSceneInfo, {"--scene=" + gltf});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  radiopt::StatusOr<radiopt::Scene> baked = radiopt::ReadGltfScene(gltf);
  ASSERT_TRUE(baked.ok()) << baked.status();
  for (const std::string& name : {"CeilingLight1", "CeilingLight4"}) {
    const int s = baked->FindSurface(name);
    ASSERT_GE(s, 0) << name;
    const double exitance =
        radiopt::kPi *
        radiopt::Luminance(
            baked->materials[baked->surfaces[s].material].emission_luminance_cd_per_m2);
    EXPECT_NEAR(exitance, final_value[name], 1e-4 * std::max(1.0, final_value[name]))
        << name << " in optimized.gltf";
  }
  for (const std::string& name : {"Spot1", "Spot3"}) {
    const int l = baked->FindLight(name);
    ASSERT_GE(l, 0) << name;
    EXPECT_NEAR(baked->lights[l].flux_lm, final_value[name],
                1e-4 * std::max(1.0, final_value[name]))
        << name << " in optimized.gltf";
  }

  // Inputs are never modified.
  EXPECT_TRUE(Slurp(kScene) == scene_before) << kScene << " changed";
  EXPECT_TRUE(Slurp(kGoals) == goals_before) << kGoals << " changed";
  fs::remove_all(out);
}

// A decoded PNG, RGB.
struct Decoded {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};
Decoded DecodePng(const std::string& path) {
  const std::string bytes = Slurp(path);
  Decoded d;
  int channels = 0;
  unsigned char* pixels =
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                            static_cast<int>(bytes.size()), &d.width, &d.height, &channels, 3);
  if (pixels == nullptr) return Decoded();
  d.rgb.assign(pixels, pixels + static_cast<size_t>(d.width) * d.height * 3);
  stbi_image_free(pixels);
  return d;
}
int MaxByteDifference(const Decoded& a, const Decoded& b) {
  int worst = 0;
  for (size_t i = 0; i < a.rgb.size() && i < b.rgb.size(); ++i)
    worst = std::max(worst, std::abs(int(a.rgb[i]) - int(b.rgb[i])));
  return worst;
}

// The small lamp box (no camera: the automatic one) with a free panel
// emission and a free wall reflectance, so the lighting is not affine and
// every iteration re-solves.
const std::string kLampBox = kTestdata + "/analytic/lamp_box.gltf";
const char kLampBoxGoals[] = R"({
  "variables": [
    {"surface": "Lamp", "emission": {"max": 100000}},
    {"surface": "WallX0", "reflectance": {"min": 0.1, "max": 0.9}}
  ],
  "objective": {"energy": 1e-4},
  "constraints": [{"surfaces": ["Floor"], "min": 50, "weight": 10}]
})";

TEST(OptimizeTool, FramesAreOnePngPerIterationStartingWithTheInitialDesign) {
  const std::string out = TempDir("frames");
  fs::create_directories(out);
  const std::string goals = out + "/goals.json";
  std::ofstream(goals) << kLampBoxGoals;
  const std::string frames = out + "/frames";
  constexpr int kIterations = 3;
  const ToolRun run =
      RunTool(kTool, {"--scene=" + kLampBox, "--goals=" + goals, "--out=" + out,
                      "--frames=" + frames, "--image_width=160", "--image_height=120",
                      "--max_iterations=" + std::to_string(kIterations)});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(out + "/report.json");
  const json report = json::parse(in, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(report.is_object()) << "no report.json";
  const int iterations = report["iterations"].get<int>();
  EXPECT_EQ(iterations, kIterations) << "the run stopped early (" << report["termination"]
                                     << "): choose a problem that needs more iterations";

  // Exactly frame_0000.png .. frame_<iterations>.png, nothing else (no
  // temporary files left behind).
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(frames)) names.insert(entry.path().filename());
  std::set<std::string> expected;
  for (int i = 0; i <= iterations; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    expected.insert(name);
  }
  EXPECT_EQ(names, expected) << "frames of a " << iterations << "-iteration run";
  EXPECT_EQ(names.size(), static_cast<size_t>(kIterations + 1));

  std::vector<Decoded> decoded;
  for (const std::string& name : expected) {
    decoded.push_back(DecodePng(frames + "/" + name));
    EXPECT_EQ(decoded.back().width, 160) << name << " is not a 160 x 120 PNG";
    EXPECT_EQ(decoded.back().height, 120) << name;
  }
  // Frame 0 and before.png both show the initial design from the same
  // camera at the same size and display mapping.
  const Decoded before = DecodePng(out + "/before.png");
  ASSERT_EQ(before.width, 160) << "before.png";
  ASSERT_FALSE(decoded.empty());
  EXPECT_LE(MaxByteDifference(decoded.front(), before), 1) << "frame_0000.png vs before.png";
  // The design changed, and the frames show it.
  EXPECT_GT(MaxByteDifference(decoded.front(), decoded.back()), 0) << "first and last frame equal";
  EXPECT_NE(run.err.find("wrote " + std::to_string(iterations + 1) + " frames"), std::string::npos)
      << run.err;
  fs::remove_all(out);
}

TEST(OptimizeTool, FrameWriteFailureStopsTheRunNamingTheFile) {
  const std::string out = TempDir("frames_fail");
  const std::string frames = out + "/frames";
  fs::create_directories(frames + "/frame_0000.png");  // A folder where the frame goes.
  const std::string goals = out + "/goals.json";
  std::ofstream(goals) << kLampBoxGoals;
  const ToolRun run = RunTool(kTool, {"--scene=" + kLampBox, "--goals=" + goals, "--out=" + out,
                                      "--frames=" + frames, "--max_iterations=3"});
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find(frames + "/frame_0000.png"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(frames + "/frame_0001.png")) << "the run went on";
  EXPECT_FALSE(fs::exists(out + "/report.json")) << "a failed run wrote a report";

  // A --frames path that cannot be a folder fails before any work.
  std::ofstream(out + "/plain_file") << "x";
  const ToolRun early = RunTool(kTool, {"--scene=" + kLampBox, "--goals=" + goals, "--out=" + out,
                                        "--frames=" + out + "/plain_file/frames"});
  EXPECT_EQ(early.exit_code, 1) << early.err;
  EXPECT_NE(early.err.find(out + "/plain_file"), std::string::npos) << early.err;
  fs::remove_all(out);
}

TEST(OptimizeTool, QuietPrintsNoProgress) {
  const std::string out = TempDir("quiet");
  fs::create_directories(out);
  const std::string goals = out + "/goals.json";
  std::ofstream(goals) << kLampBoxGoals;
  const ToolRun run = RunTool(kTool, {"--scene=" + kLampBox, "--goals=" + goals, "--out=" + out,
                                      "--max_iterations=2", "--quiet", "--noimages"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* phase : {"refinement", "influence factors", "BFGS iteration", "variables"})
    EXPECT_EQ(run.err.find(phase), std::string::npos) << phase << " printed with --quiet:\n"
                                                      << run.err;
  fs::remove_all(out);
}

// Every broken goals file: exit 1, a message naming the file, no output.
// The scene each is read against comes from testdata/goals/bad/README.md.
TEST(OptimizeTool, RejectsEveryBadGoalsFileNamingIt) {
  const std::string bad_dir = kTestdata + "/goals/bad";
  const std::string table = Slurp(bad_dir + "/README.md");
  std::map<std::string, std::string> scene_of;
  const std::regex row(R"(\| `([^`]+\.json)` \| `([^`]+)` \|)");
  for (auto it = std::sregex_iterator(table.begin(), table.end(), row);
       it != std::sregex_iterator(); ++it)
    scene_of[(*it)[1]] = (*it)[2];
  ASSERT_FALSE(scene_of.empty()) << "no table rows in " << bad_dir << "/README.md";
  int files = 0;
  const std::string out = TempDir("bad_goals");
  for (const auto& entry : fs::directory_iterator(bad_dir)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const std::string name = entry.path().filename().string();
    ASSERT_TRUE(scene_of.count(name)) << name << " has no row in README.md";
    const ToolRun run = RunTool(kTool, {"--scene=" + kTestdata + "/" + scene_of[name],
                                        "--goals=" + entry.path().string(), "--out=" + out});
    EXPECT_EQ(run.exit_code, 1) << name << " (-1 means it crashed)\nstderr: " << run.err;
    EXPECT_NE(run.err.find(name + ": "), std::string::npos)
        << name << ": stderr does not name the file:\n"
        << run.err;
    EXPECT_FALSE(fs::exists(out + "/report.json")) << name << ": wrote a report";
  }
  EXPECT_EQ(files, static_cast<int>(scene_of.size())) << "README rows and files differ";
  EXPECT_GE(files, 19);
  fs::remove_all(out);
}

TEST(OptimizeTool, BadFlagsExitTwoNamingTheFlag) {
  const std::string out = TempDir("bad_flags");
  for (const std::string& flag :
       {std::string("--max_iterations=-5"), std::string("--bf_threshold=0"),
        std::string("--rounds=0"), std::string("--rounds=11"),
        std::string("--cluster_source_error_factor=-0.1"),
        std::string("--cluster_source_error_factor=1.5"), std::string("--max_links=-1"),
        std::string("--near_occluder_bf_factor=-0.1"),
        std::string("--near_occluder_bf_factor=1.5")}) {
    const ToolRun run = RunTool(kTool, {flag, "--goals=" + kGoals, "--out=" + out});
    EXPECT_EQ(run.exit_code, 2) << flag << "\nstderr: " << run.err;
    const std::string name = flag.substr(0, flag.find('='));
    EXPECT_NE(run.err.find(name), std::string::npos) << flag << ": " << run.err;
  }
  const ToolRun stray = RunTool(kTool, {"--goals=" + kGoals, "--out=" + out, "stray"});
  EXPECT_EQ(stray.exit_code, 2) << stray.err;
  EXPECT_NE(stray.err.find("stray"), std::string::npos) << stray.err;
  EXPECT_FALSE(fs::exists(out + "/report.json"));
  fs::remove_all(out);
}

// --clustering and --cluster_source_error_factor reach the refinement: the
// fresh solve's links (solution.json totals) on the lamp box have no
// cluster links without clustering, and a factor of 1 (the flux bound
// alone) lets more non-flat clusters take links than 0 (flat ones only).
TEST(OptimizeTool, ClusteringFlagsReachTheRefinement) {
  const std::string out = TempDir("clustering");
  fs::create_directories(out);
  const std::string goals = out + "/goals.json";
  std::ofstream(goals) << kLampBoxGoals;
  auto cluster_links = [&](const std::vector<std::string>& flags) -> int64_t {
    std::vector<std::string> args = {"--scene=" + kLampBox,
                                     "--goals=" + goals,
                                     "--out=" + out + "/run",
                                     "--max_iterations=0",
                                     "--rounds=1",
                                     "--noimages",
                                     "--quiet"};
    args.insert(args.end(), flags.begin(), flags.end());
    const ToolRun run = RunTool(kTool, args);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    std::ifstream in(out + "/run/solution.json");
    const json solution = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!solution.is_object() || !solution["totals"].contains("cluster_links")) {
      ADD_FAILURE() << "no solution.json totals.cluster_links: " << run.err;
      return -1;
    }
    return solution["totals"]["cluster_links"].get<int64_t>();
  };
  EXPECT_EQ(cluster_links({"--clustering=false"}), 0);
  const int64_t flat = cluster_links({"--clustering", "--cluster_source_error_factor=0"});
  const int64_t any = cluster_links({"--clustering", "--cluster_source_error_factor=1"});
  EXPECT_GT(flat, 0);
  EXPECT_GT(any, flat) << "--cluster_source_error_factor did not change the links";
  fs::remove_all(out);
}

TEST(OptimizeTool, MissingGoalsFileExitsOneNamingIt) {
  const std::string out = TempDir("missing");
  const std::string missing = out + "_no_such_goals.json";
  const ToolRun run = RunTool(kTool, {"--goals=" + missing, "--out=" + out});
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find(missing), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out + "/report.json"));
  fs::remove_all(out);
}

// A Blender scene (material slots, double-sided desk) goes
// through the optimiser and back into a glTF: the writer matches the
// reader's surface names ("Room/Wall", "Desk (back)") to their nodes.
TEST(OptimizeTool, OptimizesABlenderExport) {
  const std::string out = TempDir("blender");
  fs::create_directories(out);
  const std::string goals = out + "/goals.json";
  std::ofstream(goals) << R"({"variables": [
      {"surface": "PanelA", "emission": {"min": 0, "max": 2000}},
      {"surface": "Room/Wall", "reflectance": {"min": 0.2, "max": 0.9}}],
    "objective": {"energy": 0.0001},
    "constraints": [{"surfaces": ["Desk"], "quantity": "illuminance", "aggregate": "mean",
                     "min": 150, "weight": 10}],
    "solver": {"max_iterations": 2, "max_time_s": 60, "barrier_weight": 0.0001,
               "adaptation": "fixed"}})";
  const ToolRun run =
      RunTool(kTool, {"--scene=" + kTestdata + "/blender/office_inward.glb", "--goals=" + goals,
                      "--out=" + out + "/run", "--quiet", "--images=false"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err.find("does not match"), std::string::npos) << run.err;
  EXPECT_TRUE(fs::exists(out + "/run/optimized.gltf"));
  const json solution = json::parse(Slurp(out + "/run/solution.json"));
  EXPECT_TRUE(solution.contains("energy"));
  fs::remove_all(out);
}

}  // namespace
