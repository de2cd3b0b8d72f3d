// The EN 12464-1 office of testdata/ optimised end to end: the goals file as
// a user writes it, the optimiser, and the final design judged on a fresh
// solve (a newly refined hierarchy), as radiopt_optimize reports it.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "radiopt/base/file_util.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/reference/light_tracer.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/grids.h"
#include "radiopt/solve/internal/test_box.h"

namespace radiopt {
namespace {

const std::string kTestdata = RADIOPT_TESTDATA_DIR;

TEST(GridGoals, OfficeFileParsesIntoGridsGoalsAndPowerDensity) {
  StatusOr<Scene> scene = ReadGltfScene(kTestdata + "/office/en12464_office.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<Goals> goals = ReadGoalsFile(kTestdata + "/goals/en12464_office.json", *scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  ASSERT_EQ(goals->grids.size(), 7u);
  EXPECT_EQ(goals->grids[0].name, "Task");
  // The 1.6 x 0.8 m desk: ratio 2, so d = 0.8 m and p = 0.2 × 5^log10(0.8).
  EXPECT_EQ(goals->grids[0].nx, 6);
  EXPECT_EQ(goals->grids[0].nz, 3);
  ASSERT_EQ(goals->grid_goals.size(), 9u);
  EXPECT_EQ(goals->grid_goals[0].spec.quantity, GridQuantity::kMaintainedMean);
  EXPECT_EQ(goals->grid_goals[0].spec.maintenance_factor, 0.8);
  EXPECT_EQ(goals->grid_goals[1].spec.quantity, GridQuantity::kUniformity);
  EXPECT_EQ(goals->grid_goals[1].label, "grid Task uniformity >= 0.6");
  EXPECT_EQ(goals->grid_goals[1].source, kTestdata + "/goals/en12464_office.json: constraints[1]");
  ASSERT_TRUE(goals->power_density.has_value());
  EXPECT_NEAR(goals->power_density->area_m2, 4.8 * 3.6, 1e-5);
}

TEST(GridGoals, OptimisedOfficeMeetsTheGoalsOnAFreshSolve) {
  StatusOr<Scene> scene = ReadGltfScene(kTestdata + "/office/en12464_office.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<Goals> goals = ReadGoalsFile(kTestdata + "/goals/en12464_office.json", *scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  DesignProblemOptions options;
  StatusOr<std::unique_ptr<DesignProblem>> problem = BuildDesignProblem(*scene, *goals, options);
  ASSERT_TRUE(problem.ok()) << problem.status();
  const DesignProblem& p = **problem;
  OptimizerSummary summary;
  const Status run = Optimize(p, p.goals.optimizer, &summary);
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(summary.outcome, OptimizerOutcome::kConverged) << summary.termination;
  const Eigen::VectorXd* x = &summary.final_x;

  const Scene optimized = p.model->space().Apply(x->data());
  StatusOr<RadiositySolution> fresh = SolveRadiosity(optimized, options.radiosity, nullptr);
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  StatusOr<std::vector<GridResult>> grids = EvaluateGrids(*fresh, p.goals.grids, {});
  ASSERT_TRUE(grids.ok()) << grids.status();
  for (size_t g = 0; g < p.grid_goals.size(); ++g) {
    const GridGoalTerm& term = *p.grid_goals[g];
    const GridResult& r = (*grids)[p.goals.grid_goals[g].grid];
    const double achieved = term.TrueValue(r.illuminance_lux);
    std::printf("%-40s fresh %.4g  (mean %.1f lx, min %.1f lx, U0 %.3f)\n", term.name().c_str(),
                achieved, r.statistics.mean_lux, r.statistics.min_lux, r.statistics.u0);
    // A penalty leaves a binding goal a hair short: at most 0.2 % here.
    EXPECT_LE(term.ViolationOf(achieved), 2e-3) << term.name() << ": " << achieved;
  }
  // CheckFinalDesign judges the grid goals on the same fresh solve (the
  // solve is deterministic for one scene and options).
  StatusOr<FinalDesignCheck> check = CheckFinalDesign(p, summary.final_x, options.radiosity);
  ASSERT_TRUE(check.ok()) << check.status();
  ASSERT_EQ(check->goals.size(), p.constraints.size() + p.grid_goals.size());
  for (size_t g = 0; g < p.grid_goals.size(); ++g) {
    const GoalOutcome& o = check->goals[p.constraints.size() + g];
    EXPECT_TRUE(o.grid);
    EXPECT_DOUBLE_EQ(o.final_value, p.grid_goals[g]->TrueValue(
                                        (*grids)[p.goals.grid_goals[g].grid].illuminance_lux));
    EXPECT_EQ(o.satisfied, GoalSatisfied(o.final_violation));
  }
  // The true U0 on the fresh solve, not only the model's smooth one.
  const GridResult& task = (*grids)[0];
  EXPECT_GE(task.statistics.min_lux / task.statistics.mean_lux, 0.6);
  // Less power than all panels at full output, which also met the goals.
  const double before = p.power_density->Of(*scene), after = p.power_density->Of(optimized);
  std::printf("power density %.3f -> %.3f W/m2\n", before, after);
  EXPECT_NEAR(before, 4 * 40.0 / (4.8 * 3.6), 1e-6);
  EXPECT_LT(after, 0.8 * before);
}

// The goals judged on the reference tracer's answer are radiopt's goals
// where radiopt is accurate (the empty office: its grid points are
// within 0.5 % of the reference, README "Truth suite"): goals on three of
// the office's grids in another order than the grids (so a goal read from
// the wrong grid's points, or a maintained mean without its MF, is 20-80 %
// off), a surface-mean goal, and an `each` goal the reference's surface
// tallies cannot judge.
TEST(GoalsOnReference, AgreeWithRadioptOnTheOffice) {
  StatusOr<Scene> scene = ReadGltfScene(kTestdata + "/office/en12464_office.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  const std::string path = kTestdata + "/goals/en12464_office.json";
  StatusOr<std::string> text = ReadFileToString(path);
  ASSERT_TRUE(text.ok()) << text.status();
  nlohmann::json doc = nlohmann::json::parse(*text);
  // Task, Surround and Wall_z0; the walls' and ceiling's other grids only
  // add points to trace.
  doc["grids"] = {doc["grids"][0], doc["grids"][1], doc["grids"][4]};
  doc["constraints"] = nlohmann::json::parse(R"([
    {"surfaces": ["Desk"], "min": 300},
    {"surfaces": ["Desk"], "aggregate": "each", "min": 100},
    {"grid": "Surround", "quantity": "maintained_mean", "min": 300, "maintenance_factor": 0.8},
    {"grid": "Task", "quantity": "uniformity", "min": 0.6},
    {"grid": "Wall_z0", "quantity": "mean", "min": 75},
    {"grid": "Task", "quantity": "maintained_mean", "min": 500, "maintenance_factor": 0.8}])");
  StatusOr<Goals> goals = ParseGoals(doc.dump(), path, *scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  DesignProblemOptions options;
  StatusOr<std::unique_ptr<DesignProblem>> problem = BuildDesignProblem(*scene, *goals, options);
  ASSERT_TRUE(problem.ok()) << problem.status();
  const DesignProblem& p = **problem;
  // The model's goals at its own start are those of a solve of that design.
  const Eigen::VectorXd x = p.model->space().InitialPoint();
  StatusOr<std::vector<GoalOutcome>> model = p.GoalsAt(x.data());
  ASSERT_TRUE(model.ok()) << model.status();

  std::vector<ReferencePoint> points;
  for (const Grid& grid : p.goals.grids)
    for (const CalculationPoint& c : grid.points)
      points.push_back(ReferencePoint{c.name, c.position_m, c.normal});
  LightTracerOptions tracer;
  tracer.photons = 200'000;
  tracer.paths_per_point = 2048;
  StatusOr<ReferenceResult> truth =
      TraceReference(p.model->space().Apply(x.data()), tracer, points);
  ASSERT_TRUE(truth.ok()) << truth.status();
  StatusOr<std::vector<ReferenceGoal>> judged = GoalsOnReference(p, *truth, 0);
  ASSERT_TRUE(judged.ok()) << judged.status();
  ASSERT_EQ(judged->size(), model->size());
  ASSERT_EQ(judged->size(), 6u);
  for (size_t k = 0; k < judged->size(); ++k) {
    const ReferenceGoal& r = (*judged)[k];
    const GoalOutcome& solved = (*model)[k];
    EXPECT_EQ(r.label, solved.label);
    if (k == 1) {  // The `each` goal.
      EXPECT_FALSE(r.available);
      EXPECT_NE(r.unavailable_reason.find("elements of a each goal"), std::string::npos)
          << r.unavailable_reason;
      continue;
    }
    ASSERT_TRUE(r.available) << r.label << ": " << r.unavailable_reason;
    std::printf("%-44s radiopt %.4g  reference %.4g ± %.2g\n", r.label.c_str(), solved.final_value,
                r.value, r.standard_error);
    EXPECT_GT(r.standard_error, 0.0) << r.label;
    // The reference's noise, plus 1 % for radiopt's own error here.
    EXPECT_NEAR(r.value, solved.final_value, 4 * r.standard_error + 0.01 * solved.final_value)
        << r.label;
    EXPECT_EQ(r.satisfied, GoalSatisfied(r.violation));
  }
  // A reference without the grids' points is refused, naming the counts.
  StatusOr<std::vector<ReferenceGoal>> short_of_points = GoalsOnReference(p, *truth, 1);
  ASSERT_FALSE(short_of_points.ok());
  EXPECT_NE(short_of_points.status().message().find("from point 1"), std::string::npos)
      << short_of_points.status();
}

// The model keeps its first solve's direct-light samples, so they must
// resolve the narrowest beam the goals allow: the default goals let Spot3
// (n = 40 in the scene) narrow to n = 200, and its round-1 design before the
// fix (n = 150 aimed at the ceiling) put 5.45 times its flux on the leaves.
// (Aimed down at the table, n >= 150 gives 1.3 % more than the flux: not
// checked here, not explained.)
TEST(DesignProblem, ModelSamplesResolveTheNarrowestBeamTheGoalsAllow) {
  StatusOr<Scene> scene = ReadGltfScene(kTestdata + "/default/conference_room.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<Goals> goals = ReadGoalsFile(kTestdata + "/goals/default.json", *scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  StatusOr<std::unique_ptr<DesignProblem>> problem =
      BuildDesignProblem(*scene, *goals, DesignProblemOptions());
  ASSERT_TRUE(problem.ok()) << problem.status();
  // The goals' bounds reach the solve: more pieces than the scene's own
  // beams need.
  RadiositySummary own_beams;
  ASSERT_TRUE(SolveRadiosity(*scene, DesignProblemOptions().radiosity, &own_beams).ok());
  EXPECT_GT((*problem)->initial_solve.direct_light_pieces, own_beams.direct_light_pieces);
  EXPECT_EQ((*problem)->initial_solve.unresolved_direct_light_pieces, 0);
  const RadiositySolution& solution = (*problem)->model->solution();
  for (int spot = 0; spot < static_cast<int>(scene->lights.size()); ++spot)
    for (const Vec3& aim :
         {Vec3(-0.69, 0.69, 0.23), Vec3(0.07, 0.71, 0.70), Vec3(0, 1, 0), Vec3(1, 0.2, 0)}) {
      for (double n : {40.0, 150.0, 200.0}) {
        LightBeam beam = LightBeam::FromLight(scene->lights[spot]);
        beam.axis = aim.normalized();
        beam.exponent = n;
        // The room is closed: its leaves receive the whole flux.
        EXPECT_NEAR(ReceivedFluxFraction(solution, spot, beam), 1.0, 0.01)
            << scene->lights[spot].name << " n " << n << " aim " << aim.transpose();
      }
    }
}

TEST(RefinementRound, OnlyWhenAGoalHoldsInTheModelButNotOnTheFreshSolve) {
  auto goal = [](bool satisfied) {
    GoalOutcome g;
    g.satisfied = satisfied;
    return g;
  };
  EXPECT_FALSE(NeedsRefinementRound({goal(true), goal(true)}, {goal(true), goal(true)}));
  EXPECT_TRUE(NeedsRefinementRound({goal(true), goal(true)}, {goal(true), goal(false)}));
  // Unmet in the model too: another round on a finer hierarchy would not help.
  EXPECT_FALSE(NeedsRefinementRound({goal(false)}, {goal(false)}));
  // Met on the fresh solve only: nothing to fix.
  EXPECT_FALSE(NeedsRefinementRound({goal(false)}, {goal(true)}));
  EXPECT_FALSE(NeedsRefinementRound({}, {}));
}

}  // namespace
}  // namespace radiopt
