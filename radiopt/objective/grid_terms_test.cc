#include "radiopt/objective/grid_terms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "radiopt/objective/gradient_check.h"
#include "radiopt/objective/internal/test_room.h"
#include "radiopt/solve/grids.h"

namespace radiopt {
namespace {

using testing_internal::TestRoom;
using testing_internal::TestRoomOptions;

// The test room with a lamp; every kind of variable free; receivers on a
// desk grid (first) and a wall grid.
class GridTermsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    TestRoomOptions o;
    o.lamp_lm = 600.0;
    o.spot_efficacy_lm_per_w = 100.0;
    scene_ = new Scene(TestRoom(o));
    scene_->lights[scene_->FindLight("Lamp")].luminous_efficacy_lm_per_w = 80.0;
    GridDefinition desk;
    desk.name = "Desk";
    desk.height_m = 0.75;
    desk.rectangle_min_xz = {1.5, 1.0};
    desk.rectangle_max_xz = {2.5, 2.0};
    GridDefinition wall;
    wall.name = "Wall";
    wall.type = GridType::kVertical;
    wall.surface = "WallX0";
    grids_ = new std::vector<Grid>();
    for (const GridDefinition& d : {desk, wall}) {
      StatusOr<Grid> g = LayOutGrid(*scene_, d);
      ASSERT_TRUE(g.ok()) << g.status();
      grids_->push_back(*g);
    }
    receivers_ = new std::vector<CalculationPoint>();
    for (const Grid& g : *grids_)
      receivers_->insert(receivers_->end(), g.points.begin(), g.points.end());

    RadiosityOptions options;
    options.refinement.bf_threshold_relative = 1e-3;
    StatusOr<RadiositySolution> solution = SolveRadiosity(*scene_, options, nullptr);
    ASSERT_TRUE(solution.ok()) << solution.status();
    solution_ = new RadiositySolution(*solution);
    const int panel = scene_->FindSurface("Panel"), wall_x0 = scene_->FindSurface("WallX0");
    const int spot = scene_->FindLight("Spot"), lamp = scene_->FindLight("Lamp");
    std::vector<VariableSpec> specs = {{VariableKind::kEmission, panel, 0.0, 3000.0},
                                       {VariableKind::kReflectance, wall_x0, 0.1, 0.9},
                                       {VariableKind::kFlux, spot, 0.0, 2000.0},
                                       {VariableKind::kDirection, spot},
                                       {VariableKind::kExponent, spot, 1.0, 50.0},
                                       {VariableKind::kFlux, lamp, 0.0, 1000.0}};
    StatusOr<DesignSpace> space = DesignSpace::Create(*scene_, specs);
    ASSERT_TRUE(space.ok()) << space.status();
    LightingModelOptions model_options;
    model_options.tolerance_relative = 1e-12;
    model_options.influence_tolerance_relative = 1e-12;
    StatusOr<std::unique_ptr<LightingModel>> model =
        LightingModel::Create(*solution, *space, model_options, *receivers_);
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::move(model).value().release();
  }
  static void TearDownTestSuite() {
    delete model_;
    delete solution_;
    delete receivers_;
    delete grids_;
    delete scene_;
  }

  static Eigen::VectorXd InteriorPoint() {
    Eigen::VectorXd x = model_->space().InitialPoint();
    x[0] = 0.6;
    x[1] = 0.7;
    x[2] = 0.3;
    x.segment<3>(3) = Vec3(-0.2, -1.0, 0.35).normalized();
    x[6] = 0.45;
    x[7] = 0.8;
    return x;
  }

  void Check(std::shared_ptr<const ObjectiveTerm> term) {
    for (const Eigen::VectorXd& x :
         {Eigen::VectorXd(model_->space().InitialPoint()), InteriorPoint()}) {
      TermFunction f(model_, term, 1.0);
      const GradientCheckResult check = CheckGradient(f, x.data(), model_->space());
      ASSERT_TRUE(check.evaluated) << term->name() << ": " << check.error;
      std::printf("%s\n%s", term->name().c_str(), check.Table().c_str());
      EXPECT_LT(check.max_relative_error, 1e-4) << term->name() << "\n" << check.Table();
      double gmax = 0.0;
      for (const GradientCheckEntry& e : check.entries) gmax = std::max(gmax, std::abs(e.numeric));
      EXPECT_GT(gmax, 0.0) << term->name() << " has no gradient to check";
    }
  }

  static GridGoalSpec Spec(int grid, GridQuantity quantity) {
    GridGoalSpec s;
    s.grid = (*grids_)[grid].name;
    s.first_receiver = grid == 0 ? 0 : static_cast<int>((*grids_)[0].points.size());
    s.points = static_cast<int>((*grids_)[grid].points.size());
    s.quantity = quantity;
    return s;
  }

  static Scene* scene_;
  static std::vector<Grid>* grids_;
  static std::vector<CalculationPoint>* receivers_;
  static RadiositySolution* solution_;
  static LightingModel* model_;
};
Scene* GridTermsTest::scene_ = nullptr;
std::vector<Grid>* GridTermsTest::grids_ = nullptr;
std::vector<CalculationPoint>* GridTermsTest::receivers_ = nullptr;
RadiositySolution* GridTermsTest::solution_ = nullptr;
LightingModel* GridTermsTest::model_ = nullptr;

TEST_F(GridTermsTest, ReceiversAtTheStartEqualCalculationPoints) {
  const Eigen::VectorXd x0 = model_->space().InitialPoint();
  StatusOr<const LightingState*> state = model_->Evaluate(x0.data(), false);
  ASSERT_TRUE(state.ok()) << state.status();
  StatusOr<std::vector<PointIlluminance>> points =
      ComputePointIlluminance(*solution_, *receivers_, CalculationPointOptions());
  ASSERT_TRUE(points.ok()) << points.status();
  ASSERT_EQ(model_->receiver_count(), static_cast<int>(points->size()));
  // Exactly: the same direct light, and the indirect map applied to the
  // model's own B. The model's B differs from the solution's by its
  // direct-light quadrature on the leaves (7 points per leaf), so the
  // totals agree only to that (measured: < 0.5 %).
  StatusOr<Eigen::SparseMatrix<double, Eigen::RowMajor>> map =
      ComputePointIndirectMap(*solution_, *receivers_, CalculationPointOptions());
  ASSERT_TRUE(map.ok()) << map.status();
  const Eigen::VectorXd indirect = *map * (*state)->radiosity_lm_per_m2;
  double worst = 0.0;
  for (size_t i = 0; i < points->size(); ++i) {
    const double direct = Luminance((*points)[i].direct_lux);
    const double e = (*points)[i].illuminance_lux();
    EXPECT_NEAR((*state)->receiver_illuminance_lux[i], direct + indirect[i], 1e-9 * e)
        << (*points)[i].name;
    worst = std::max(worst, std::abs((*state)->receiver_illuminance_lux[i] - e) / e);
  }
  std::printf("model vs calculation points: worst relative difference %.3g\n", worst);
  EXPECT_LT(worst, 5e-3);
}

TEST_F(GridTermsTest, GoalGradientsPassTheChecker) {
  for (GridQuantity q :
       {GridQuantity::kMean, GridQuantity::kMaintainedMean, GridQuantity::kUniformity}) {
    for (int grid : {0, 1}) {
      GridGoalSpec s = Spec(grid, q);
      // Violated at both check points.
      s.min = q == GridQuantity::kUniformity ? 0.99 : 5000.0;
      s.maintenance_factor = q == GridQuantity::kMaintainedMean ? 0.8 : 1.0;
      s.weight = 2.0;
      StatusOr<std::shared_ptr<GridGoalTerm>> term = GridGoalTerm::Create(s);
      ASSERT_TRUE(term.ok()) << term.status();
      Check(*term);
    }
  }
  GridGoalSpec upper = Spec(0, GridQuantity::kMean);
  upper.max = 1.0;
  Check(*GridGoalTerm::Create(upper));
}

// Grid goals read only the receivers: their gradient leaves the leaves'
// ∂B/∂x and ∂H/∂x out, equals the one beside a term that reads leaves, and
// a later request for the leaves' derivatives at the same point gets them.
TEST_F(GridTermsTest, GridGoalsAloneLeaveTheLeafDerivativesOut) {
  GridGoalSpec s = Spec(0, GridQuantity::kMean);
  s.min = 5000.0;
  StatusOr<std::shared_ptr<GridGoalTerm>> grid = GridGoalTerm::Create(s);
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_FALSE((*grid)->ReadsLeafLighting());
  Eigen::VectorXd x = InteriorPoint();
  x[0] = 0.55;  // A point no other test evaluated.
  const int dim = model_->space().size();
  TermFunction alone(model_, *grid, 1.0);
  double cost_alone = 0.0;
  Eigen::VectorXd gradient_alone(dim);
  ASSERT_TRUE(alone.Evaluate(x.data(), &cost_alone, gradient_alone.data()));
  const StatusOr<const LightingState*> receivers_only =
      model_->Evaluate(x.data(), /*with_gradient=*/true, /*leaf_gradient=*/false);
  ASSERT_TRUE(receivers_only.ok()) << receivers_only.status();
  EXPECT_TRUE((*receivers_only)->has_gradient);
  EXPECT_FALSE((*receivers_only)->has_leaf_gradient);
  EXPECT_EQ((*receivers_only)->d_radiosity.size(), 0);

  const StatusOr<const LightingState*> with_leaves =
      model_->Evaluate(x.data(), /*with_gradient=*/true, /*leaf_gradient=*/true);
  ASSERT_TRUE(with_leaves.ok()) << with_leaves.status();
  EXPECT_TRUE((*with_leaves)->has_leaf_gradient);
  EXPECT_EQ((*with_leaves)->d_radiosity.rows(), model_->leaf_count());
  EXPECT_EQ((*with_leaves)->d_illuminance.cols(), dim);
  // The same receivers' derivatives, computed with the leaves' (a new
  // solve, so equal to the solver's 1e-12 tolerance, not to the bit).
  double cost_again = 0.0;
  Eigen::VectorXd gradient_again(dim);
  ASSERT_TRUE(alone.Evaluate(x.data(), &cost_again, gradient_again.data()));
  EXPECT_NEAR(cost_again, cost_alone, 1e-9 * std::abs(cost_alone));
  EXPECT_LT((gradient_again - gradient_alone).norm(), 1e-9 * gradient_alone.norm());
}

TEST_F(GridTermsTest, PowerDensityValueAndGradient) {
  StatusOr<std::shared_ptr<PowerDensityTerm>> term = PowerDensityTerm::Create(*scene_, 12.0);
  ASSERT_TRUE(term.ok()) << term.status();
  Check(*term);
  const Eigen::VectorXd x = InteriorPoint();
  TermFunction f(model_, *term, 1.0);
  double value = 0.0;
  ASSERT_TRUE(f.Evaluate(x.data(), &value, nullptr));
  // Spot 0.3 × 2000 lm at 100 lm/W, lamp 0.8 × 1000 lm at 80 lm/W, over 12 m².
  EXPECT_NEAR(value, (600.0 / 100.0 + 800.0 / 80.0) / 12.0, 1e-12);
  EXPECT_NEAR((*term)->Of(*scene_), (800.0 / 100.0 + 600.0 / 80.0) / 12.0, 1e-12);
  Scene unrated = *scene_;
  unrated.lights[0].luminous_efficacy_lm_per_w.reset();
  StatusOr<std::shared_ptr<PowerDensityTerm>> bad = PowerDensityTerm::Create(unrated, 12.0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find(unrated.lights[0].name), std::string::npos);
}

TEST_F(GridTermsTest, SmoothUniformityBracketsTheTrueOne) {
  for (const Eigen::VectorXd& x :
       {Eigen::VectorXd(model_->space().InitialPoint()), InteriorPoint()}) {
    StatusOr<const LightingState*> state = model_->Evaluate(x.data(), false);
    ASSERT_TRUE(state.ok());
    const TermInput input{*model_, **state, x.data()};
    for (int grid : {0, 1}) {
      GridGoalSpec s = Spec(grid, GridQuantity::kUniformity);
      s.min = 0.6;
      const std::shared_ptr<GridGoalTerm> term = *GridGoalTerm::Create(s);
      const Eigen::VectorXd e =
          (*state)->receiver_illuminance_lux.segment(s.first_receiver, s.points);
      const double true_u0 = e.minCoeff() / e.mean();
      EXPECT_NEAR(term->TrueValue(input), true_u0, 1e-12);
      const double smooth = term->Achieved(input);
      EXPECT_LE(smooth, true_u0 + 1e-12);
      EXPECT_GE(smooth, true_u0 - std::log(s.points) / GridGoalTerm::kUniformitySharpness);
      std::printf("grid %s: %d points, true U0 %.4f, smooth %.4f\n", s.grid.c_str(), s.points,
                  true_u0, smooth);
      GridGoalSpec m = Spec(grid, GridQuantity::kMaintainedMean);
      m.min = 1.0;
      m.maintenance_factor = 0.8;
      EXPECT_NEAR((*GridGoalTerm::Create(m))->TrueValue(input), 0.8 * e.mean(), 1e-9 * e.mean());
    }
  }
}

TEST(GridGoalTerm, BadSpecsAreRejected) {
  GridGoalSpec s;
  s.grid = "G";
  s.points = 4;
  EXPECT_FALSE(GridGoalTerm::Create(s).ok()) << "no target";
  s.min = 0.7;
  s.quantity = GridQuantity::kUniformity;
  EXPECT_TRUE(GridGoalTerm::Create(s).ok());
  s.min = 1.5;
  EXPECT_FALSE(GridGoalTerm::Create(s).ok()) << "U0 above 1";
  s.min = 300;
  s.quantity = GridQuantity::kMaintainedMean;
  s.maintenance_factor = 1.2;
  EXPECT_FALSE(GridGoalTerm::Create(s).ok());
  s.maintenance_factor = 0.8;
  s.max = 200;
  EXPECT_FALSE(GridGoalTerm::Create(s).ok()) << "min > max";
  GridQuantity q;
  EXPECT_TRUE(ParseGridQuantity("maintained_mean", &q));
  EXPECT_EQ(q, GridQuantity::kMaintainedMean);
  EXPECT_FALSE(ParseGridQuantity("u0", &q));
}

}  // namespace
}  // namespace radiopt
