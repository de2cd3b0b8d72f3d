// The targets file: the repository's own, and what a bad one says.
#include "radiopt/bench/targets.h"

#include <gtest/gtest.h>

#include <cmath>

namespace radiopt {
namespace {

constexpr char kTargets[] = R"({
  "accuracy": {"max_relative_error": 0.02},
  "optimizer": {
    "targets": [
      {"name": "fast linear", "design": "linear", "min_variables": 0, "limit_s": 1.0},
      {"name": "big mixed", "design": "nonlinear", "min_variables": 8, "limit_s": 10.0}
    ],
    "none": "no target"
  }
})";

TEST(Targets, ReadsTheRepositorysFile) {
  StatusOr<BenchTargets> targets = ReadTargetsFile(RADIOPT_BENCH_DIR "/targets.json");
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  EXPECT_EQ(targets->max_relative_error, 0.01);
  ASSERT_EQ(targets->optimizer.size(), 2u);
  EXPECT_TRUE(targets->optimizer[0].linear);
  EXPECT_EQ(targets->optimizer[0].limit_s, 1.0);
  EXPECT_FALSE(targets->optimizer[1].linear);
  EXPECT_EQ(targets->optimizer[1].min_variables, 8);
  EXPECT_EQ(targets->optimizer[1].limit_s, 10.0);
  EXPECT_EQ(targets->truth.max_l1_relative, 0.01);
  EXPECT_EQ(targets->truth.max_point_abs_relative, 0.03);
  EXPECT_EQ(targets->optimizer[0].iteration_limit_s, 0.0);
  EXPECT_EQ(targets->optimizer[1].iteration_limit_s, 0.08);
  EXPECT_EQ(targets->studio.max_latency_ms_median, 100.0);
}

TEST(Targets, StudioTargetIsOptionalButCheckedWhenGiven) {
  StatusOr<BenchTargets> without = ParseTargets(kTargets, "t.json");
  ASSERT_TRUE(without.ok()) << without.status().ToString();
  EXPECT_EQ(without->studio.max_latency_ms_median, 0.0);
  std::string text = kTargets;
  text.insert(text.rfind('}'), R"(, "studio": {"max_latency_ms_median": 120})");
  StatusOr<BenchTargets> with = ParseTargets(text, "t.json");
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  EXPECT_EQ(with->studio.max_latency_ms_median, 120.0);
  for (const char* bad : {R"({"max_latency_ms_median": -1})", R"({"max_latency_ms_median": "1"})",
                          R"({"max_latency_ms": 100})", R"({})"}) {
    std::string bad_text = kTargets;
    bad_text.insert(bad_text.rfind('}'), std::string(", \"studio\": ") + bad);
    StatusOr<BenchTargets> parsed = ParseTargets(bad_text, "t.json");
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.status().message().find("t.json: studio"), std::string::npos)
        << parsed.status().message();
  }
}

TEST(Targets, TruthTargetsAreOptionalButCheckedWhenGiven) {
  std::string text = kTargets;
  text.insert(text.rfind('}'), R"(, "truth": {"max_l1_relative": 0.02, "max_surface_relative": 0.1,
    "max_energy_difference": 0.004, "max_point_rms_relative": 0.03, "max_point_abs_relative": 0.3})");
  StatusOr<BenchTargets> targets = ParseTargets(text, "t.json");
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  EXPECT_EQ(targets->truth.max_l1_relative, 0.02);
  EXPECT_EQ(targets->truth.max_energy_difference, 0.004);
  EXPECT_EQ(targets->truth.max_point_abs_relative, 0.3);
  const std::string bad_value =
      text.substr(0, text.find("0.004")) + "4" + text.substr(text.find("0.004") + 5);
  EXPECT_NE(
      ParseTargets(bad_value, "t.json").status().message().find("truth.max_energy_difference"),
      std::string::npos);
  const std::string missing = text.substr(0, text.find(", \"max_point_abs_relative\"")) + "}\n}";
  EXPECT_NE(ParseTargets(missing, "t.json").status().message().find("max_point_abs_relative"),
            std::string::npos);
}

TEST(Targets, JudgesTheTimePerIterationConvergedOrNot) {
  StatusOr<BenchTargets> targets = ParseTargets(R"({
    "accuracy": {"max_relative_error": 0.02},
    "optimizer": {"targets": [{"name": "quick steps", "design": "nonlinear", "min_variables": 1,
                               "limit_s": 10.0, "iteration_limit_s": 0.08}], "none": ""}})",
                                                "t.json");
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  OptimizerTimes run{false, 14, false, 52.7, 55.0, 0.263};
  TargetVerdict v = JudgeOptimizerRun(*targets, run);
  EXPECT_EQ(v.iteration_limit_s, 0.08);
  EXPECT_FALSE(v.holds_per_iteration);  // 0.263 s >= 0.08 s.
  run.time_per_iteration_s = 0.05;
  EXPECT_TRUE(
      JudgeOptimizerRun(*targets, run).holds_per_iteration);  // Not converged: still judged.
  EXPECT_FALSE(JudgeOptimizerRun(*targets, run).holds_optimizer_phase);
  // A target without the key judges no time per iteration.
  StatusOr<BenchTargets> plain = ParseTargets(kTargets, "t.json");
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(JudgeOptimizerRun(*plain, run).holds_per_iteration);
}

TEST(Targets, JudgesEachRunByTheFirstTargetThatApplies) {
  StatusOr<BenchTargets> targets = ParseTargets(kTargets, "t.json");
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  EXPECT_EQ(targets->max_relative_error, 0.02);

  OptimizerTimes linear{true, 3, true, 0.4, 1.2};
  TargetVerdict v = JudgeOptimizerRun(*targets, linear);
  EXPECT_EQ(v.name, "fast linear");
  EXPECT_TRUE(v.applies);
  EXPECT_TRUE(v.holds_optimizer_phase);   // 0.4 < 1.
  EXPECT_FALSE(v.holds_including_setup);  // 1.2 >= 1.

  OptimizerTimes mixed{false, 8, true, 9.0, 9.5};
  v = JudgeOptimizerRun(*targets, mixed);
  EXPECT_EQ(v.name, "big mixed");
  EXPECT_TRUE(v.holds_optimizer_phase && v.holds_including_setup);
  mixed.converged = false;  // Stopped by max_iterations: fails however fast.
  EXPECT_FALSE(JudgeOptimizerRun(*targets, mixed).holds_optimizer_phase);

  OptimizerTimes small{false, 7, true, 0.1, 0.2};
  v = JudgeOptimizerRun(*targets, small);
  EXPECT_FALSE(v.applies);
  EXPECT_EQ(v.name, "no target");
}

TEST(Targets, ScalingTargetsAreReadAndJudgedOnTheSmallestRowLargeEnough) {
  StatusOr<BenchTargets> repo = ReadTargetsFile(RADIOPT_BENCH_DIR "/targets.json");
  ASSERT_TRUE(repo.ok()) << repo.status().ToString();
  ASSERT_EQ(repo->scaling.sizes.size(), 2u);
  EXPECT_EQ(repo->scaling.sizes[0].triangles, 100000);
  EXPECT_EQ(repo->scaling.sizes[1].max_total_s, 900.0);
  EXPECT_EQ(repo->scaling.max_links_exponent, 1.2);

  ScalingTargets targets;
  targets.sizes = {{"a", 1000, 10.0, 100.0}, {"b", 5000, 10.0, 100.0}, {"c", 9000, 1.0, 1.0}};
  targets.max_links_exponent = 1.2;
  // 1 200 is the smallest row >= 1 000 (the 3 000 row would fail); the
  // 6 000 row ran out of time; nothing reaches 9 000.
  const std::vector<ScalingPoint> rows = {
      {3000, true, 50.0, 10.0}, {1200, true, 9.0, 99.0}, {6000, false, 0.0, 0.0}};
  const std::vector<ScalingVerdict> v = JudgeScaling(targets, rows, 1.25);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].verdict, "holds");
  EXPECT_EQ(v[0].row_triangles, 1200);
  EXPECT_EQ(v[1].verdict, "FAILS");
  EXPECT_EQ(v[1].row_triangles, 6000);
  EXPECT_EQ(v[2].verdict, "not measured");
  EXPECT_EQ(v[3].verdict, "FAILS");  // 1.25 > 1.2.
  EXPECT_EQ(JudgeScaling(targets, rows, 1.2)[3].verdict, "holds");
  EXPECT_EQ(JudgeScaling(targets, rows, std::nan(""))[3].verdict, "not measured");
  EXPECT_EQ(JudgeScaling(targets, {{1200, true, 10.5, 1.0}}, 1.0)[0].verdict, "FAILS");

  const std::string bad =
      std::string(kTargets).insert(std::string(kTargets).rfind('}'),
                                   R"(, "scaling": {"max_links_exponent": 1.2, "targets": [
          {"name": "x", "triangles": 0, "max_total_s": 1, "max_peak_rss_mib": 1}]})");
  EXPECT_NE(ParseTargets(bad, "t.json").status().message().find("scaling.targets[0].triangles"),
            std::string::npos)
      << ParseTargets(bad, "t.json").status();
}

TEST(Targets, BadFilesNameTheFileAndTheKey) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"{", "t.json: not valid JSON"},
      {R"({"accuracy": {"max_relative_error": 0.01}})", "t.json: missing key 'optimizer'"},
      {R"({"accuracy": {"max_relative_error": 1.5}, "optimizer": {"targets": [], "none": ""}})",
       "accuracy.max_relative_error must be a number in (0, 1)"},
      {R"({"accuracy": {"max_relative_error": 0.01, "speed": 1},
           "optimizer": {"targets": [], "none": ""}})",
       "t.json: accuracy: unknown key 'speed'"},
      {R"({"accuracy": {"max_relative_error": 0.01}, "optimizer": {"none": "", "targets": [
          {"name": "a", "design": "linear", "min_variables": 0, "limit_s": 1,
           "iteration_limit_s": 0}]}})",
       "t.json: optimizer.targets[0].iteration_limit_s must be a number of seconds > 0"},
      {R"({"accuracy": {"max_relative_error": 0.01}, "optimizer": {"none": "", "targets": [
           {"name": "x", "design": "linear", "min_variables": 0, "limit_s": 0}]}})",
       "optimizer.targets[0].limit_s must be a number of seconds > 0"},
      {R"({"accuracy": {"max_relative_error": 0.01}, "optimizer": {"none": "", "targets": [
           {"name": "x", "design": "quadratic", "min_variables": 0, "limit_s": 1}]}})",
       "optimizer.targets[0].design must be \"linear\" or \"nonlinear\""},
  };
  for (const Case& c : cases) {
    StatusOr<BenchTargets> targets = ParseTargets(c.text, "t.json");
    ASSERT_FALSE(targets.ok()) << c.text;
    EXPECT_EQ(targets.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(targets.status().message().find(c.expected), std::string::npos)
        << targets.status().message();
  }
}

}  // namespace
}  // namespace radiopt
