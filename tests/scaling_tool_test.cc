// Runs radiopt_bench --suite=scaling on a tiny ladder (bench.json's scaling
// keys, the fits, the targets), and the documented end-to-end command on a
// small floor: --write_scaling_scene, then radiopt_optimize on what it wrote.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "radiopt/bench/metrics.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/procedural_scene.h"
#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using radiopt_testing::RunTool;
using radiopt_testing::Slurp;
using radiopt_testing::ToolRun;

const std::string kBench = radiopt_testing::ToolPath("radiopt_bench");
const std::string kOptimize = radiopt_testing::ToolPath("radiopt_optimize");

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("radiopt_scaling_tool_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

TEST(ScalingTool, TinyLadderWritesRowsFitsAndTargets) {
  const std::string out = TempDir("suite");
  // No address-space cap: under AddressSanitizer (the test command's
  // hardening phase) the shadow memory alone is beyond any cap, and every
  // row would fail; the cap has its own test below.
  const ToolRun run = RunTool(
      kBench, {"--suite=scaling", "--scaling_sizes=1x2x1:1:4,1x1x1:1:4", "--scaling_threshold=1e-3",
               "--scaling_max_run_seconds=600", "--scaling_max_memory_mib=0",
               "--scaling_accuracy_max_triangles=500", "--plots=false", "--out=" + out});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("fitted exponents against input triangles"), std::string::npos) << run.out;
  const json doc = json::parse(Slurp(out + "/bench.json"));
  ASSERT_TRUE(doc.contains("scaling")) << doc.dump();
  const json& scaling = doc["scaling"];
  EXPECT_EQ(doc["flags"]["scaling_sizes"], "1x2x1:1:4,1x1x1:1:4");

  // Smallest first, clustering on and off per size.
  radiopt::ProceduralBuildingOptions one;
  one.rooms_x = one.rooms_z = 1;
  one.workstations_per_room = 1;
  one.segments = 4;
  radiopt::ProceduralBuildingOptions two = one;
  two.rooms_x = 2;
  const std::vector<int64_t> triangles = {radiopt::BuildingTriangles(one),
                                          radiopt::BuildingTriangles(two)};
  ASSERT_LE(triangles[0], 500);
  ASSERT_GT(triangles[1], 500);
  ASSERT_EQ(scaling["rows"].size(), 4u) << scaling.dump(1);
  std::vector<double> x, links, time;
  for (size_t k = 0; k < 4; ++k) {
    const json& row = scaling["rows"][k];
    SCOPED_TRACE(row.dump());
    EXPECT_EQ(row["triangles"].get<int64_t>(), triangles[k / 2]);
    EXPECT_EQ(row["clustering"].get<bool>(), k % 2 == 0);
    for (const char* key : {"size", "rooms", "timed_out", "skipped", "load_1min", "role"})
      EXPECT_TRUE(row.contains(key)) << key;
    ASSERT_TRUE(row["ok"].get<bool>());
    for (const char* key :
         {"clusters", "leaves", "links", "cluster_links", "light_links", "link_budget_reached",
          "setup_s", "lights_s", "refine_s", "solve_s", "total_s", "cpu_s", "peak_rss_mib"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_GT(row["leaves"].get<int>(), 0);
    EXPECT_GT(row["links"].get<int64_t>(), 0);
    EXPECT_GT(row["peak_rss_mib"].get<double>(), 0.0);
    EXPECT_GT(row["cpu_s"].get<double>(), 0.0);
    EXPECT_NEAR(row["bytes_per_link"].get<double>(),
                (row["peak_rss_mib"].get<double>() - row["baseline_rss_mib"].get<double>()) *
                    1048576.0 / (row["links"].get<double>() + row["light_links"].get<double>()),
                1e-6 * std::abs(row["bytes_per_link"].get<double>()));
    // Only the small size (<= 500 triangles) has an error against its reference.
    EXPECT_EQ(row.contains("error"), triangles[k / 2] <= 500);
    if (k % 2 == 0) {
      x.push_back(row["triangles"].get<double>());
      links.push_back(row["links"].get<double>());
      time.push_back(row["total_s"].get<double>());
    }
  }
  ASSERT_EQ(scaling["references"].size(), 1u);
  EXPECT_EQ(scaling["references"][0]["role"], "reference");
  EXPECT_DOUBLE_EQ(scaling["references"][0]["bf_threshold"].get<double>(), 1e-4);

  // The fits are FitPowerLaw of the rows.
  const radiopt::PowerLawFit links_fit = radiopt::FitPowerLaw(x, links);
  ASSERT_TRUE(links_fit.ok);
  EXPECT_NEAR(scaling["fits"]["links_clustered"]["exponent"].get<double>(), links_fit.exponent,
              1e-9 * std::abs(links_fit.exponent));
  EXPECT_EQ(scaling["fits"]["links_clustered"]["points"], 2);
  EXPECT_NEAR(scaling["fits"]["time_clustered"]["exponent"].get<double>(),
              radiopt::FitPowerLaw(x, time).exponent, 1e-6);
  for (const char* f : {"time_unclustered", "links_unclustered"})
    EXPECT_EQ(scaling["fits"][f]["points"], 2) << f;

  // bench/targets.json's two sizes are not reached; the exponent is judged.
  ASSERT_EQ(scaling["targets"].size(), 3u);
  EXPECT_EQ(scaling["targets"][0]["verdict"], "not measured");
  EXPECT_EQ(scaling["targets"][1]["verdict"], "not measured");
  EXPECT_EQ(scaling["targets"][2]["verdict"],
            links_fit.exponent <= 1.2 ? std::string("holds") : std::string("FAILS"));
  EXPECT_TRUE(fs::exists(out + "/scaling.csv"));
  EXPECT_TRUE(fs::exists(out + "/scaling.dat"));
  EXPECT_TRUE(fs::exists(out + "/scaling.gp"));
  fs::remove_all(out);
}

// A run that fails (here: a 1 MiB memory cap) stays a row saying so, the
// larger sizes of its series are skipped rows, and nothing is fitted.
TEST(ScalingTool, AFailedRunIsReportedAndStopsItsSeries) {
  const std::string out = TempDir("capped");
  const ToolRun run =
      RunTool(kBench, {"--suite=scaling", "--scaling_sizes=1x1x1:1:4,1x2x1:1:4",
                       "--scaling_max_memory_mib=1", "--scaling_unclustered=false",
                       "--scaling_accuracy_max_triangles=0", "--plots=false", "--out=" + out});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const json scaling = json::parse(Slurp(out + "/bench.json"))["scaling"];
  ASSERT_EQ(scaling["rows"].size(), 2u) << scaling.dump(1);
  EXPECT_FALSE(scaling["rows"][0]["ok"].get<bool>());
  EXPECT_FALSE(scaling["rows"][0]["skipped"].get<bool>());
  EXPECT_FALSE(scaling["rows"][0]["message"].get<std::string>().empty());
  EXPECT_FALSE(scaling["rows"][1]["ok"].get<bool>());
  EXPECT_TRUE(scaling["rows"][1]["skipped"].get<bool>());
  EXPECT_TRUE(scaling["references"].empty());
  EXPECT_EQ(scaling["fits"]["links_clustered"]["points"], 0);
  EXPECT_TRUE(scaling["fits"]["links_clustered"]["exponent"].is_null());
  EXPECT_EQ(scaling["targets"].back()["verdict"], "not measured");
  EXPECT_NE(run.out.find("SKIPPED"), std::string::npos) << run.out;
  fs::remove_all(out);
}

TEST(ScalingTool, BadSizeExitsTwoNamingTheFlag) {
  const ToolRun run = RunTool(kBench, {"--suite=scaling", "--scaling_sizes=huge"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--scaling_sizes: 'huge'"), std::string::npos) << run.err;
  const ToolRun write = RunTool(kBench, {"--write_scaling_scene=1x1", "--out=/tmp/never"});
  EXPECT_EQ(write.exit_code, 2);
  EXPECT_NE(write.err.find("--write_scaling_scene"), std::string::npos) << write.err;
}

// The documented end-to-end command (README "Scaling"), on a two-room floor.
TEST(ScalingTool, WrittenFloorOptimisesEndToEnd) {
  const std::string dir = TempDir("floor");
  const ToolRun write = RunTool(kBench, {"--write_scaling_scene=1x2x1:1:4", "--out=" + dir});
  ASSERT_EQ(write.exit_code, 0) << write.out << write.err;
  EXPECT_NE(write.out.find("radiopt_optimize --scene=" + dir + "/building.glb"), std::string::npos)
      << write.out;
  radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(dir + "/building.glb");
  ASSERT_TRUE(scene.ok()) << scene.status();
  const json goals = json::parse(Slurp(dir + "/goals.json"));
  ASSERT_EQ(goals["variables"].size(), 4u);
  for (const json& v : goals["variables"])
    EXPECT_GE(scene->FindSurface(v["surface"].get<std::string>()), 0) << v.dump();

  const ToolRun optimize =
      RunTool(kOptimize, {"--scene=" + dir + "/building.glb", "--goals=" + dir + "/goals.json",
                          "--out=" + dir + "/optimize", "--images=false", "--threads=1",
                          "--rounds=1", "--quiet"});
  ASSERT_EQ(optimize.exit_code, 0) << optimize.out << optimize.err;
  const json report = json::parse(Slurp(dir + "/optimize/report.json"));
  ASSERT_TRUE(report.contains("constraints") || report.contains("goals")) << report.dump(1);
  // The desk goal holds on the fresh solve of the final design: the goal's
  // weight is enough against the energy term.
  ASSERT_EQ(report["grid_goals"].size(), 1u) << report.dump(1);
  const json& desk = report["grid_goals"][0];
  EXPECT_TRUE(desk["satisfied"].get<bool>()) << desk.dump(1);
  EXPECT_GE(desk["achieved"].get<double>(), 495.0) << desk.dump(1);
  EXPECT_GT(desk["achieved"].get<double>(), desk["initial"].get<double>()) << desk.dump(1);
  fs::remove_all(dir);
}

}  // namespace
