// Influence factors against central differences through full re-solves.
#include "radiopt/objective/lighting_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "radiopt/objective/internal/test_room.h"

namespace radiopt {
namespace {

// Every influence vector of `model` at its initial point against central
// differences of its re-solved state, in area-weighted norms (what the
// objectives integrate).
void ExpectInfluenceVectorsMatchCentralDifferences(LightingModel* model) {
  const DesignSpace& space = model->space();
  Eigen::VectorXd x = space.InitialPoint();
  StatusOr<const LightingState*> state = model->Evaluate(x.data(), true);
  ASSERT_TRUE(state.ok()) << state.status();
  const Eigen::MatrixXd d_b = (*state)->d_radiosity, d_h = (*state)->d_illuminance;
  const Eigen::VectorXd area = model->leaf_area_m2();
  auto norm = [&](const Eigen::VectorXd& v) { return testing_internal::AreaWeightedNorm(area, v); };
  for (int j = 0; j < space.size(); ++j) {
    const double step = 1e-4;
    Eigen::VectorXd plus = x, minus = x;
    plus[j] += step;
    minus[j] -= step;
    StatusOr<const LightingState*> sp = model->Evaluate(plus.data(), false);
    ASSERT_TRUE(sp.ok()) << sp.status();
    const Eigen::VectorXd b_plus = (*sp)->radiosity_lm_per_m2, h_plus = (*sp)->illuminance_lux;
    StatusOr<const LightingState*> sm = model->Evaluate(minus.data(), false);
    ASSERT_TRUE(sm.ok()) << sm.status();
    const Eigen::VectorXd fd_b = (b_plus - (*sm)->radiosity_lm_per_m2) / (2 * step);
    const Eigen::VectorXd fd_h = (h_plus - (*sm)->illuminance_lux) / (2 * step);
    const double scale_b = std::max(norm(fd_b), 1e-9), scale_h = std::max(norm(fd_h), 1e-9);
    const double err_b = norm(fd_b - d_b.col(j)) / scale_b;
    const double err_h = norm(fd_h - d_h.col(j)) / scale_h;
    EXPECT_LT(err_b, 1e-4) << "entry " << j << " (" << space.Describe(space.variable_of_entry(j))
                           << ") radiosity";
    EXPECT_LT(err_h, 1e-4) << "entry " << j << " (" << space.Describe(space.variable_of_entry(j))
                           << ") illuminance";
    // A free spot direction moves the light for real.
    if (space.variables()[space.variable_of_entry(j)].kind != VariableKind::kDirection)
      EXPECT_GT(norm(fd_b), 0.0) << "entry " << j << " has no effect";
  }
  EXPECT_GT(model->counters().influence_solves, 0);
}

TEST(LightingModel, InfluenceVectorsMatchCentralDifferences) {
  const Scene scene = testing_internal::SmallTestRoom();
  std::unique_ptr<LightingModel> model =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  ExpectInfluenceVectorsMatchCentralDifferences(model.get());
}

// The same check on a clustered hierarchy (cluster links with non-flat
// sources and receivers, cluster_source_error_factor 0.01, as the
// 100 000-triangle floor is solved): the influence vectors come through the
// cluster pull, gather and push of the many-column influence block, the
// differences through the radiosity block's few columns.
TEST(LightingModel, InfluenceVectorsMatchCentralDifferencesOnAClusteredHierarchy) {
  testing_internal::TestRoomOptions room;
  room.quad_cells = 6;  // 8 quads × 72 = 576 input triangles.
  const Scene scene = testing_internal::TestRoom(room);
  RefinementOptions refinement;
  refinement.bf_threshold_relative = 1e-3;
  refinement.clustering = true;
  refinement.cluster_source_error_factor = 0.01;
  std::unique_ptr<LightingModel> model = testing_internal::MakeTightTestModel(
      scene, testing_internal::EveryKindOfVariable(scene), 1000, 1, refinement);
  ASSERT_NE(model, nullptr);
  // Else the test would not exercise the cluster transport.
  EXPECT_GT(model->solution().transport().cluster_link_count(), 0);
  ExpectInfluenceVectorsMatchCentralDifferences(model.get());
}

// The evaluation's row-by-row work (direct light by receiver runs, shots,
// the tangent map, the channels' Y) runs in chunks of leaves on several
// threads: the state and the influence vectors are those of one thread.
TEST(LightingModel, ThreadsGiveTheOneThreadStateAndGradient) {
  const Scene scene = testing_internal::SmallTestRoom();
  std::unique_ptr<LightingModel> one =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  std::unique_ptr<LightingModel> two = testing_internal::MakeTightTestModel(
      scene, testing_internal::EveryKindOfVariable(scene), 1000, /*threads=*/2);
  ASSERT_GT(one->leaf_area_m2().size(), 256);  // Several chunks per thread.
  Eigen::VectorXd x = one->space().InitialPoint();
  for (int i = 0; i < x.size(); ++i) x[i] += 0.01 * (i % 3 - 1);
  one->space().Project(x.data());
  const LightingState& a = **one->Evaluate(x.data(), true);
  const LightingState& b = **two->Evaluate(x.data(), true);
  auto relative = [](const Eigen::MatrixXd& u, const Eigen::MatrixXd& v) {
    EXPECT_EQ(u.rows(), v.rows());
    EXPECT_EQ(u.cols(), v.cols());
    return (u - v).norm() / std::max(v.norm(), 1e-300);
  };
  EXPECT_LT(relative(b.radiosity_lm_per_m2, a.radiosity_lm_per_m2), 1e-12);
  EXPECT_LT(relative(b.illuminance_lux, a.illuminance_lux), 1e-12);
  EXPECT_LT(relative(b.d_radiosity, a.d_radiosity), 1e-12);
  EXPECT_LT(relative(b.d_illuminance, a.d_illuminance), 1e-12);
}

// Each solve starts from a combination of the last few points' solutions
// (solve/block_solver.h WarmStartHistory): after a path of evaluations the
// state and the influence vectors are those of a model that jumps straight
// to the point, and still match central differences there.
TEST(LightingModel, WarmStartsAlongAPathKeepTheStateAndGradient) {
  const Scene scene = testing_internal::SmallTestRoom();
  std::unique_ptr<LightingModel> walked =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  const DesignSpace& space = walked->space();
  const Eigen::VectorXd x0 = space.InitialPoint();
  Eigen::VectorXd step = Eigen::VectorXd::Zero(space.size());
  step[0] = 0.05;   // Emission.
  step[1] = -0.04;  // Reflectance.
  step[2] = 0.03;   // Flux.
  step[3] = 0.02;   // Aim.
  step[6] = -0.03;  // Exponent.
  Eigen::VectorXd x = x0;
  for (int i = 1; i <= 4; ++i) {
    x = x0 + i * step + 0.3 * i * i * step.cwiseProduct(step);
    space.Project(x.data());
    ASSERT_TRUE(walked->Evaluate(x.data(), true).ok()) << "point " << i;
  }
  const LightingState walked_state = **walked->Evaluate(x.data(), true);
  std::unique_ptr<LightingModel> direct =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  const LightingState& direct_state = **direct->Evaluate(x.data(), true);
  auto relative = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return (a - b).norm() / std::max(b.norm(), 1e-300);
  };
  EXPECT_LT(relative(walked_state.radiosity_lm_per_m2, direct_state.radiosity_lm_per_m2), 1e-9);
  EXPECT_LT(relative(walked_state.illuminance_lux, direct_state.illuminance_lux), 1e-9);
  EXPECT_LT(relative(walked_state.d_radiosity, direct_state.d_radiosity), 1e-9);
  EXPECT_LT(relative(walked_state.d_illuminance, direct_state.d_illuminance), 1e-9);
  // Central differences at the walked-to point, through the walked model
  // (its cost-only solves start from the history too).
  const Eigen::VectorXd area = walked->leaf_area_m2();
  auto norm = [&](const Eigen::VectorXd& v) { return testing_internal::AreaWeightedNorm(area, v); };
  for (int j = 0; j < space.size(); ++j) {
    const double h = 1e-4;
    Eigen::VectorXd plus = x, minus = x;
    plus[j] += h;
    minus[j] -= h;
    StatusOr<const LightingState*> sp = walked->Evaluate(plus.data(), false);
    ASSERT_TRUE(sp.ok()) << sp.status();
    const Eigen::VectorXd b_plus = (*sp)->radiosity_lm_per_m2;
    StatusOr<const LightingState*> sm = walked->Evaluate(minus.data(), false);
    ASSERT_TRUE(sm.ok()) << sm.status();
    const Eigen::VectorXd fd = (b_plus - (*sm)->radiosity_lm_per_m2) / (2 * h);
    EXPECT_LT(norm(fd - walked_state.d_radiosity.col(j)), 1e-4 * std::max(norm(fd), 1e-9))
        << "entry " << j << " (" << space.Describe(space.variable_of_entry(j)) << ")";
  }
}

// An optimiser often goes back one point (a line search's best trial, a
// run's start after its end): the model keeps the last two states, and the
// one it goes back to is the state computed there (reflectance changed
// between the points, so every influence vector differs), its gradient
// checked against central differences.
TEST(LightingModel, GoingBackOnePointReusesItsStateAndGradient) {
  const Scene scene = testing_internal::SmallTestRoom();
  std::unique_ptr<LightingModel> model =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  const DesignSpace& space = model->space();
  Eigen::VectorXd a = space.InitialPoint();
  a[0] = 0.3;
  Eigen::VectorXd b = a;
  b[1] += 0.1;  // WallX0's reflectance.
  const int64_t start = model->counters().evaluations;
  ASSERT_TRUE(model->Evaluate(a.data(), true).ok());
  const LightingState at_a = **model->Evaluate(a.data(), true);
  const LightingState at_b = **model->Evaluate(b.data(), true);
  EXPECT_EQ(model->counters().evaluations, start + 2);
  EXPECT_GT((at_a.d_radiosity - at_b.d_radiosity).norm(), 0.0);
  const LightingState& back = **model->Evaluate(a.data(), true);
  EXPECT_EQ(model->counters().evaluations, start + 2) << "went back to a: no solve";
  EXPECT_EQ(back.radiosity_lm_per_m2, at_a.radiosity_lm_per_m2);
  EXPECT_EQ(back.d_radiosity, at_a.d_radiosity);
  EXPECT_EQ(back.d_illuminance, at_a.d_illuminance);
  // b holds a gradient, so a cost-only request is served too.
  EXPECT_EQ((**model->Evaluate(b.data(), false)).d_illuminance, at_b.d_illuminance);
  EXPECT_EQ(model->counters().evaluations, start + 2);
  // The gradient it returned against central differences at a.
  const Eigen::VectorXd area = model->leaf_area_m2();
  auto norm = [&](const Eigen::VectorXd& v) { return testing_internal::AreaWeightedNorm(area, v); };
  for (int j = 0; j < space.size(); ++j) {
    const double h = 1e-4;
    Eigen::VectorXd plus = a, minus = a;
    plus[j] += h;
    minus[j] -= h;
    StatusOr<const LightingState*> sp = model->Evaluate(plus.data(), false);
    ASSERT_TRUE(sp.ok()) << sp.status();
    const Eigen::VectorXd h_plus = (*sp)->illuminance_lux;
    StatusOr<const LightingState*> sm = model->Evaluate(minus.data(), false);
    ASSERT_TRUE(sm.ok()) << sm.status();
    const Eigen::VectorXd fd = (h_plus - (*sm)->illuminance_lux) / (2 * h);
    EXPECT_LT(norm(fd - at_a.d_illuminance.col(j)), 1e-4 * std::max(norm(fd), 1e-9))
        << "entry " << j << " (" << space.Describe(space.variable_of_entry(j)) << ")";
  }
  // Only two are kept: a, two points back now, is solved again.
  const int64_t before = model->counters().evaluations;
  ASSERT_TRUE(model->Evaluate(a.data(), true).ok());
  EXPECT_EQ(model->counters().evaluations, before + 1);
}

TEST(LightingModel, EmissionOnlyProblemsNeverSolveAfterSetUp) {
  const Scene scene = testing_internal::SmallTestRoom();
  std::unique_ptr<LightingModel> model = testing_internal::MakeTightTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}});
  const LightingCounters setup = model->counters();
  EXPECT_GT(setup.setup_radiosity_solves, 0);
  Eigen::VectorXd x = model->space().InitialPoint();
  for (int i = 0; i < 5; ++i) {
    x[0] = 0.1 + 0.15 * i;
    x[1] = 0.9 - 0.1 * i;
    ASSERT_TRUE(model->Evaluate(x.data(), i % 2 == 0).ok());
  }
  EXPECT_EQ(model->counters().radiosity_solves, setup.radiosity_solves);
  EXPECT_EQ(model->counters().influence_solves, setup.influence_solves);
  EXPECT_EQ(model->counters().evaluations, 5);
  // Affine: the weighted sum equals a solve at the same point. A model that
  // also frees a reflectance (left at its value) must solve each time; the
  // same scene refines to the same hierarchy, so leaves correspond.
  std::unique_ptr<LightingModel> solving = testing_internal::MakeTightTestModel(
      scene, {{VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0},
              {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0},
              {VariableKind::kReflectance, scene.FindSurface("Floor"), 0.1, 0.9}});
  Eigen::VectorXd x_solving = solving->space().InitialPoint();
  x_solving.head(2) = x;
  const Eigen::VectorXd b_sum = (*model->Evaluate(x.data(), false))->radiosity_lm_per_m2;
  const int64_t solves = solving->counters().radiosity_solves;
  const Eigen::VectorXd b_solved =
      (*solving->Evaluate(x_solving.data(), false))->radiosity_lm_per_m2;
  EXPECT_GT(solving->counters().radiosity_solves, solves);
  ASSERT_EQ(b_sum.size(), b_solved.size());
  EXPECT_LT((b_sum - b_solved).norm(), 1e-8 * b_solved.norm());
}

TEST(LightingModel, CountsSolvesThatStopAboveTheirTolerance) {
  const Scene scene = testing_internal::SmallTestRoom();
  // Converged solves are not counted...
  std::unique_ptr<LightingModel> converged =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  Eigen::VectorXd x = converged->space().InitialPoint();
  x[0] = 0.4;
  ASSERT_TRUE(converged->Evaluate(x.data(), true).ok());
  EXPECT_EQ(converged->counters().unconverged_radiosity_solves, 0);
  EXPECT_EQ(converged->counters().unconverged_influence_solves, 0);
  // ... and one BiCGSTAB iteration cannot reach 1e-12 in a room with
  // inter-reflection: every solve is counted, none is dropped.
  std::unique_ptr<LightingModel> stopped = testing_internal::MakeTightTestModel(
      scene, testing_internal::EveryKindOfVariable(scene), /*max_solver_iterations=*/1);
  ASSERT_TRUE(stopped->Evaluate(x.data(), true).ok());
  const LightingCounters& c = stopped->counters();
  EXPECT_EQ(c.unconverged_radiosity_solves, c.radiosity_solves);
  EXPECT_EQ(c.unconverged_influence_solves, c.influence_solves);
  EXPECT_GT(c.unconverged_radiosity_solves, 0);
  EXPECT_GT(c.unconverged_influence_solves, 0);
}

TEST(LightingModel, CostOnlyEvaluationComputesNoInfluence) {
  const Scene scene = testing_internal::SmallTestRoom();
  std::unique_ptr<LightingModel> model =
      testing_internal::MakeTightTestModel(scene, testing_internal::EveryKindOfVariable(scene));
  const int64_t before = model->counters().influence_solves;
  Eigen::VectorXd x = model->space().InitialPoint();
  x[0] = 0.3;
  StatusOr<const LightingState*> s = model->Evaluate(x.data(), false);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE((*s)->has_gradient);
  EXPECT_EQ(model->counters().influence_solves, before);
  EXPECT_EQ(model->counters().cost_only_evaluations, 1);
  // The same point again is memoised.
  ASSERT_TRUE(model->Evaluate(x.data(), false).ok());
  EXPECT_EQ(model->counters().evaluations, 1);
}

TEST(DesignSpace, RejectsImpossibleVariablesNamingThem) {
  const Scene scene = testing_internal::SmallTestRoom();
  StatusOr<DesignSpace> space = DesignSpace::Create(
      scene, {{VariableKind::kReflectance, scene.FindSurface("Floor"), 0.2, 1.5},
              {VariableKind::kFlux, scene.FindLight("Spot"), 10.0, 5.0},
              {VariableKind::kEmission, 99, 0.0, 1.0}});
  ASSERT_FALSE(space.ok());
  const std::string& msg = space.status().message();
  EXPECT_NE(msg.find("variable 0 (reflectance of surface 'Floor')"), std::string::npos) << msg;
  EXPECT_NE(msg.find("variable 1 (flux of light 'Spot')"), std::string::npos) << msg;
  EXPECT_NE(msg.find("variable 2 (emission): target 99"), std::string::npos) << msg;
}

TEST(DesignSpace, ApplyWritesPhysicalValuesAndSplitsSharedMaterials) {
  const Scene scene = testing_internal::SmallTestRoom();
  StatusOr<DesignSpace> space = DesignSpace::Create(
      scene, {{VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.1, 0.9},
              {VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}});
  ASSERT_TRUE(space.ok()) << space.status();
  Eigen::VectorXd x = space->InitialPoint();
  EXPECT_NEAR(space->Physical(x.data(), 1), 800.0, 1e-9);
  x[0] = 0.5;
  x[1] = 0.25;
  const Scene applied = space->Apply(x.data());
  const Surface& wall = applied.surfaces[applied.FindSurface("WallX0")];
  EXPECT_NEAR(Luminance(applied.materials[wall.material].reflectance), 0.5, 1e-12);
  // The other walls share the original material and keep it.
  const Surface& other = applied.surfaces[applied.FindSurface("WallX1")];
  EXPECT_NE(other.material, wall.material);
  EXPECT_EQ(applied.materials[other.material].reflectance[0], 0.6);
  EXPECT_NEAR(applied.lights[0].flux_lm, 500.0, 1e-9);
}

}  // namespace
}  // namespace radiopt
