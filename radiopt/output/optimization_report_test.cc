// The report of a real optimisation: Optimize on a DesignProblem (which it
// must not change), CheckFinalDesign, BuildOptimizationReport and the
// files of WriteOptimizationOutputs, on the default conference room.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "radiopt/base/file_util.h"
#include "radiopt/base/types.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/optimization_outputs.h"
#include "radiopt/output/report_json.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

const std::string kScene = std::string(RADIOPT_TESTDATA_DIR) + "/default/conference_room.gltf";

// Two panels free, a surface goal on the desk and a grid goal over the
// table: both kinds of goal in one report.
constexpr char kGoals[] = R"({
  "variables": [
    {"surface": "CeilingLight1", "emission": {"min": 0, "max": 20000}},
    {"surface": "CeilingLight2", "emission": {"min": 0, "max": 20000}}
  ],
  "objective": {"energy": 1e-4},
  "grids": [{"name": "Table", "type": "horizontal", "height_m": 0.75,
             "rectangle": {"min": [-0.95, -0.6], "max": [1.45, 0.6]}, "spacing_m": 0.3}],
  "constraints": [
    {"surfaces": ["DeskTop"], "min": 300, "weight": 10, "label": "desk"},
    {"grid": "Table", "quantity": "mean", "min": 250, "weight": 10, "label": "table"}
  ],
  "solver": {"max_iterations": 4}
})";

struct OptimisedRun {
  Scene scene;
  std::unique_ptr<DesignProblem> problem;
  OptimizerSummary summary;
  std::vector<GoalOutcome> goals_before;
  std::vector<double> weights_before;
  double objective_before = 0.0;
  std::vector<std::string> progress_lines;
};

void Optimise(OptimisedRun* run) {
  StatusOr<Scene> scene = ReadGltfScene(kScene);
  ASSERT_TRUE(scene.ok()) << scene.status();
  run->scene = *scene;
  StatusOr<Goals> goals = ParseGoals(kGoals, "test goals", run->scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  StatusOr<std::unique_ptr<DesignProblem>> built =
      BuildDesignProblem(run->scene, *goals, DesignProblemOptions());
  ASSERT_TRUE(built.ok()) << built.status();
  run->problem = std::move(built).value();
  const DesignProblem& problem = *run->problem;
  const Eigen::VectorXd x0 = problem.model->space().InitialPoint();
  StatusOr<std::vector<GoalOutcome>> before = problem.GoalsAt(x0.data());
  ASSERT_TRUE(before.ok()) << before.status();
  run->goals_before = *before;
  for (const SumFunction::WeightedTerm& t : problem.objective->terms())
    run->weights_before.push_back(t.weight);
  ASSERT_TRUE(problem.objective->Evaluate(x0.data(), &run->objective_before, nullptr));
  OptimizerOptions options = problem.goals.optimizer;
  options.callback = [&](const IterationReport& it) {
    run->progress_lines.push_back(problem.ProgressLine(it));
    return true;
  };
  const Status optimized = Optimize(problem, options, &run->summary);
  ASSERT_TRUE(optimized.ok()) << optimized;
}

TEST(OptimizationReport, OptimizeLeavesTheProblemAsItWasAndSummarisesEveryGoal) {
  OptimisedRun run;
  ASSERT_NO_FATAL_FAILURE(Optimise(&run));
  const DesignProblem& problem = *run.problem;
  const OptimizerSummary& s = run.summary;
  // The problem is unchanged: same weights (the barrier's too), same value at x0.
  ASSERT_EQ(problem.objective->terms().size(), run.weights_before.size());
  for (size_t t = 0; t < run.weights_before.size(); ++t)
    EXPECT_EQ(problem.objective->terms()[t].weight, run.weights_before[t])
        << problem.objective->terms()[t].term->name();
  const Eigen::VectorXd x0 = problem.model->space().InitialPoint();
  double after = 0.0;
  ASSERT_TRUE(problem.objective->Evaluate(x0.data(), &after, nullptr));
  EXPECT_DOUBLE_EQ(after, run.objective_before);

  EXPECT_GT(s.iterations, 0) << s.FullReport();
  EXPECT_EQ(s.initial_x, x0);
  ASSERT_EQ(s.goals.size(), 2u);
  EXPECT_EQ(s.goals[0].label, "desk");
  EXPECT_FALSE(s.goals[0].grid);
  EXPECT_EQ(s.goals[1].label, "table");
  EXPECT_TRUE(s.goals[1].grid);
  StatusOr<std::vector<GoalOutcome>> at_end = problem.GoalsAt(s.final_x.data());
  ASSERT_TRUE(at_end.ok()) << at_end.status();
  for (size_t g = 0; g < 2; ++g) {
    EXPECT_DOUBLE_EQ(s.goals[g].initial_value, run.goals_before[g].final_value) << g;
    EXPECT_DOUBLE_EQ(s.goals[g].final_value, (*at_end)[g].final_value) << g;
    EXPECT_EQ(s.goals[g].satisfied, GoalSatisfied(s.goals[g].final_violation)) << g;
  }
  EXPECT_GT(s.counters.evaluations, 0);
  // One progress line per iteration, iteration 0 included, naming every term.
  ASSERT_EQ(run.progress_lines.size(), static_cast<size_t>(s.iterations) + 1);
  for (const std::string& line : run.progress_lines) {
    EXPECT_EQ(line.rfind("objective ", 0), 0u) << line;
    for (const TermOutcome& t : s.terms)
      EXPECT_NE(line.find("  " + t.name + "="), std::string::npos) << line;
    EXPECT_NE(line.find("  worst_violation "), std::string::npos) << line;
  }
  EXPECT_EQ(s.counters.setup_radiosity_solves, 0) << "the set-up happened before Optimize";
}

TEST(OptimizationReport, GoalsAreJudgedOnTheFreshSolveWithTheModelBeside) {
  OptimisedRun run;
  ASSERT_NO_FATAL_FAILURE(Optimise(&run));
  const DesignProblem& problem = *run.problem;
  StatusOr<FinalDesignCheck> fresh =
      CheckFinalDesign(problem, run.summary.final_x, RadiosityOptions());
  ASSERT_TRUE(fresh.ok()) << fresh.status();

  // The desk's mean illuminance on the fresh solve, by hand: Σ A Y(E) / Σ A
  // over its leaves.
  const RadiositySolution& solution = fresh->solution;
  const int desk = run.scene.FindSurface("DeskTop");
  double area = 0.0, lux_area = 0.0;
  const std::vector<int>& leaves = solution.transport().leaves();
  for (size_t i = 0; i < leaves.size(); ++i) {
    const Element& e = solution.forest()[leaves[i]];
    if (e.surface != desk) continue;
    area += e.area_m2;
    lux_area += e.area_m2 * Luminance(Rgb(solution.leaf_irradiance().row(i).transpose().array()));
  }
  ASSERT_GT(area, 0.0);
  const double desk_lux = lux_area / area;

  StatusOr<OptimizationReport> report = BuildOptimizationReport(problem, run.summary, *fresh);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->constraints.size(), 1u);
  const ReportConstraint& c = report->constraints[0];
  EXPECT_NEAR(c.achieved, desk_lux, 1e-9 * desk_lux);
  EXPECT_EQ(c.model_value, run.summary.goals[0].final_value);
  EXPECT_EQ(c.initial_value, run.summary.goals[0].initial_value);
  EXPECT_EQ(c.satisfied, GoalSatisfied((300.0 - desk_lux) / 300.0));
  // Model and fresh solve differ (another hierarchy) but not by much here.
  EXPECT_NEAR(c.model_value, c.achieved, 0.05 * c.achieved);
  ASSERT_EQ(report->grid_goals.size(), 1u);
  const ReportGridGoal& g = report->grid_goals[0];
  EXPECT_DOUBLE_EQ(g.achieved, fresh->grids[0].statistics.mean_lux);  // MF 1 for "mean".
  EXPECT_EQ(g.model_value, run.summary.goals[1].final_value);
  EXPECT_EQ(g.satisfied, GoalSatisfied(std::max(0.0, (250.0 - g.achieved) / 250.0)));
  EXPECT_EQ(report->iterations, run.summary.iterations);
  EXPECT_EQ(report->evaluations, run.summary.model_counters.evaluations);
  EXPECT_EQ(report->radiosity_solves, run.summary.model_counters.radiosity_solves);
  EXPECT_GT(report->radiosity_solves, run.summary.counters.radiosity_solves)
      << "the set-up is counted";
  ASSERT_EQ(report->variables.size(), 2u);
  EXPECT_EQ(report->variables[0].target, "CeilingLight1");
  EXPECT_EQ(report->variables[0].kind, "emission");

  EXPECT_EQ(c.model_satisfied, run.summary.goals[0].satisfied);
  EXPECT_EQ(report->warnings, ReportWarnings(*report));
  // A summary of another problem is refused, not misread.
  OptimizerSummary other = run.summary;
  other.goals.pop_back();
  EXPECT_FALSE(BuildOptimizationReport(problem, other, *fresh).ok());

  // The files radiopt_optimize and the studio write, with "model" beside
  // "achieved" in the schema's order.
  const std::string dir = std::filesystem::temp_directory_path().string() +
                          "/radiopt_report_test_" + std::to_string(::getpid());
  OptimizationOutputOptions options;
  options.source_scene_path = kScene;
  options.raster.width_px = 64;
  options.raster.height_px = 48;
  const Status written = WriteOptimizationOutputs(dir, problem, *fresh, *report, options);
  ASSERT_TRUE(written.ok()) << written;
  for (const char* name : {"report.json", "solution.json", "optimized.gltf", "before.png",
                           "after.png", "falsecolor_after.png", "baked.glb", "grid_Table.png"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + name)) << name;
  StatusOr<std::string> text = ReadFileToString(dir + "/report.json");
  ASSERT_TRUE(text.ok()) << text.status();
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(*text);
  std::vector<std::string> keys;
  for (auto it = j["constraints"][0].begin(); it != j["constraints"][0].end(); ++it)
    keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"surfaces", "quantity", "aggregate", "target",
                                            "initial", "model", "achieved", "satisfied"}));
  EXPECT_EQ(j["constraints"][0]["achieved"].get<double>(), c.achieved);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace radiopt
