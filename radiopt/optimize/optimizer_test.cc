// Known-answer tests of the goal-based optimiser: small scenes whose optimum
// is known in closed form (Howell's form factor), by construction (a design
// solved once at a known value) or by a 1-D search of the same objective.
#include "radiopt/optimize/optimizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "radiopt/hierarchy/analytic_form_factors.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/objective/gradient_check.h"
#include "radiopt/objective/internal/test_room.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/objective/terms.h"
#include "radiopt/optimize/internal/design_manifold.h"
#include "radiopt/optimize/internal/test_model.h"
#include "radiopt/optimize/internal/unit_interval_search.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

// Coarse refinement: these tests check the optimiser, not the solver, and
// must run in seconds on a loaded machine.
using testing_internal::CoarseRadiosityOptions;
using testing_internal::MakeCoarseTestModel;

std::shared_ptr<ConstraintTerm> MakeConstraint(const Scene& scene, ConstraintSpec spec) {
  StatusOr<std::shared_ptr<ConstraintTerm>> term = ConstraintTerm::Create(scene, std::move(spec));
  EXPECT_TRUE(term.ok()) << term.status();
  return term.ok() ? *term : nullptr;
}

// The aggregate a constraint sees at x, through the model.
double AchievedAt(LightingModel* model, const ConstraintTerm& term, const Eigen::VectorXd& x) {
  StatusOr<const LightingState*> state = model->Evaluate(x.data(), false);
  EXPECT_TRUE(state.ok()) << state.status();
  if (!state.ok()) return std::nan("");
  return term.Achieved(TermInput{*model, **state, x.data()});
}

// A closed 4 × 2.5 × 3 m room: an emissive ceiling panel, a desk, a point
// lamp and a spot. `wall_x0_reflectance` is WallX0's (grey) reflectance.
Scene SmallRoom(double wall_x0_reflectance) {
  testing_internal::TestRoomOptions options;
  options.wall_reflectance = Rgb::Constant(0.6);
  options.wall_x0_reflectance = wall_x0_reflectance;
  options.lamp_lm = 1000.0;
  return testing_internal::TestRoom(options);
}

// 1. H_receiver = F E for a black pair of parallel unit squares 1 m apart,
// so the exitance that gives 50 lx is 50 / F.
TEST(Optimizer, EmitterExitanceForATargetIlluminanceMatchesHowell) {
  SceneBuilder b;
  const int emitter = b.AddMaterial("emitter", Rgb::Zero(), Rgb::Constant(100.0 / kPi));
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Emitter", emitter, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));  // Faces -Y.
  b.AddQuad("Receiver", black, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));   // Faces +Y.
  StatusOr<Scene> built = std::move(b).Build();
  ASSERT_TRUE(built.ok()) << built.status();
  const Scene& scene = *built;
  const double target_lux = 50.0;
  const double form_factor = ParallelRectanglesFormFactor(1, 1, 1);
  const double expected_exitance = target_lux / form_factor;

  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Emitter"), 0.0, 1000.0}});
  ASSERT_NE(model, nullptr);
  ConstraintSpec spec;
  spec.surfaces = {scene.FindSurface("Receiver")};
  spec.equal = target_lux;
  std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{goal, 1.0}, {std::make_shared<BarrierTerm>(), 1e-6}});
  const Eigen::VectorXd x0 = model->space().InitialPoint();
  ASSERT_NEAR(model->space().Physical(x0.data(), 0), 100.0, 1e-9);

  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x =
      Optimize(objective, model->space(), x0, OptimizerOptions(), &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_EQ(summary.outcome, OptimizerOutcome::kConverged) << summary.FullReport();
  const double exitance = model->space().Physical(x->data(), 0);
  const double achieved = AchievedAt(model.get(), *goal, *x);
  EXPECT_NEAR(exitance, expected_exitance, 0.01 * expected_exitance)
      << "F (Howell) " << form_factor << ", model F " << achieved / exitance << "\n"
      << summary.FullReport();
  EXPECT_NEAR(achieved, target_lux, 1e-3 * target_lux) << summary.FullReport();
  std::cout << "[ numbers  ] exitance " << exitance << " lm/m2 (expected " << expected_exitance
            << ", rel err " << (exitance - expected_exitance) / expected_exitance << "), achieved "
            << achieved << " lx, " << summary.BriefReport() << "\n";
}

// 2. Maximising a small target's illuminance turns the spot towards it.
TEST(Optimizer, SpotAimedAtAnOffAxisTargetPointsAtIt) {
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  // An 8 × 8 m floor of four quads, facing up.
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 2; ++k) {
      b.AddQuad("Floor" + std::to_string(2 * i + k), black, Vec3(-4.0 + 4 * i, 0, -4.0 + 4 * k),
                Vec3(0, 0, 4), Vec3(4, 0, 0));
    }
  }
  const Vec3 target_centre(2.0, 0.02, 1.0);
  const double half = 0.2;
  b.AddQuad("Target", black, target_centre - Vec3(half, 0, half), Vec3(0, 0, 2 * half),
            Vec3(2 * half, 0, 0));
  const Vec3 light_position(0, 3, 0);
  b.AddSpotLight("Spot", light_position, Vec3(0, -1, 0), 20.0, 1000.0);
  StatusOr<Scene> built = std::move(b).Build();
  ASSERT_TRUE(built.ok()) << built.status();
  const Scene& scene = *built;

  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kDirection, scene.FindLight("Spot")}});
  ASSERT_NE(model, nullptr);
  // Aimed at it, the target gets I0 cos θ_r / r² ≈ 3342 × 0.80 / 14 ≈ 190
  // lx: a minimum of 1000 lx is never met, so its penalty keeps pulling
  // towards the brightest aim.
  ConstraintSpec spec;
  spec.surfaces = {scene.FindSurface("Target")};
  spec.min = 1000.0;
  std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{goal, 1.0}});
  const Eigen::VectorXd x0 = model->space().InitialPoint();
  const double initial_lux = AchievedAt(model.get(), *goal, x0);

  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x =
      Optimize(objective, model->space(), x0, OptimizerOptions(), &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_NE(summary.outcome, OptimizerOutcome::kFailed) << summary.FullReport();
  const Vec3 aim = model->space().Direction(x->data(), 0);
  const Vec3 wanted = (target_centre - light_position).normalized();
  const double angle_deg = std::acos(std::clamp(aim.dot(wanted), -1.0, 1.0)) * 180.0 / kPi;
  const double final_lux = AchievedAt(model.get(), *goal, *x);
  EXPECT_LT(angle_deg, 2.0) << "aim (" << aim.transpose() << "), wanted (" << wanted.transpose()
                            << "); target " << initial_lux << " -> " << final_lux << " lx\n"
                            << summary.FullReport();
  EXPECT_GT(final_lux, 150.0) << "aimed at the target it should get ~190 lx";
  std::cout << "[ numbers  ] aim error " << angle_deg << " deg, target " << initial_lux << " -> "
            << final_lux << " lx, " << summary.BriefReport() << "\n";
}

// 3. The reflectance that gives a wall the radiosity it had at ρ = 0.5 is 0.5.
TEST(Optimizer, ReflectanceForATargetRadiosityRecoversTheKnownValue) {
  const double known_reflectance = 0.5;
  const Scene reference = SmallRoom(known_reflectance);
  StatusOr<RadiositySolution> solved = SolveRadiosity(reference, CoarseRadiosityOptions(), nullptr);
  ASSERT_TRUE(solved.ok()) << solved.status();
  const double target =
      ComputeSurfaceStatistics(*solved)[reference.FindSurface("WallX0")].mean_radiosity_lm_per_m2;
  ASSERT_GT(target, 0.0);

  const Scene scene = SmallRoom(0.2);
  const int wall = scene.FindSurface("WallX0");
  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kReflectance, wall, 0.05, 0.95}});
  ASSERT_NE(model, nullptr);
  ConstraintSpec spec;
  spec.surfaces = {wall};
  spec.quantity = ConstraintQuantity::kRadiosity;
  spec.equal = target;
  std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{goal, 1.0}, {std::make_shared<BarrierTerm>(), 1e-6}});
  const Eigen::VectorXd x0 = model->space().InitialPoint();
  ASSERT_NEAR(model->space().Physical(x0.data(), 0), 0.2, 1e-9);

  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x =
      Optimize(objective, model->space(), x0, OptimizerOptions(), &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_EQ(summary.outcome, OptimizerOutcome::kConverged) << summary.FullReport();
  const double reflectance = model->space().Physical(x->data(), 0);
  const double achieved = AchievedAt(model.get(), *goal, *x);
  EXPECT_NEAR(reflectance, known_reflectance, 0.01 * known_reflectance)
      << "target radiosity " << target << " lm/m2\n"
      << summary.FullReport();
  EXPECT_NEAR(achieved, target, 1e-3 * target) << summary.FullReport();
  EXPECT_GT(model->counters().radiosity_solves, model->counters().setup_radiosity_solves)
      << "a free reflectance needs re-solves";
  std::cout << "[ numbers  ] reflectance " << reflectance << " (rel err "
            << (reflectance - known_reflectance) / known_reflectance << "), radiosity " << achieved
            << " vs " << target << " lm/m2, " << summary.BriefReport() << "\n";
}

// 4. Energy against a desk minimum: f(Φ) = w Φ + W ((H_min − H(Φ))/H_min)²
// + barrier is 1-D; the optimiser must find the minimum a scan finds.
TEST(Optimizer, EnergyVersusDeskGoalTradeOffMatchesAOneDimensionalSearch) {
  const Scene scene = SmallRoom(0.6);
  const int lamp = scene.FindLight("Lamp");
  const double upper_lm = 5000.0;
  std::unique_ptr<LightingModel> model =
      MakeCoarseTestModel(scene, {{VariableKind::kFlux, lamp, 0.0, upper_lm}});
  ASSERT_NE(model, nullptr);
  const int desk = scene.FindSurface("Desk");
  // Desk illuminance per lumen of the lamp (the panel adds a constant).
  ConstraintSpec probe_spec;
  probe_spec.surfaces = {desk};
  probe_spec.min = 1.0;
  std::shared_ptr<ConstraintTerm> probe = MakeConstraint(scene, probe_spec);
  ASSERT_NE(probe, nullptr);
  Eigen::VectorXd x_probe(1);
  x_probe[0] = 0.0;
  const double h_at_zero = AchievedAt(model.get(), *probe, x_probe);
  x_probe[0] = 1.0;
  const double lux_per_lm = (AchievedAt(model.get(), *probe, x_probe) - h_at_zero) / upper_lm;
  ASSERT_GT(lux_per_lm, 0.0);
  // The goal alone would need 2500 lm; an energy weight that costs ~5 % of
  // it at the optimum (w = 2 s W a / H_min for a shortfall s).
  const double goal_lux = h_at_zero + lux_per_lm * 2500.0;
  const double goal_weight = 1.0;
  const double energy_weight = 2.0 * 0.05 * goal_weight * lux_per_lm / goal_lux;
  ConstraintSpec spec;
  spec.surfaces = {desk};
  spec.min = goal_lux;
  spec.weight = goal_weight;
  std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), energy_weight},
                                      {goal, 1.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});

  OptimizerSummary summary;
  const Eigen::VectorXd x0 = model->space().InitialPoint();
  StatusOr<Eigen::VectorXd> x =
      Optimize(objective, model->space(), x0, OptimizerOptions(), &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_EQ(summary.outcome, OptimizerOutcome::kConverged) << summary.FullReport();
  const double flux = model->space().Physical(x->data(), 0);

  int failed = 0;
  const double u_best = testing_internal::MinimiseOnUnitInterval(
      [&](double u) {
        double cost = 0.0;
        if (!objective.Evaluate(&u, &cost, nullptr)) {
          ++failed;
          return std::numeric_limits<double>::infinity();
        }
        return cost;
      },
      /*samples=*/200, /*tolerance=*/1e-10);
  EXPECT_EQ(failed, 0) << "the objective failed at points inside the bounds";
  Eigen::VectorXd x_best(1);
  x_best[0] = u_best;
  const double scan_flux = model->space().Physical(x_best.data(), 0);
  EXPECT_NEAR(flux, scan_flux, 0.005 * scan_flux) << summary.FullReport();
  // A real trade-off: the goal is missed by a few per cent, not abandoned.
  const double achieved = AchievedAt(model.get(), *goal, *x);
  EXPECT_LT(achieved, goal_lux);
  EXPECT_GT(achieved, 0.9 * goal_lux);
  // Stationarity of w Φ + W ((H_min − H)/H_min)² with H affine in Φ puts
  // the optimum at a 5 % shortfall (the barrier moves it by ~1e-5).
  EXPECT_NEAR(achieved / goal_lux, 0.95, 1e-3) << "closed-form optimum missed";
  std::cout << "[ numbers  ] flux " << flux << " lm vs scan " << scan_flux << " (rel "
            << (flux - scan_flux) / scan_flux << "), desk " << achieved << " of " << goal_lux
            << " lx, " << summary.BriefReport() << "\n";
}

// 5. A heavy energy weight pushes every output to its lower bound; the
// barrier (and Ceres shortening steps where it is undefined) keeps every
// iterate inside the bounds.
TEST(Optimizer, BoundsHoldUnderBarrierPressure) {
  const Scene scene = SmallRoom(0.6);
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0},
              {VariableKind::kFlux, scene.FindLight("Spot"), 100.0, 2000.0}});
  ASSERT_NE(model, nullptr);
  const DesignSpace& space = model->space();
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  int reports = 0;
  std::vector<std::string> outside;
  OptimizerOptions options;
  options.callback = [&](const IterationReport& it) {
    ++reports;
    if (!space.IsFeasible(it.x)) outside.push_back("iteration " + std::to_string(it.iteration));
    for (size_t v = 0; v < space.variables().size(); ++v) {
      const VariableSpec& s = space.variables()[v];
      const double value = space.Physical(it.x, static_cast<int>(v));
      if (!(value >= s.lower && value <= s.upper)) {
        std::ostringstream os;
        os << "iteration " << it.iteration << ": " << space.Describe(static_cast<int>(v)) << " = "
           << value;
        outside.push_back(os.str());
      }
    }
    return true;
  };
  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x = Optimize(objective, space, space.InitialPoint(), options, &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_NE(summary.outcome, OptimizerOutcome::kFailed) << summary.FullReport();
  EXPECT_GT(summary.iterations, 0);
  EXPECT_GT(reports, 1);
  for (const std::string& o : outside) ADD_FAILURE() << "outside the bounds at " << o;
  EXPECT_TRUE(space.IsFeasible(x->data()));
  std::ostringstream numbers;
  for (size_t v = 0; v < space.variables().size(); ++v) {
    const VariableSpec& s = space.variables()[v];
    const double value = space.Physical(x->data(), static_cast<int>(v));
    const double fraction = (value - s.lower) / (s.upper - s.lower);
    EXPECT_GE(value, s.lower) << space.Describe(static_cast<int>(v));
    EXPECT_LT(fraction, 0.01) << space.Describe(static_cast<int>(v)) << " = " << value
                              << " is not near its lower bound " << s.lower << "\n"
                              << summary.FullReport();
    numbers << " " << space.Describe(static_cast<int>(v)) << " " << value;
  }
  std::cout << "[ numbers  ]" << numbers.str() << "; " << reports << " callbacks, "
            << summary.BriefReport() << "\n";
}

// 5b. Barrier continuation: the weight falls 1e-4 → 1e-6 → 1e-8 stage by
// stage, iterations are counted across stages, and each weaker barrier lets
// outputs pushed onto their bounds (by energy alone) sit closer to them —
// on the central path u ≈ w/(∂f/∂u), a hundred times closer per stage.
TEST(Optimizer, BarrierWeightFallsStageByStageAndFreesTheBounds) {
  const Scene scene = SmallRoom(0.6);
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0}});
  ASSERT_NE(model, nullptr);
  const DesignSpace& space = model->space();
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  std::vector<int> stages, iterations;
  std::vector<double> weights;
  Eigen::VectorXd end_of_first_stage;
  OptimizerOptions options;
  options.callback = [&](const IterationReport& it) {
    stages.push_back(it.stage);
    iterations.push_back(it.iteration);
    weights.push_back(it.barrier_weight);
    if (it.stage == 0) end_of_first_stage = Eigen::Map<const Eigen::VectorXd>(it.x, space.size());
    return true;
  };
  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x = Optimize(objective, space, space.InitialPoint(), options, &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_EQ(summary.stages, 3) << summary.FullReport();
  EXPECT_EQ(summary.final_barrier_weight, 1e-8);
  // The stages reweight a copy: the caller's objective is as it was given,
  // and the summary's terms are evaluated with the last stage's weight.
  EXPECT_EQ(objective.terms()[1].weight, 1e-4) << "Optimize must not change its input";
  ASSERT_EQ(summary.terms.size(), 2u);
  {
    SumFunction last_stage = objective;
    last_stage.set_weight(1, 1e-8);
    double cost = 0.0;
    ASSERT_TRUE(last_stage.Evaluate(x->data(), &cost, nullptr));
    EXPECT_DOUBLE_EQ(summary.final_objective, cost);
    EXPECT_DOUBLE_EQ(summary.terms[1].final_value, last_stage.last_values()[1]);
    EXPECT_EQ(summary.terms[1].name, "barrier");
  }
  EXPECT_EQ(summary.final_x, *x);
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.back(), 2);
  for (size_t k = 1; k < stages.size(); ++k) {
    EXPECT_GE(stages[k], stages[k - 1]);
    EXPECT_EQ(iterations[k], iterations[k - 1] + 1)
        << "iterations count across stages, at " << k << " (stage " << stages[k] << ")";
    EXPECT_LE(weights[k], weights[k - 1]);
  }
  EXPECT_EQ(weights.front(), 1e-4);
  EXPECT_EQ(weights.back(), 1e-8);
  ASSERT_EQ(end_of_first_stage.size(), space.size());
  for (int j = 0; j < space.size(); ++j) {
    EXPECT_GT((*x)[j], 0.0);
    EXPECT_LT((*x)[j], 0.1 * end_of_first_stage[j])
        << space.Describe(space.variable_of_entry(j)) << ": " << end_of_first_stage[j]
        << " after stage 0, " << (*x)[j] << " at the end\n"
        << summary.FullReport();
  }
  std::cout << "[ numbers  ] after stage 0: " << end_of_first_stage.transpose()
            << "; final: " << x->transpose() << "; " << summary.BriefReport() << "\n";
}

// 5b. Each stage is scaled by its gradient in the coordinates Ceres steps
// in (the charts' and the spheres' tangents), so that its first step is a
// unit one in every chart: TangentGradientMaxNorm against central
// differences through the manifold's own Plus. The ambient gradient, which
// scaled the stages before, is larger by 1/(du/dt) on entries near a bound
// (here the panel, at 0.1 % of its range; on the default goals ~1e6, and a
// stage's first line search failed: README, "Time per BFGS iteration").
TEST(Optimizer, StagesAreScaledByTheGradientInCeresCoordinates) {
  const Scene scene = SmallRoom(0.6);
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0},
              {VariableKind::kDirection, scene.FindLight("Spot"), 0.0, 0.0}});
  ASSERT_NE(model, nullptr);
  const DesignSpace& space = model->space();
  ConstraintSpec desk;
  desk.surfaces = {scene.FindSurface("Desk")};
  desk.equal = 150.0;
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1e-3},
                                      {MakeConstraint(scene, desk), 1.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  Eigen::VectorXd x = space.InitialPoint();
  x[0] = 1e-3;  // The panel near its lower bound, where the chart is flat.
  const optimize_internal::DesignManifold manifold(space);
  ASSERT_EQ(manifold.TangentSize(), space.size() - 1);  // One sphere.
  const double tangent_norm =
      optimize_internal::TangentGradientMaxNorm(&objective, manifold, x.data());
  double by_differences = 0.0;
  // Above the solves' own noise (relative residual 1e-8 of a cost ~4).
  const double h = 1e-4;
  for (int k = 0; k < manifold.TangentSize(); ++k) {
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(manifold.TangentSize());
    Eigen::VectorXd plus(space.size()), minus(space.size());
    delta[k] = h;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), plus.data()));
    delta[k] = -h;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), minus.data()));
    double f_plus = 0.0, f_minus = 0.0;
    ASSERT_TRUE(objective.Evaluate(plus.data(), &f_plus, nullptr));
    ASSERT_TRUE(objective.Evaluate(minus.data(), &f_minus, nullptr));
    by_differences = std::max(by_differences, std::abs(f_plus - f_minus) / (2 * h));
  }
  // The influence solves' tolerance (1e-7) leaves the gradient ~4e-5 off
  // (lighting_model.h); the ambient norm would be 2.5 times off.
  EXPECT_NEAR(tangent_norm, by_differences, 1e-4 * by_differences);
  std::vector<double> ambient(space.size());
  double cost = 0.0, ambient_norm = 0.0;
  ASSERT_TRUE(objective.Evaluate(x.data(), &cost, ambient.data()));
  for (double g : ambient) ambient_norm = std::max(ambient_norm, std::abs(g));
  EXPECT_GT(ambient_norm, 2 * tangent_norm) << "the panel's entry should dominate the ambient norm";
  std::cout << "[ numbers  ] tangent max norm " << tangent_norm << ", by differences "
            << by_differences << ", ambient " << ambient_norm << "\n";
}

// 5b. A stage's last point is Ceres' own, feasible as it is: re-projecting
// its spot direction changed it by rounding, and the memoised model then
// solved that point twice more (the stage-end report's cost, the next
// stage's gradient), and the final point once more after the start's cost.
// Only the start is evaluated cost-only at the end.
TEST(Optimizer, StageEndsAndTheFinalPointAreNotSolvedAgain) {
  const Scene scene = SmallRoom(0.6);
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0},
              {VariableKind::kDirection, scene.FindLight("Spot")},
              {VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.1, 0.9}});
  ASSERT_NE(model, nullptr);
  ConstraintSpec spec;
  spec.surfaces = {scene.FindSurface("Desk")};
  spec.min = 300.0;
  std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1e-4},
                                      {goal, 10.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  const int64_t setup_evaluations = model->counters().evaluations;
  OptimizerOptions options;
  options.max_iterations = 60;
  OptimizerSummary summary;
  const Eigen::VectorXd x0 = model->space().InitialPoint();
  StatusOr<Eigen::VectorXd> x = Optimize(objective, model->space(), x0, options, &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_GE(summary.stages, 2) << summary.FullReport();
  const LightingCounters& counters = model->counters();
  std::cout << "[ numbers  ] " << summary.BriefReport() << "; model evaluations "
            << counters.evaluations - setup_evaluations << " (cost-only "
            << counters.cost_only_evaluations << "), Ceres " << summary.gradient_evaluations
            << " gradient evaluations\n";
  EXPECT_LE(counters.cost_only_evaluations, 1) << summary.FullReport();
  // Both ends are served from the model's memo now: no solve.
  const int64_t after = counters.evaluations;
  double cost = 0.0;
  ASSERT_TRUE(objective.Evaluate(x0.data(), &cost, nullptr));
  ASSERT_TRUE(objective.Evaluate(x->data(), &cost, nullptr));
  EXPECT_EQ(counters.evaluations, after);
  EXPECT_TRUE(model->space().IsFeasible(x->data()));
}

// 6. Emissions and fluxes only: the lighting is affine in x, so after
// set-up no radiosity or influence solve runs, however many iterations.
TEST(Optimizer, EmissionOnlyProblemsSolveNothingAfterSetUp) {
  const Scene scene = SmallRoom(0.6);
  auto run = [&](std::vector<VariableSpec> specs, int max_iterations, LightingCounters* counters,
                 OptimizerSummary* summary) {
    std::unique_ptr<LightingModel> model = MakeCoarseTestModel(scene, std::move(specs));
    ASSERT_NE(model, nullptr);
    ConstraintSpec spec;
    spec.surfaces = {scene.FindSurface("Desk")};
    spec.min = 400.0;
    std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
    ASSERT_NE(goal, nullptr);
    SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1e-4},
                                        {goal, 10.0},
                                        {std::make_shared<BarrierTerm>(), 1e-4}});
    OptimizerOptions options;
    options.max_iterations = max_iterations;
    StatusOr<Eigen::VectorXd> x =
        Optimize(objective, model->space(), model->space().InitialPoint(), options, summary);
    ASSERT_TRUE(x.ok()) << x.status();
    *counters = model->counters();
  };
  LightingCounters linear;
  OptimizerSummary summary;
  run({{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
       {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0},
       {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}},
      200, &linear, &summary);
  EXPECT_GT(summary.iterations, 0) << summary.FullReport();
  EXPECT_GT(linear.evaluations, 0);
  EXPECT_GT(linear.setup_radiosity_solves, 0);
  EXPECT_EQ(linear.radiosity_solves, linear.setup_radiosity_solves) << summary.FullReport();
  EXPECT_EQ(linear.influence_solves, linear.setup_influence_solves) << summary.FullReport();
  std::cout << "[ numbers  ] linear: " << summary.iterations << " iterations, "
            << linear.evaluations << " evaluations, radiosity solves " << linear.radiosity_solves
            << " (setup " << linear.setup_radiosity_solves << "), influence solves "
            << linear.influence_solves << " (setup " << linear.setup_influence_solves << ")\n";

  // Control: the same counters do move once a reflectance is free.
  LightingCounters nonlinear;
  OptimizerSummary summary2;
  run({{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
       {VariableKind::kReflectance, scene.FindSurface("Floor"), 0.1, 0.9}},
      3, &nonlinear, &summary2);
  EXPECT_GT(summary2.iterations, 0) << summary2.FullReport();
  EXPECT_GT(nonlinear.radiosity_solves, nonlinear.setup_radiosity_solves);
  EXPECT_GT(nonlinear.influence_solves, nonlinear.setup_influence_solves);
  std::cout << "[ numbers  ] with a reflectance: radiosity solves " << nonlinear.radiosity_solves
            << " (setup " << nonlinear.setup_radiosity_solves << "), influence solves "
            << nonlinear.influence_solves << " (setup " << nonlinear.setup_influence_solves
            << ")\n";
}

// 7. A cancel flag raised at iteration 2 stops the solve there with a
// feasible design.
TEST(Optimizer, CancelStopsAtTheNextIterationWithAFeasibleDesign) {
  const Scene scene = SmallRoom(0.6);
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0},
              {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}});
  ASSERT_NE(model, nullptr);
  ConstraintSpec spec;
  spec.surfaces = {scene.FindSurface("Desk")};
  spec.min = 400.0;
  std::shared_ptr<ConstraintTerm> goal = MakeConstraint(scene, spec);
  ASSERT_NE(goal, nullptr);
  SumFunction objective(model.get(), {{std::make_shared<EnergyTerm>(), 1e-4},
                                      {goal, 10.0},
                                      {std::make_shared<BarrierTerm>(), 1e-4}});
  std::atomic<bool> cancel{false};
  int last_iteration = -1;
  OptimizerOptions options;
  options.cancel = &cancel;
  options.callback = [&](const IterationReport& it) {
    last_iteration = it.iteration;
    if (it.iteration == 2) cancel.store(true);
    return true;
  };
  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x =
      Optimize(objective, model->space(), model->space().InitialPoint(), options, &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  EXPECT_EQ(summary.outcome, OptimizerOutcome::kCancelled) << summary.FullReport();
  EXPECT_EQ(last_iteration, 2) << "callbacks ran after the cancel";
  EXPECT_EQ(summary.iterations, 2) << summary.FullReport();
  EXPECT_TRUE(model->space().IsFeasible(x->data()));
  EXPECT_LE(summary.final_objective, summary.initial_objective) << summary.FullReport();
  std::cout << "[ numbers  ] " << summary.BriefReport() << "\n";
}

// 8. A run that "converges" on a line search out of trials is restarted.
// An analytic objective over three entries (no lighting): an energy-like
// a·u0 and a quadratic hinge penalty on E = u0·q(u1, u2), the analogue of
// a spot's flux and aim under a desk goal,
//   f = a u0 + K max(0, 1 − E/E0)²,   q = 1 − (u1 − 0.3)² − (u2 − 0.6)²,
// whose minimum is at q = 1, u0 = E0 (1 − r), r = a E0 / (2K):
//   f* = a E0 − a² E0² / (4K).
// Started with the penalty inactive, BFGS's steps switch it on and off, and
// one of its directions runs into the penalty's wall (value 1.2e5 at the
// first trial, 26.4 at the start, in Ceres' units); the zoom's
// interpolation keeps to the bracket's low end, runs out of trials, and
// Ceres reports convergence on the function tolerance: without the restart
// the run stopped at 5.276e-6, 5.5 % above f*.
class HingeTestTerm : public ObjectiveTerm {
 public:
  static constexpr double kA = 1e-5, kK = 1.0, kE0 = 0.5;
  std::string name() const override { return "hinge"; }
  bool NeedsLighting() const override { return false; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override {
    const double* u = input.x;
    const double d1 = u[1] - 0.3, d2 = u[2] - 0.6;
    const double q = 1.0 - d1 * d1 - d2 * d2;
    const double r = std::max(0.0, 1.0 - u[0] * q / kE0);
    *value = kA * u[0] + kK * r * r;
    if (gradient != nullptr) {
      const double df_de = -2.0 * kK * r / kE0;
      gradient->d_x[0] += kA + df_de * q;
      gradient->d_x[1] += df_de * u[0] * (-2.0 * d1);
      gradient->d_x[2] += df_de * u[0] * (-2.0 * d2);
    }
    return true;
  }
};

TEST(Optimizer, ARunThatConvergesOnAnExhaustedLineSearchIsRestarted) {
  const Scene scene = SmallRoom(0.6);
  std::unique_ptr<LightingModel> model = MakeCoarseTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Lamp"), 0.0, 5000.0},
              {VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.1, 0.9}});
  ASSERT_NE(model, nullptr);
  const auto term = std::make_shared<HingeTestTerm>();
  // Its gradient, against differences.
  SumFunction objective(model.get(), {{term, 1.0}});
  Eigen::VectorXd x0(3);
  x0 << 0.99, 0.9, 0.8;
  const GradientCheckResult check = CheckGradient(objective, x0.data(), model->space());
  ASSERT_TRUE(check.evaluated) << check.error;
  EXPECT_LT(check.max_relative_error, 1e-6) << check.Table();
  std::vector<int> reported;
  OptimizerOptions options;
  options.max_iterations = 1000;
  options.callback = [&](const IterationReport& it) {
    reported.push_back(it.iteration);
    return true;
  };
  OptimizerSummary summary;
  StatusOr<Eigen::VectorXd> x = Optimize(objective, model->space(), x0, options, &summary);
  ASSERT_TRUE(x.ok()) << x.status();
  std::cout << "[ numbers  ] " << summary.BriefReport() << "; x " << x->transpose() << "\n";
  const double a = HingeTestTerm::kA, k = HingeTestTerm::kK, e0 = HingeTestTerm::kE0;
  const double f_min = a * e0 - a * a * e0 * e0 / (4.0 * k);
  EXPECT_EQ(summary.outcome, OptimizerOutcome::kConverged) << summary.FullReport();
  EXPECT_GE(summary.restarts, 1) << summary.FullReport();
  EXPECT_LT(summary.final_objective, f_min * (1.0 + 1e-4)) << summary.FullReport();
  EXPECT_NEAR((*x)[1], 0.3, 1e-2);
  EXPECT_NEAR((*x)[2], 0.6, 1e-2);
  // Iterations are numbered on across the restart, each reported once.
  ASSERT_FALSE(reported.empty());
  for (size_t i = 0; i < reported.size(); ++i) EXPECT_EQ(reported[i], static_cast<int>(i));
  EXPECT_EQ(reported.back(), summary.iterations);
}

}  // namespace
}  // namespace radiopt
