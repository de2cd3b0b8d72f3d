// MakeBenchPlan's checks and one whole, small RunBench on the analytic scenes.
#include "radiopt/bench/bench.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "radiopt/base/file_util.h"

namespace radiopt {
namespace {

using nlohmann::json;

BenchOptions TestOptions() {
  BenchOptions o;
  o.testdata_dir = RADIOPT_TESTDATA_DIR;
  o.peers_dir = RADIOPT_TESTDATA_DIR "/peers";
  o.bench_dir = RADIOPT_BENCH_DIR;
  o.optimizer_scene = RADIOPT_TESTDATA_DIR "/default/conference_room.gltf";
  return o;
}

TEST(MakeBenchPlan, DefaultsMakeTheSweepsAndReferences) {
  StatusOr<BenchPlan> plan = MakeBenchPlan(TestOptions());
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->suites.size(), 6u);
  ASSERT_EQ(plan->sweeps.size(), 4u);
  // Coarsest first; the references finer than every value.
  EXPECT_EQ(plan->sweeps[0].parameter, "bf_threshold");
  EXPECT_EQ(plan->sweeps[0].values.front(), 3e-3);
  EXPECT_DOUBLE_EQ(plan->sweeps[0].reference_value, 3e-6);  // 3e-5 / --reference_factor 10.
  EXPECT_EQ(plan->sweeps[2].values.front(), 1.0);           // Fewest samples first.
  EXPECT_EQ(plan->sweeps[2].reference_value, 256.0);
  EXPECT_EQ(plan->optimizer_goals.front(), RADIOPT_TESTDATA_DIR "/goals/default.json");
  ASSERT_EQ(plan->floors.size(), 4u);
  EXPECT_EQ(plan->floors[3].subdivision, 2);
}

// The truth suite is asked for by name only (it takes minutes), with the
// three experiments' goals by default.
TEST(MakeBenchPlan, TruthSuiteIsNamedExplicitly) {
  BenchOptions o = TestOptions();
  EXPECT_FALSE(MakeBenchPlan(o)->Wants("truth"));
  o.suite = "truth";
  StatusOr<BenchPlan> plan = MakeBenchPlan(o);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_TRUE(plan->Wants("truth"));
  ASSERT_EQ(plan->truth_goals.size(), 3u);
  EXPECT_EQ(plan->truth_goals[2], RADIOPT_TESTDATA_DIR "/goals/private.json");
  ASSERT_EQ(MakeSuites(*plan).size(), 1u);
  EXPECT_EQ(MakeSuites(*plan)[0]->name(), "truth");
}

// The scaling suite is asked for by name only; its ladder sorted by size.
TEST(MakeBenchPlan, ScalingSizesAreTriangleCountsOrLayouts) {
  BenchOptions o = TestOptions();
  EXPECT_FALSE(MakeBenchPlan(o)->Wants("scaling"));
  o.suite = "scaling";
  o.scaling_sizes = "10k,1x1x1:1:4,2.5k,2x3x1";
  StatusOr<BenchPlan> plan = MakeBenchPlan(o);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(MakeSuites(*plan).size(), 1u);
  EXPECT_EQ(MakeSuites(*plan)[0]->name(), "scaling");
  ASSERT_EQ(plan->scaling_sizes.size(), 4u);
  EXPECT_EQ(plan->scaling_sizes[0].spec, "1x1x1:1:4");
  EXPECT_EQ(plan->scaling_sizes[0].building.workstations_per_room, 1);
  EXPECT_EQ(plan->scaling_sizes[0].building.segments, 4);
  EXPECT_EQ(plan->scaling_sizes[1].spec, "2.5k");
  EXPECT_GE(plan->scaling_sizes[1].triangles, 2500);
  EXPECT_EQ(plan->scaling_sizes[3].spec, "10k");
  EXPECT_GE(plan->scaling_sizes[3].triangles, 10000);
  for (size_t k = 1; k < plan->scaling_sizes.size(); ++k)
    EXPECT_LE(plan->scaling_sizes[k - 1].triangles, plan->scaling_sizes[k].triangles);
  const StatusOr<ScalingSize> layout = ParseScalingSize("2x3x1");
  ASSERT_TRUE(layout.ok());
  EXPECT_EQ(layout->building.storeys, 2);
  EXPECT_EQ(layout->building.rooms_x, 3);
  EXPECT_EQ(layout->building.rooms_z, 1);
  EXPECT_EQ(layout->triangles, BuildingTriangles(layout->building));
  const StatusOr<ScalingSize> million = ParseScalingSize("1M");
  ASSERT_TRUE(million.ok());
  EXPECT_GE(million->triangles, 1000000);
  for (const char* bad : {"", "0", "1x1x1:", "1x1x1:1:4:2", "1x1x1junk", "3e7", "1kk", "-1k"})
    EXPECT_FALSE(ParseScalingSize(bad).ok()) << bad;
}

TEST(MakeBenchPlan, BadOptionsNameTheFlagAndValue) {
  struct Case {
    std::function<void(BenchOptions*)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](BenchOptions* o) { o->suite = "analytic,fast"; }, "--suite: unknown suite 'fast'"},
      {[](BenchOptions* o) { o->thresholds = "1e-3,2"; },
       "--thresholds: '2' must be a number in (0, 1)"},
      {[](BenchOptions* o) { o->visibility_samples = "4,2.5"; },
       "--visibility_samples: '2.5' must be an integer in 1..4096"},
      {[](BenchOptions* o) { o->reference_visibility_samples = 64; },
       "--reference_visibility_samples=64 must be in 1..65536 and more than every"},
      {[](BenchOptions* o) { o->repeat = 0; }, "--repeat=0 must be in 1..100"},
      {[](BenchOptions* o) { o->scaling_cluster_source_error_factor = 2; },
       "--scaling_cluster_source_error_factor=2 must be in [0, 1]"},
      {[](BenchOptions* o) { o->large_floors = "4x3"; }, "--large_floors: '4x3' must read"},
      {[](BenchOptions* o) { o->sweeps = "bf_threshold,speed"; },
       "--sweeps: unknown setting 'speed'"},
      {[](BenchOptions* o) { o->optimizer_max_iterations = -2; },
       "--optimizer_max_iterations=-2 must be -1 or in 0..100000"},
      {[](BenchOptions* o) { o->gradient_step = 0.5; }, "--gradient_step=0.5 must be in (0, 0.25]"},
      {[](BenchOptions* o) { o->truth_photons = 10; }, "--truth_photons=10 must be in 1000.."},
      {[](BenchOptions* o) { o->truth_paths_per_point = 0; },
       "--truth_paths_per_point=0 must be in 1000.."},
      {[](BenchOptions* o) { o->scaling_sizes = "1k,big"; },
       "--scaling_sizes: 'big' must be a triangle count"},
      {[](BenchOptions* o) { o->scaling_sizes = "1x2"; },
       "--scaling_sizes: '1x2' must be a triangle count"},
      {[](BenchOptions* o) { o->scaling_sizes = "1x1x1:9"; },
       "--scaling_sizes: '1x1x1:9': ProceduralBuildingOptions"},
      {[](BenchOptions* o) { o->scaling_threshold = 1.0; }, "--scaling_threshold=1 must be in"},
      {[](BenchOptions* o) { o->scaling_max_run_seconds = 0; },
       "--scaling_max_run_seconds=0 must be in 1..86400"},
      {[](BenchOptions* o) { o->scaling_max_memory_mib = -1; }, "--scaling_max_memory_mib=-1"},
  };
  for (const Case& c : cases) {
    BenchOptions o = TestOptions();
    c.change(&o);
    StatusOr<BenchPlan> plan = MakeBenchPlan(o);
    ASSERT_FALSE(plan.ok()) << c.expected;
    EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(plan.status().message().find(c.expected), std::string::npos)
        << plan.status().message();
  }
}

std::string TempDir(const std::string& name) {
  const char* tmp = std::getenv("TEST_TMPDIR");
  return std::string(tmp ? tmp : "/tmp") + "/radiopt_bench_test_" + name + "_" +
         std::to_string(getpid());
}

// The analytic scenes at one threshold: every row's error against its
// closed form, bench.json's and bench.csv's shape.
TEST(RunBench, AnalyticSuiteWritesRowsWithClosedFormErrors) {
  BenchOptions o = TestOptions();
  o.suite = "analytic";
  o.sweeps = "bf_threshold";
  o.thresholds = "3e-3";
  o.repeat = 1;
  o.plots = false;
  o.out = TempDir("analytic");
  StatusOr<BenchPlan> plan = MakeBenchPlan(o);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  std::ostringstream log;
  const Status done = RunBench(*plan, log);
  ASSERT_TRUE(done.ok()) << done.ToString() << "\n" << log.str();

  StatusOr<std::string> text = ReadFileToString(o.out + "/bench.json");
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  const json doc = json::parse(*text);
  EXPECT_EQ(doc["tool"], "radiopt_bench");
  ASSERT_EQ(doc["scenes"].size(), 6u) << log.str();
  ASSERT_EQ(doc["runs"].size(), 6u);
  for (const json& row : doc["runs"]) {
    SCOPED_TRACE(row.dump());
    ASSERT_TRUE(row["ok"].get<bool>());
    EXPECT_EQ(row["role"], "sweep");
    EXPECT_EQ(row["bf_threshold"], 3e-3);
    EXPECT_GT(row["leaves"].get<int>(), 0);
    EXPECT_NEAR(row["links_per_leaf"].get<double>(),
                row["links"].get<double>() / row["leaves"].get<double>(), 1e-12);
    ASSERT_TRUE(row.contains("error_reference"));
    EXPECT_EQ(row["error_reference"].get<std::string>().rfind("analytic: ", 0), 0u);
    // bench/README.md: every analytic scene is within 6e-5 of its closed
    // form already at the coarsest threshold.
    EXPECT_LT(row["error"].get<double>(), 1e-4);
  }
  for (const json& scene : doc["scenes"]) {
    ASSERT_EQ(scene["sweeps"].size(), 1u);
    EXPECT_EQ(scene["sweeps"][0]["value_to_1pct"], 3e-3);  // The one run is within 1 %.
    EXPECT_FALSE(scene["time_to_1pct_s"].is_null());
  }
  StatusOr<std::string> csv = ReadFileToString(o.out + "/bench.csv");
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv->rfind("suite,scene,role,sweep,sweep_value,", 0), 0u);
  EXPECT_EQ(std::count(csv->begin(), csv->end(), '\n'), 7);  // Header + 6 rows.
  std::system(("rm -rf '" + o.out + "'").c_str());
}

TEST(RunBench, AMissingTargetsFileStopsBeforeAnythingRuns) {
  BenchOptions o = TestOptions();
  o.suite = "analytic";
  o.bench_dir = TempDir("no_bench_dir");
  o.out = TempDir("never_made");
  StatusOr<BenchPlan> plan = MakeBenchPlan(o);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  std::ostringstream log;
  const Status done = RunBench(*plan, log);
  ASSERT_FALSE(done.ok());
  EXPECT_NE(done.message().find(o.bench_dir + "/targets.json"), std::string::npos)
      << done.message();
  EXPECT_FALSE(ReadFileToString(o.out + "/bench.json").ok());
  EXPECT_EQ(access(o.out.c_str(), F_OK), -1);  // Not even the folder.
}

}  // namespace
}  // namespace radiopt
