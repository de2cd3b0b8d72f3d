// The optimiser's stability suite: conflicting goals, penalty
// weights over fourteen decades, variables starting on a bound or at zero
// (a black room), and infeasible bounds. Each test prints what it measured
// on "[ numbers  ]" lines and records it as test properties; answers are
// checked against closed forms or a 1-D scan of the same objective.
//   build/<dir>/radiopt/optimize/optimize_test --gtest_filter='Stability*'
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "radiopt/base/internal/test_numbers.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/objective/internal/test_room.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/objective/terms.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/internal/test_model.h"
#include "radiopt/optimize/internal/unit_interval_search.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/perception/brightness.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// The library's one definition of a met goal (optimizer.h), as report.json uses it.
constexpr double kSatisfiedViolation = kGoalSatisfiedViolation;

using testing_internal::MakeCoarseTestModel;
using testing_internal::Numbers;

// A closed 4 × 2.5 × 3 m room with a desk, an emissive ceiling panel, a
// point lamp and a spot, with the given outputs.
Scene Room(double panel_luminance_cd_per_m2, double lamp_lm, double spot_lm) {
  testing_internal::TestRoomOptions options;
  options.wall_reflectance = Rgb::Constant(0.6);
  options.panel_luminance_cd_per_m2 = panel_luminance_cd_per_m2;
  options.lamp_lm = lamp_lm;
  options.spot_lm = spot_lm;
  return testing_internal::TestRoom(options);
}

std::shared_ptr<ConstraintTerm> DeskGoal(const Scene& scene, std::optional<double> min_lux,
                                         std::optional<double> max_lux, double weight = 1.0) {
  ConstraintSpec spec;
  spec.surfaces = {scene.FindSurface("Desk")};
  spec.min = min_lux;
  spec.max = max_lux;
  spec.weight = weight;
  StatusOr<std::shared_ptr<ConstraintTerm>> term = ConstraintTerm::Create(scene, spec);
  EXPECT_TRUE(term.ok()) << term.status();
  return term.ok() ? *term : nullptr;
}

TermInput InputAt(LightingModel* model, const Eigen::VectorXd& x) {
  StatusOr<const LightingState*> state = model->Evaluate(x.data(), false);
  EXPECT_TRUE(state.ok()) << state.status();
  return TermInput{*model, **state, x.data()};
}

// Desk illuminance as h0 + k Φ of the one free flux (the lighting is affine
// in an emission/flux-only design vector): measured at u = 0 and u = 1.
struct Affine {
  double h0 = 0.0, k_per_u = 0.0;
};
Affine DeskResponse(LightingModel* model, const ConstraintTerm& probe) {
  Eigen::VectorXd x(1);
  x[0] = 0.0;
  const double h0 = probe.Achieved(InputAt(model, x));
  x[0] = 1.0;
  return {h0, probe.Achieved(InputAt(model, x)) - h0};
}

double ScanMinimum(SumFunction* objective) {
  int failed = 0;
  const double u = testing_internal::MinimiseOnUnitInterval([&](double u) {
    double cost = 0.0;
    if (!objective->Evaluate(&u, &cost, nullptr)) {
      ++failed;
      return std::numeric_limits<double>::infinity();
    }
    return cost;
  });
  EXPECT_EQ(failed, 0) << "evaluations that failed during the scan";
  return u;
}

// Optimises and checks, at every iteration, that the objective and every
// term are finite and the design is inside its bounds (each breach is a
// test failure), and that the optimiser did not fail.
struct OptimizationRun {
  Eigen::VectorXd x;
  OptimizerSummary summary;
};
OptimizationRun OptimizeChecked(SumFunction* objective, const DesignSpace& space,
                                const Eigen::VectorXd& x0,
                                double function_tolerance = OptimizerOptions().function_tolerance) {
  OptimizationRun run;
  OptimizerOptions options;
  options.function_tolerance = function_tolerance;
  options.callback = [&](const IterationReport& it) {
    if (!std::isfinite(it.objective) || !std::isfinite(it.gradient_max_norm))
      ADD_FAILURE() << "iteration " << it.iteration << ": objective " << it.objective
                    << ", gradient " << it.gradient_max_norm;
    for (size_t t = 0; t < it.term_values.size(); ++t)
      if (!std::isfinite(it.term_values[t]))
        ADD_FAILURE() << "iteration " << it.iteration << ": " << it.term_names[t] << " is "
                      << it.term_values[t];
    if (!space.IsFeasible(it.x))
      ADD_FAILURE() << "iteration " << it.iteration << ": outside the bounds";
    return true;
  };
  StatusOr<Eigen::VectorXd> x = Optimize(*objective, space, x0, options, &run.summary);
  EXPECT_TRUE(x.ok()) << x.status();
  if (x.ok()) run.x = *x;
  EXPECT_NE(run.summary.outcome, OptimizerOutcome::kFailed) << run.summary.FullReport();
  return run;
}

// --------------------------------------------------------------------------
// Conflicting goals.

// Desk >= 500 lx and <= 200 lx, one free lamp flux: with H = h0 + k u,
//   f(u) = ((500 − H)/500)² + ((H − 200)/200)² (+ a 1e-6 barrier)
// is least at H* = (1/500 + 1/200) / (1/500² + 1/200²) = 241.4 lx; both
// goals stay unmet (violations 0.517 and 0.207).
TEST(StabilityConflict, ContradictoryGoalsGiveTheCompromiseAndReportBothUnmet) {
  const Scene scene = Room(0.0, 1000.0, 0.0);  // The lamp alone lights the desk.
  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 20000.0}});
  ASSERT_NE(model, nullptr);
  std::shared_ptr<ConstraintTerm> at_least = DeskGoal(scene, 500.0, std::nullopt);
  std::shared_ptr<ConstraintTerm> at_most = DeskGoal(scene, std::nullopt, 200.0);
  ASSERT_TRUE(at_least && at_most);
  const Affine desk = DeskResponse(model.get(), *at_least);
  const double h_star = (1.0 / 500 + 1.0 / 200) / (1.0 / (500.0 * 500) + 1.0 / (200.0 * 200));
  ASSERT_LT(desk.h0, h_star) << "the compromise must be reachable";
  ASSERT_GT(desk.h0 + desk.k_per_u, h_star) << "the compromise must be reachable";
  SumFunction objective(model.get(),
                        {{at_least, 1.0}, {at_most, 1.0}, {std::make_shared<BarrierTerm>(), 1e-6}});
  const OptimizationRun run =
      OptimizeChecked(&objective, model->space(), model->space().InitialPoint());
  const double u_scan = ScanMinimum(&objective);
  const TermInput input = InputAt(model.get(), run.x);
  const double achieved = at_least->Achieved(input);
  const double v_min = at_least->Violation(input), v_max = at_most->Violation(input);
  Numbers numbers("conflict >=500 and <=200");
  numbers.Add("desk_lux", achieved);
  numbers.Add("closed_form_lux", h_star);
  numbers.Add("u", run.x[0]);
  numbers.Add("u_scan", u_scan);
  numbers.Add("violation_min", v_min);
  numbers.Add("violation_max", v_max);
  numbers.Add("iterations", run.summary.iterations);
  EXPECT_NEAR(run.x[0], u_scan, 5e-3 * u_scan) << run.summary.FullReport();
  EXPECT_NEAR(achieved, h_star, 1e-3 * h_star) << run.summary.FullReport();
  EXPECT_NEAR(v_min, (500 - h_star) / 500, 1e-3) << "violation of >= 500";
  EXPECT_NEAR(v_max, (h_star - 200) / 200, 1e-3) << "violation of <= 200";
  EXPECT_GT(v_min, kSatisfiedViolation) << "report.json must say: not satisfied";
  EXPECT_GT(v_max, kSatisfiedViolation) << "report.json must say: not satisfied";
}

// An evaluation that fails is an error, not "all goals hold" (0).
TEST(StabilityConflict, WorstViolationOfAFailedEvaluationIsAnError) {
  const Scene scene = Room(0.0, 1000.0, 0.0);
  DesignProblem problem;
  problem.model =
      MakeCoarseTestModel(scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 20000.0}});
  ASSERT_NE(problem.model, nullptr);
  problem.constraints = {DeskGoal(scene, 1e6, std::nullopt)};  // Out of reach: violated.
  const Eigen::VectorXd x0 = problem.model->space().InitialPoint();
  const StatusOr<double> at_x0 = problem.WorstViolation(x0.data());
  ASSERT_TRUE(at_x0.ok()) << at_x0.status();
  EXPECT_GT(*at_x0, 0.9);
  const double not_a_design[] = {std::nan("")};
  const StatusOr<double> failed = problem.WorstViolation(not_a_design);
  EXPECT_FALSE(failed.ok()) << "a failed evaluation read as violation " << *failed;
}

// Desk >= 500 lx with the lamp bounded too low to reach it: the best
// compromise is at the upper bound (less the barrier's push, found by the
// scan), and the goal is reported unmet.
TEST(StabilityConflict, GoalOutOfReachStopsAtTheBoundAndIsReportedUnmet) {
  const Scene scene = Room(0.0, 100.0, 0.0);
  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 500.0}});
  ASSERT_NE(model, nullptr);
  std::shared_ptr<ConstraintTerm> goal = DeskGoal(scene, 500.0, std::nullopt);
  ASSERT_NE(goal, nullptr);
  const Affine desk = DeskResponse(model.get(), *goal);
  ASSERT_LT(desk.h0 + desk.k_per_u, 500.0) << "the goal must be out of reach";
  SumFunction objective(model.get(), {{goal, 1.0}, {std::make_shared<BarrierTerm>(), 1e-4}});
  const OptimizationRun run =
      OptimizeChecked(&objective, model->space(), model->space().InitialPoint());
  const double u_scan = ScanMinimum(&objective);
  const TermInput input = InputAt(model.get(), run.x);
  const double violation = goal->Violation(input);
  const double best_possible = (500.0 - (desk.h0 + desk.k_per_u)) / 500.0;
  Numbers numbers("goal out of reach");
  numbers.Add("u", run.x[0]);
  numbers.Add("u_scan", u_scan);
  numbers.Add("desk_lux", goal->Achieved(input));
  numbers.Add("violation", violation);
  numbers.Add("violation_at_bound", best_possible);
  EXPECT_NEAR(run.x[0], u_scan, 1e-3) << run.summary.FullReport();
  EXPECT_GT(run.x[0], 0.99) << "pushed to the upper bound";
  EXPECT_NEAR(violation, best_possible, 1e-3) << run.summary.FullReport();
  EXPECT_GT(violation, kSatisfiedViolation) << "report.json must say: not satisfied";
}

// --------------------------------------------------------------------------
// Penalty weights from 1e-6 to 1e8.

// f = 1e-4 Φ + W ((G − H)/G)² + 1e-4 barrier: as W grows the optimum moves
// from the lower bound monotonically to the goal, with the shortfall
// s = e G / (2 W dH/dΦ) once it is inside (stationarity; e = 1e-4 per lm).
TEST(StabilityWeights, FromOneMillionthToOneMillionTheSolutionMovesMonotonically) {
  const Scene scene = Room(300.0, 1000.0, 800.0);
  const double upper_lm = 5000.0, energy_weight = 1e-4;
  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, upper_lm}});
  ASSERT_NE(model, nullptr);
  std::shared_ptr<ConstraintTerm> probe = DeskGoal(scene, 1.0, std::nullopt);
  const Affine desk = DeskResponse(model.get(), *probe);
  const double goal_lux = desk.h0 + 0.5 * desk.k_per_u;  // Reached at Φ = 2500 lm.
  double previous_lux = -1.0;
  // 1e8 has its own test below.
  for (double weight : {1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6}) {
    SCOPED_TRACE("weight " + std::to_string(weight));
    std::shared_ptr<ConstraintTerm> goal = DeskGoal(scene, goal_lux, std::nullopt, weight);
    ASSERT_NE(goal, nullptr);
    SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), energy_weight},
                                        {goal, 1.0},
                                        {std::make_shared<BarrierTerm>(), 1e-4}});
    const OptimizationRun run =
        OptimizeChecked(&objective, model->space(), model->space().InitialPoint());
    ASSERT_EQ(run.x.size(), 1);
    EXPECT_TRUE(run.x.allFinite() && run.x[0] >= 0.0 && run.x[0] <= 1.0) << run.x[0];
    double cost = 0.0;
    EXPECT_TRUE(objective.Evaluate(run.x.data(), &cost, nullptr) && std::isfinite(cost));
    const double u_scan = ScanMinimum(&objective);
    const double lux = goal->Achieved(InputAt(model.get(), run.x));
    // Shortfall the closed form predicts where the optimum is inside.
    const double s_closed = energy_weight * upper_lm * goal_lux / (2 * weight * desk.k_per_u);
    std::ostringstream label;
    label << "weight " << weight;
    Numbers numbers(label.str());
    numbers.Add("u", run.x[0]);
    numbers.Add("u_scan", u_scan);
    numbers.Add("desk_lux", lux);
    numbers.Add("goal_lux", goal_lux);
    numbers.Add("shortfall", (goal_lux - lux) / goal_lux);
    numbers.Add("shortfall_closed_form", s_closed);
    numbers.Add("iterations", run.summary.iterations);
    numbers.Add("objective", cost);
    // u within 1e-3 of the scan's (a tenth of a per cent of the range).
    EXPECT_NEAR(run.x[0], u_scan, 1e-3) << "weight " << weight << "\n" << run.summary.FullReport();
    EXPECT_GE(lux, previous_lux - 1e-6 * goal_lux) << "weight " << weight << ": not monotonic";
    previous_lux = lux;
    if (weight >= 1.0) {
      // The barrier adds 1e-4 (1/(1−u) − 1/u) ≈ 0 at u ≈ 0.5.
      EXPECT_NEAR((goal_lux - lux) / goal_lux, s_closed, 0.02 * s_closed + 1e-6)
          << "weight " << weight << "\n"
          << run.summary.FullReport();
    }
  }
}

// A weight of 1e8 makes the penalty's curvature 1e8 times the energy's: the
// optimum sits on the goal's kink, where a strong-Wolfe line search finds
// hardly any acceptable step. What must hold: finite, inside the bounds,
// the goal met (never under-lit); the energy above the optimum is reported.
TEST(StabilityWeights, OneHundredMillionStaysFiniteInsideTheBoundsAndMeetsTheGoal) {
  const Scene scene = Room(300.0, 1000.0, 800.0);
  const double upper_lm = 5000.0, energy_weight = 1e-4, weight = 1e8;
  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, upper_lm}});
  ASSERT_NE(model, nullptr);
  std::shared_ptr<ConstraintTerm> probe = DeskGoal(scene, 1.0, std::nullopt);
  const Affine desk = DeskResponse(model.get(), *probe);
  const double goal_lux = desk.h0 + 0.5 * desk.k_per_u;
  std::shared_ptr<ConstraintTerm> goal = DeskGoal(scene, goal_lux, std::nullopt, weight);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), energy_weight},
                                      {goal, 1.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  const OptimizationRun run =
      OptimizeChecked(&objective, model->space(), model->space().InitialPoint());
  ASSERT_EQ(run.x.size(), 1);
  EXPECT_TRUE(run.x.allFinite() && run.x[0] >= 0.0 && run.x[0] <= 1.0) << run.x[0];
  const double lux = goal->Achieved(InputAt(model.get(), run.x));
  EXPECT_GE(lux, goal_lux * (1.0 - 1e-6)) << "the goal must be met";
  const double u_scan = ScanMinimum(&objective);
  Numbers numbers("weight 1e8");
  numbers.Add("u", run.x[0]);
  numbers.Add("u_scan", u_scan);
  numbers.Add("desk_lux", lux);
  numbers.Add("goal_lux", goal_lux);
  numbers.Add("energy_above_optimum", (run.x[0] - u_scan) / u_scan);
  numbers.Add("iterations", run.summary.iterations);
}

// --------------------------------------------------------------------------
// Starting on a bound and at zero.

// The lamp's scene flux (1000 lm) is its lower bound: u starts at exactly 0,
// where the barrier is capped and flat. A desk goal pulls it up, to where
// the 1-D scan puts the optimum; with energy alone it stays on the bound.
TEST(StabilityStart, VariableStartingOnItsBoundLeavesItOrStaysAsTheGoalsSay) {
  const Scene scene = Room(300.0, 1000.0, 800.0);
  for (bool pull_up : {true, false}) {
    std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
        scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 1000.0, 5000.0}});
    ASSERT_NE(model, nullptr);
    // DesignSpace may nudge an initial value off its bound; start exactly on it.
    const Eigen::VectorXd on_bound = Eigen::VectorXd::Zero(1);
    std::vector<SumFunction::WeightedTerm> terms = {{std::make_shared<EnergyTerm>(), 1e-4},
                                                    {std::make_shared<BarrierTerm>(), 1e-4}};
    std::shared_ptr<ConstraintTerm> probe = DeskGoal(scene, 1.0, std::nullopt);
    const Affine desk = DeskResponse(model.get(), *probe);
    const double goal_lux = desk.h0 + 0.6 * desk.k_per_u;
    if (pull_up) terms.push_back({DeskGoal(scene, goal_lux, std::nullopt, 10.0), 1.0});
    SumFunction objective(model.get(), terms);
    const OptimizationRun run = OptimizeChecked(&objective, model->space(), on_bound);
    const double u_scan = ScanMinimum(&objective);
    Numbers numbers(pull_up ? "start on bound, goal pulls" : "start on bound, energy pushes");
    numbers.Add("u", run.x[0]);
    numbers.Add("u_scan", u_scan);
    numbers.Add("iterations", run.summary.iterations);
    EXPECT_NEAR(run.x[0], u_scan, 1e-3) << run.summary.FullReport();
    if (pull_up) EXPECT_GT(run.x[0], 0.5) << run.summary.FullReport();
    if (!pull_up) EXPECT_LT(run.x[0], 1e-2) << run.summary.FullReport();
  }
}

// A black room at the start: panel emission, lamp and spot flux all 0 (and
// free). The lighting, brightness and every term are finite there, and the
// optimiser leaves the black start to meet a desk goal, ending where it
// ends from a mid-range start.
TEST(StabilityStart, AllVariablesAtZeroLeaveTheBlackRoomAndMeetTheGoal) {
  const Scene scene = Room(0.0, 0.0, 0.0);
  ASSERT_EQ(scene.EmittedFluxLm(), 0.0);
  const std::vector<VariableSpec> specs = {
      {VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
      {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0},
      {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}};
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(scene, specs);
  ASSERT_NE(model, nullptr);
  // The scene's values are all 0; DesignSpace may nudge them inside the
  // bounds, so the black start is given explicitly.
  ASSERT_LE(model->space().InitialPoint().maxCoeff(), 1e-6);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(model->space().size());

  // Perception of the black room (solve/ cannot test it: perception/ comes
  // after it in the pipeline).
  {
    StatusOr<const LightingState*> state = model->Evaluate(x0.data(), true);
    ASSERT_TRUE(state.ok()) << state.status();
    // Black up to the rounding of the affine model's weighted sum of
    // influence vectors (B = B(x_set-up) + Σ (x − x_set-up)_j ∂B/∂x_j).
    EXPECT_LE((*state)->radiosity_lm_per_m2.cwiseAbs().maxCoeff(),
              1e-12 * (*state)->d_radiosity.cwiseAbs().maxCoeff());
    EXPECT_TRUE((*state)->d_radiosity.allFinite());
    for (bool varies : {false, true}) {
      BrightnessOptions options;
      options.adaptation_varies = varies;
      StatusOr<BrightnessResult> p =
          ComputeBrightness((*state)->radiosity_lm_per_m2, model->leaf_area_m2(), options);
      ASSERT_TRUE(p.ok()) << p.status();
      EXPECT_TRUE(std::isfinite(p->adaptation.alpha) && std::isfinite(p->adaptation.beta))
          << p->adaptation.ToString();
      EXPECT_TRUE(p->brightness_brils.allFinite());
      EXPECT_GE(p->brightness_brils.minCoeff(), 0.0);
      const double area = model->leaf_area_m2().sum();
      StatusOr<Eigen::VectorXd> g = BrightnessGradientToRadiosity(
          (*state)->radiosity_lm_per_m2, model->leaf_area_m2(), *p,
          Eigen::VectorXd::Constant(model->leaf_count(), -1.0 / area));
      ASSERT_TRUE(g.ok()) << g.status();
      EXPECT_TRUE(g->allFinite());
      if (!varies) {
        Numbers numbers("black room perception");
        numbers.Add("alpha", p->adaptation.alpha);
        numbers.Add("beta", p->adaptation.beta);
        numbers.Add("brightness_brils", p->brightness_brils.maxCoeff());
      }
    }
    // Every term evaluates to a finite value and gradient at the black start.
    const std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
    const std::vector<std::shared_ptr<const ObjectiveTerm>> terms = {
        std::make_shared<BrightnessTerm>(),
        std::make_shared<NonUniformTerm>(classes),
        std::make_shared<PeripheralTerm>(classes),
        std::make_shared<ImpressionTerm>("private", DefaultImpression("private"), classes),
        std::make_shared<EnergyTerm>(),
        DeskGoal(scene, 300.0, std::nullopt)};
    for (const auto& term : terms) {
      TermFunction f(model.get(), term, 1.0);
      double cost = 0.0;
      Eigen::VectorXd gradient(model->space().size());
      EXPECT_TRUE(f.Evaluate(x0.data(), &cost, gradient.data())) << term->name();
      EXPECT_TRUE(std::isfinite(cost) && gradient.allFinite())
          << term->name() << ": " << cost << " (" << gradient.transpose() << ")";
    }
  }

  std::shared_ptr<ConstraintTerm> goal = DeskGoal(scene, 300.0, std::nullopt, 10.0);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1e-4},
                                      {goal, 1.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  // Both run to the minimum: the panel's desk light per unit of energy is
  // nearly the spot's, so the trade between them is almost flat, and the
  // default relative cost change (1e-6) stopped the mid-range start 0.3 %
  // above it with the panel at 0.0056 of its range (since spots' direct
  // light counts each leaf's exact solid angle); at 1e-10 both end at the
  // same objective to 1e-6.
  const OptimizationRun from_zero = OptimizeChecked(&objective, model->space(), x0, 1e-10);
  const OptimizationRun from_middle =
      OptimizeChecked(&objective, model->space(), Eigen::VectorXd::Constant(x0.size(), 0.5), 1e-10);
  // What was minimised: the objective with the last barrier stage's weight
  // (Optimize leaves the caller's objective at its own weight).
  const double cost_zero = from_zero.summary.final_objective;
  const double cost_middle = from_middle.summary.final_objective;
  const TermInput input = InputAt(model.get(), from_zero.x);
  const double violation = goal->Violation(input);
  Numbers numbers("all variables start at zero");
  numbers.Add("desk_lux", goal->Achieved(input));
  numbers.Add("violation", violation);
  numbers.Add("objective_from_zero", cost_zero);
  numbers.Add("objective_from_middle", cost_middle);
  numbers.Add("iterations", from_zero.summary.iterations);
  EXPECT_LE(violation, kSatisfiedViolation) << from_zero.summary.FullReport();
  EXPECT_NEAR(cost_zero, cost_middle, 1e-3 * std::abs(cost_middle))
      << "from zero:\n"
      << from_zero.summary.FullReport() << "from the middle:\n"
      << from_middle.summary.FullReport();
}

// --------------------------------------------------------------------------
// Infeasible bounds.

TEST(StabilityBounds, MinAboveMaxIsAnErrorNamingTheKey) {
  const Scene scene = Room(300.0, 1000.0, 800.0);
  const std::string path = ::testing::TempDir() + "/stability_goals.json";
  {
    std::ofstream out(path);
    out << R"({"variables": [{"light": "Lamp", "flux": {"min": 6000, "max": 5000}},
                             {"surface": "WallX0", "reflectance": {"min": 0.8, "max": 0.3}},
                             {"light": "Spot", "exponent": {"min": 50, "max": 5}}],
               "constraints": [{"surfaces": ["Desk"], "min": 500, "max": 200}]})";
  }
  StatusOr<Goals> goals = ReadGoalsFile(path, scene);
  std::remove(path.c_str());
  ASSERT_FALSE(goals.ok());
  EXPECT_EQ(goals.status().code(), StatusCode::kInvalidArgument);
  const std::string& m = goals.status().message();
  for (const std::string& key : {"variables[0].flux.min", "variables[1].reflectance.min",
                                 "variables[2].exponent.min", "constraints[0].min"}) {
    EXPECT_NE(m.find(path + ": " + key), std::string::npos) << key << " not named in:\n" << m;
  }
  std::cout << "[ numbers  ] infeasible bounds: " << std::count(m.begin(), m.end(), '\n') + 1
            << " errors reported\n";

  // The library path without a file: DesignSpace and ConstraintTerm.
  StatusOr<DesignSpace> space =
      DesignSpace::Create(scene, {{VariableKind::kFlux, scene.FindLight("Lamp"), 6000.0, 5000.0}});
  ASSERT_FALSE(space.ok());
  EXPECT_EQ(space.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(space.status().message().find("Lamp"), std::string::npos) << space.status().message();
  EXPECT_NE(space.status().message().find("lower < upper"), std::string::npos)
      << space.status().message();
  ConstraintSpec spec;
  spec.surfaces = {scene.FindSurface("Desk")};
  spec.min = 500.0;
  spec.max = 200.0;
  StatusOr<std::shared_ptr<ConstraintTerm>> term = ConstraintTerm::Create(scene, spec);
  ASSERT_FALSE(term.ok());
  EXPECT_NE(term.status().message().find("min"), std::string::npos) << term.status().message();
}

}  // namespace
}  // namespace radiopt
