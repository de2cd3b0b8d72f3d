#include "radiopt/output/report_json.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "radiopt/base/file_util.h"

namespace radiopt {
namespace {

using nlohmann::json;

OptimizationReport SampleReport() {
  OptimizationReport r;
  r.variables.push_back({"CeilingLight1", "emission", {8333.3333333333339}, {1234.5678901234567}});
  r.variables.push_back({"WallNorth", "reflectance", {0.6042}, {0.1}});
  r.variables.push_back({"Spot1", "flux", {1000.0}, {640.25}});
  r.variables.push_back({"Spot1", "direction", {0.0, -1.0, 0.0}, {0.6, -0.8, 0.0}});
  r.variables.push_back({"Spot1", "exponent", {15.0}, {37.125}});
  r.initial_objective = 3.25;
  r.final_objective = -1.0 / 3.0;
  r.terms = {{"energy", 1.44, 0.9}, {"impression private", 1.81, -1.2333333333333334}};
  ReportConstraint desk;
  desk.surfaces = {"DeskTop", "TableBase"};
  desk.quantity = "illuminance";
  desk.aggregate = "mean";
  desk.min = 150.0;
  desk.max = 400.0;
  desk.initial_value = 480.5;
  desk.model_value = 150.5;
  desk.achieved = 151.25;
  desk.satisfied = true;
  r.constraints.push_back(desk);
  ReportConstraint floor;
  floor.surfaces = {"Floor"};
  floor.quantity = "radiosity";
  floor.aggregate = "each";
  floor.equal = 20.0;
  floor.initial_value = 10.0;
  floor.achieved = 19.0;
  floor.satisfied = false;
  r.constraints.push_back(floor);
  r.iterations = 37;
  r.termination = "Function tolerance reached. |cost_change|/cost: 1e-09 <= 1e-08";
  r.time_s = 12.5;
  r.evaluations = 52;
  r.radiosity_solves = 51;
  r.influence_solves = 38;
  r.unconverged_radiosity_solves = 2;
  r.unconverged_influence_solves = 7;
  return r;
}

TEST(ReportJson, RoundTripsEveryFieldThroughNlohmannJson) {
  const OptimizationReport r = SampleReport();
  StatusOr<std::string> text = OptimizationReportToJson(r);
  ASSERT_TRUE(text.ok()) << text.status();
  const json j = json::parse(*text);

  // Exactly the schema's keys, in its order.
  std::vector<std::string> keys;
  const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(*text);
  for (auto it = ordered.begin(); it != ordered.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "variables", "objective", "constraints", "iterations", "termination",
                      "time_s", "evaluations", "radiosity_solves", "influence_solves",
                      "unconverged_radiosity_solves", "unconverged_influence_solves"}));

  ASSERT_EQ(j["variables"].size(), r.variables.size());
  for (size_t i = 0; i < r.variables.size(); ++i) {
    const json& v = j["variables"][i];
    EXPECT_EQ(v.size(), 4u) << v;
    EXPECT_EQ(v["target"], r.variables[i].target);
    EXPECT_EQ(v["kind"], r.variables[i].kind);
    if (r.variables[i].kind == "direction") {
      EXPECT_EQ(v["initial"].get<std::vector<double>>(), r.variables[i].initial_value);
      EXPECT_EQ(v["final"].get<std::vector<double>>(), r.variables[i].final_value);
    } else {
      // Bit-exact: doubles are written with full precision.
      EXPECT_EQ(v["initial"].get<double>(), r.variables[i].initial_value[0]) << v;
      EXPECT_EQ(v["final"].get<double>(), r.variables[i].final_value[0]) << v;
    }
  }
  EXPECT_EQ(j["objective"]["initial"].get<double>(), r.initial_objective);
  EXPECT_EQ(j["objective"]["final"].get<double>(), r.final_objective);
  ASSERT_EQ(j["objective"]["terms"].size(), 2u);
  EXPECT_EQ(j["objective"]["terms"]["impression private"]["final"].get<double>(),
            r.terms[1].final_value);
  EXPECT_EQ(j["objective"]["terms"]["energy"]["initial"].get<double>(), r.terms[0].initial_value);

  ASSERT_EQ(j["constraints"].size(), 2u);
  const json& desk = j["constraints"][0];
  EXPECT_EQ(desk["surfaces"], json({"DeskTop", "TableBase"}));
  EXPECT_EQ(desk["quantity"], "illuminance");
  EXPECT_EQ(desk["aggregate"], "mean");
  EXPECT_EQ(desk["target"], json({{"min", 150.0}, {"max", 400.0}}));
  EXPECT_EQ(desk["initial"].get<double>(), 480.5);
  EXPECT_EQ(desk["model"].get<double>(), 150.5);
  EXPECT_EQ(desk["achieved"].get<double>(), 151.25);
  EXPECT_EQ(desk["satisfied"], true);
  EXPECT_EQ(j["constraints"][1]["target"], json({{"equal", 20.0}}));
  EXPECT_EQ(j["constraints"][1]["satisfied"], false);

  EXPECT_EQ(j["iterations"], 37);
  EXPECT_EQ(j["termination"], r.termination);
  EXPECT_EQ(j["time_s"].get<double>(), 12.5);
  EXPECT_EQ(j["evaluations"], 52);
  EXPECT_EQ(j["radiosity_solves"], 51);
  EXPECT_EQ(j["influence_solves"], 38);
  EXPECT_EQ(j["unconverged_radiosity_solves"], 2);
  EXPECT_EQ(j["unconverged_influence_solves"], 7);
}

TEST(ReportJson, WarnsWhereTheModelAndTheFreshSolveDisagree) {
  OptimizationReport r = SampleReport();
  // Desk: model 150.5, fresh 151.25 (0.5 %): quiet. Floor: 19 against 19.
  r.constraints[1].model_value = 19.0;
  EXPECT_TRUE(ReportWarnings(r).empty());
  // 5 % is the limit: 20.0 vs 19 is 5.3 % off.
  r.constraints[1].model_value = 20.0;
  std::vector<std::string> w = ReportWarnings(r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("Floor radiosity each"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("20"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("+5.3 %"), std::string::npos) << w[0];
  r.constraints[1].model_value = 19.0 * 1.049;
  EXPECT_TRUE(ReportWarnings(r).empty());
  ReportGridGoal grid;
  grid.grid = "Task";
  grid.quantity = "uniformity";
  grid.min = 0.6;
  grid.model_value = 0.62;
  grid.achieved = std::numeric_limits<double>::quiet_NaN();
  r.grid_goals.push_back(grid);
  w = ReportWarnings(r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("grid Task uniformity: no value"), std::string::npos) << w[0];
  // Met in the model, not on the fresh solve: said even when close.
  r.grid_goals[0].achieved = 0.59;
  r.grid_goals[0].model_satisfied = true;
  r.grid_goals[0].satisfied = false;
  w = ReportWarnings(r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("met in the optimiser's model (0.62) but not on a fresh solve"),
            std::string::npos)
      << w[0];
  // Written to report.json only when there are any.
  r.warnings = w;
  StatusOr<std::string> text = OptimizationReportToJson(r);
  ASSERT_TRUE(text.ok()) << text.status();
  EXPECT_EQ(json::parse(*text)["warnings"], json(w));
  r.warnings.clear();
  text = OptimizationReportToJson(r);
  ASSERT_TRUE(text.ok()) << text.status();
  EXPECT_FALSE(json::parse(*text).contains("warnings"));
}

TEST(ReportJson, CombinesRoundsFirstInitialLastFinalCountersSummed) {
  OptimizationReport first = SampleReport();
  first.power_density_w_per_m2 = std::make_pair(12.0, 9.0);
  OptimizationReport last = SampleReport();
  for (ReportVariable& v : last.variables) {
    v.initial_value = v.final_value;  // Round 2 starts where round 1 ended.
    v.final_value[0] += 1.0;
  }
  last.initial_objective = first.final_objective;
  last.final_objective = -2.0;
  last.terms[0] = {"energy", 0.9, 0.5};
  last.constraints[0].initial_value = 151.25;
  last.constraints[0].achieved = 160.0;
  last.power_density_w_per_m2 = std::make_pair(9.0, 7.0);
  last.iterations = 20;
  last.time_s = 2.5;
  last.evaluations = 30;
  last.unconverged_influence_solves = 1;
  last.termination = "round two";
  StatusOr<OptimizationReport> combined = CombineRoundReports({first, last});
  ASSERT_TRUE(combined.ok()) << combined.status();
  EXPECT_EQ(combined->rounds, 2);
  EXPECT_EQ(combined->variables[0].initial_value, first.variables[0].initial_value);
  EXPECT_EQ(combined->variables[0].final_value, last.variables[0].final_value);
  EXPECT_EQ(combined->initial_objective, 3.25);
  EXPECT_EQ(combined->final_objective, -2.0);
  EXPECT_EQ(combined->terms[0].initial_value, 1.44);
  EXPECT_EQ(combined->terms[0].final_value, 0.5);
  EXPECT_EQ(combined->constraints[0].initial_value, 480.5);
  EXPECT_EQ(combined->constraints[0].achieved, 160.0);
  EXPECT_EQ(combined->power_density_w_per_m2->first, 12.0);
  EXPECT_EQ(combined->power_density_w_per_m2->second, 7.0);
  EXPECT_EQ(combined->iterations, 57);
  EXPECT_EQ(combined->time_s, 15.0);
  EXPECT_EQ(combined->evaluations, 82);
  EXPECT_EQ(combined->unconverged_influence_solves, 8);
  EXPECT_EQ(combined->termination, "round two");
  StatusOr<std::string> text = OptimizationReportToJson(*combined);
  ASSERT_TRUE(text.ok()) << text.status();
  EXPECT_EQ(json::parse(*text)["rounds"], 2);
  // One round is that round's report, written without "rounds".
  StatusOr<OptimizationReport> single = CombineRoundReports({first});
  ASSERT_TRUE(single.ok());
  EXPECT_EQ(single->rounds, 1);
  EXPECT_FALSE(json::parse(*OptimizationReportToJson(*single)).contains("rounds"));
  // Rounds of different problems are refused.
  last.variables.pop_back();
  EXPECT_FALSE(CombineRoundReports({first, last}).ok());
  EXPECT_FALSE(CombineRoundReports({}).ok());
}

TEST(ReportJson, WritesAtomicallyAndNonFiniteBecomesNull) {
  OptimizationReport r = SampleReport();
  r.time_s = std::numeric_limits<double>::quiet_NaN();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("radiopt_report_test_" + std::to_string(getpid()) + ".json"))
                               .string();
  Status status = WriteReportJson(path, r);
  ASSERT_TRUE(status.ok()) << status;
  StatusOr<std::string> text = ReadFileToString(path);
  ASSERT_TRUE(text.ok());
  const json j = json::parse(*text);
  EXPECT_TRUE(j["time_s"].is_null()) << j["time_s"];
  EXPECT_EQ(j["variables"].size(), 5u);
  std::filesystem::remove(path);
}

TEST(ReportJson, RejectsMalformedEntries) {
  OptimizationReport r = SampleReport();
  r.variables[0].kind = "colour";
  r.variables[3].final_value = {1.0};  // A direction with one number.
  r.terms.push_back({"energy", 0.0, 0.0});
  r.constraints[1].equal.reset();
  StatusOr<std::string> text = OptimizationReportToJson(r);
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.status().code(), StatusCode::kInvalidArgument);
  const std::string& m = text.status().message();
  EXPECT_NE(m.find("report variables[0]: unknown kind 'colour'"), std::string::npos) << m;
  EXPECT_NE(m.find("report variables[3]: a direction needs 3 number(s)"), std::string::npos) << m;
  EXPECT_NE(m.find("term name 'energy' is empty or repeated"), std::string::npos) << m;
  EXPECT_NE(m.find("report constraints[1]: no target"), std::string::npos) << m;
  Status write = WriteReportJson("/nonexistent_dir_radiopt/report.json", r);
  EXPECT_EQ(write.code(), StatusCode::kInvalidArgument) << "validation comes before writing";
}

}  // namespace
}  // namespace radiopt
