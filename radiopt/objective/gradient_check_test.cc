// The gradient checker on functions with known gradients, then every
// objective term through full re-solves of a room in which every kind of
// design variable is free (emission, reflectance, flux, direction,
// exponent): docs/design.md's "every objective term passes a numeric gradient
// check".
#include "radiopt/objective/gradient_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "radiopt/objective/internal/test_room.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/objective/terms.h"

namespace radiopt {
namespace {

// The shared test room; the spot is rated 90 lm/W.
Scene RoomWithSpotEfficacy() { return testing_internal::SmallTestRoom(90.0); }

// f(x) = Σ_j c_j x_j² over scalars + a · d over a direction, with an
// optionally wrong gradient; no lighting involved.
class Analytic : public ceres::FirstOrderFunction {
 public:
  Analytic(const DesignSpace& space, double gradient_factor, bool radial_garbage)
      : space_(space), factor_(gradient_factor), radial_(radial_garbage) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    *cost = 0.0;
    const Vec3 a(0.3, -1.2, 0.7);
    for (int v = 0; v < static_cast<int>(space_.variables().size()); ++v) {
      const int j = space_.offset(v);
      if (space_.variables()[v].kind == VariableKind::kDirection) {
        const Vec3 d = space_.Direction(x, v);
        *cost += a.dot(d);
        if (gradient != nullptr) {
          // The radial component is arbitrary on the sphere.
          const Vec3 g = factor_ * a + (radial_ ? 17.0 : 0.0) * d;
          for (int k = 0; k < 3; ++k) gradient[j + k] = g[k];
        }
      } else {
        if (!(x[j] >= 0.0 && x[j] <= 1.0)) return false;  // Bounds are real.
        const double c = 1.0 + v;
        *cost += c * x[j] * x[j];
        if (gradient != nullptr) gradient[j] = factor_ * 2.0 * c * x[j];
      }
    }
    return true;
  }
  int NumParameters() const override { return space_.size(); }

 private:
  const DesignSpace& space_;
  double factor_;
  bool radial_;
};

TEST(GradientCheck, AcceptsCorrectAndCatchesWrongGradients) {
  const Scene scene = RoomWithSpotEfficacy();
  StatusOr<DesignSpace> space =
      DesignSpace::Create(scene, testing_internal::EveryKindOfVariable(scene));
  ASSERT_TRUE(space.ok()) << space.status();
  Eigen::VectorXd x = space->InitialPoint();
  x[0] = 0.0;  // At a bound: one-sided difference, never below 0.
  x[1] = 1.0;  // At the other bound.
  x[6] = 0.5;
  {
    const Analytic f(*space, 1.0, /*radial_garbage=*/true);
    const GradientCheckResult check = CheckGradient(f, x.data(), *space);
    ASSERT_TRUE(check.evaluated) << check.error;
    ASSERT_EQ(check.entries.size(), 6u) << "4 scalars + 2 tangents";
    // Round-off ε|f|/h ≈ 1e-10 on the exact-0 entry, judged against
    // 1e-4 × max|g| = 5e-4: about 1e-7.
    EXPECT_LT(check.max_relative_error, 1e-6) << check.Table();
    EXPECT_TRUE(check.entries[0].one_sided);
    EXPECT_TRUE(check.entries[1].one_sided);
    EXPECT_FALSE(check.entries[2].one_sided);
    EXPECT_EQ(check.entries[3].tangent, 0);
    EXPECT_EQ(check.entries[4].tangent, 1);
    EXPECT_NE(check.Table().find("tangent 2"), std::string::npos) << check.Table();
  }
  {
    const Analytic wrong(*space, 1.001, false);
    const GradientCheckResult check = CheckGradient(wrong, x.data(), *space);
    ASSERT_TRUE(check.evaluated) << check.error;
    EXPECT_NEAR(check.max_relative_error, 1e-3, 1e-5) << check.Table();
  }
}

// Every term, through full re-solves at each perturbed point.
class TermGradientTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(RoomWithSpotEfficacy());
    model_ = testing_internal::MakeTightTestModel(*scene_,
                                                  testing_internal::EveryKindOfVariable(*scene_))
                 .release();
  }
  static void TearDownTestSuite() {
    delete model_;
    delete scene_;
  }

  // Checks `term` at the initial point and at an interior point, printing
  // the per-entry table (the numbers the report quotes).
  void Check(std::shared_ptr<const ObjectiveTerm> term, double tolerance = 1e-4) {
    const DesignSpace& space = model_->space();
    Eigen::VectorXd x0 = space.InitialPoint();
    Eigen::VectorXd x1 = x0;
    x1[0] = 0.6;  // Panel exitance 1800 lm/m².
    x1[1] = 0.7;  // WallX0 reflectance 0.645.
    x1[2] = 0.3;  // 600 lm.
    x1.segment<3>(3) = Vec3(-0.2, -1.0, 0.35).normalized();
    x1[6] = 0.45;  // Exponent 23.
    for (const Eigen::VectorXd& x : {x0, x1}) {
      TermFunction f(model_, term, 1.0);
      const GradientCheckResult check = CheckGradient(f, x.data(), space);
      ASSERT_TRUE(check.evaluated) << term->name() << ": " << check.error;
      std::printf("%s\n%s", term->name().c_str(), check.Table().c_str());
      EXPECT_LT(check.max_relative_error, tolerance) << term->name() << "\n" << check.Table();
      double gmax = 0.0;
      for (const GradientCheckEntry& e : check.entries) gmax = std::max(gmax, std::abs(e.numeric));
      EXPECT_GT(gmax, 0.0) << term->name() << " has no gradient to check";
    }
  }

  static Scene* scene_;
  static LightingModel* model_;
};
Scene* TermGradientTest::scene_ = nullptr;
LightingModel* TermGradientTest::model_ = nullptr;

TEST_F(TermGradientTest, Energy) { Check(std::make_shared<EnergyTerm>()); }

TEST_F(TermGradientTest, Barrier) { Check(std::make_shared<BarrierTerm>()); }

TEST_F(TermGradientTest, BrightnessVaryingAndFrozenAdaptation) {
  PatternTermOptions options;  // Varying.
  Check(std::make_shared<BrightnessTerm>(options));
  // Frozen at the initial design's adaptation.
  const Eigen::VectorXd x0 = model_->space().InitialPoint();
  StatusOr<const LightingState*> initial = model_->Evaluate(x0.data(), false);
  ASSERT_TRUE(initial.ok()) << initial.status();
  StatusOr<AdaptationState> adaptation =
      ComputeAdaptation((*initial)->radiosity_lm_per_m2, model_->leaf_area_m2());
  ASSERT_TRUE(adaptation.ok()) << adaptation.status();
  options.frozen_adaptation = *adaptation;
  Check(std::make_shared<BrightnessTerm>(options));
}

// The paper's fixed-adaptation derivative is not the gradient of the value
// computed (which adapts): measured, not hidden.
TEST_F(TermGradientTest, FixedAtCurrentAdaptationIsOnlyAnApproximation) {
  PatternTermOptions options;
  options.brightness.adaptation_varies = false;
  TermFunction f(model_, std::make_shared<BrightnessTerm>(options), 1.0);
  const Eigen::VectorXd x = model_->space().InitialPoint();
  const GradientCheckResult check = CheckGradient(f, x.data(), model_->space());
  ASSERT_TRUE(check.evaluated) << check.error;
  std::printf("brightness, adaptation fixed at current (approximate)\n%s", check.Table().c_str());
  EXPECT_GT(check.max_relative_error, 1e-2) << check.Table();
}

TEST_F(TermGradientTest, NonUniform) {
  Check(std::make_shared<NonUniformTerm>(ClassifySurfaces(*scene_)));
}

TEST_F(TermGradientTest, Peripheral) {
  Check(std::make_shared<PeripheralTerm>(ClassifySurfaces(*scene_)));
}

TEST_F(TermGradientTest, Impressions) {
  for (const char* name : {"clear", "pleasant", "private"}) {
    Check(
        std::make_shared<ImpressionTerm>(name, DefaultImpression(name), ClassifySurfaces(*scene_)));
  }
}

TEST_F(TermGradientTest, ConstraintsOfEveryAggregateAndQuantity) {
  const int desk = scene_->FindSurface("Desk");
  const int wall = scene_->FindSurface("WallX0");
  struct Case {
    ConstraintQuantity quantity;
    ConstraintAggregate aggregate;
    std::optional<double> equal, min, max;
    PenaltyKind penalty;
  };
  // Targets chosen to be violated at both check points.
  const Case cases[] = {
      {ConstraintQuantity::kIlluminance, ConstraintAggregate::kMean, std::nullopt, 2000.0,
       std::nullopt, PenaltyKind::kQuadratic},
      {ConstraintQuantity::kIlluminance, ConstraintAggregate::kEach, 500.0, std::nullopt,
       std::nullopt, PenaltyKind::kQuartic},
      {ConstraintQuantity::kIlluminance, ConstraintAggregate::kMin, std::nullopt, 3000.0,
       std::nullopt, PenaltyKind::kQuadratic},
      {ConstraintQuantity::kRadiosity, ConstraintAggregate::kMax, std::nullopt, 0.5, 1.0,
       PenaltyKind::kQuadratic},
      {ConstraintQuantity::kRadiosity, ConstraintAggregate::kMean, 40.0, std::nullopt, std::nullopt,
       PenaltyKind::kQuartic},
  };
  for (const Case& c : cases) {
    ConstraintSpec spec;
    spec.surfaces = {desk, wall};
    spec.quantity = c.quantity;
    spec.aggregate = c.aggregate;
    spec.equal = c.equal;
    spec.min = c.min;
    spec.max = c.max;
    spec.penalty = c.penalty;
    spec.weight = 2.0;
    StatusOr<std::shared_ptr<ConstraintTerm>> term = ConstraintTerm::Create(*scene_, spec);
    ASSERT_TRUE(term.ok()) << term.status();
    Check(*term);
  }
}

TEST_F(TermGradientTest, WeightedSumOfEverything) {
  const std::vector<SurfaceClass> classes = ClassifySurfaces(*scene_);
  ConstraintSpec desk;
  desk.surfaces = {scene_->FindSurface("Desk")};
  desk.min = 2000.0;
  StatusOr<std::shared_ptr<ConstraintTerm>> goal = ConstraintTerm::Create(*scene_, desk);
  ASSERT_TRUE(goal.ok()) << goal.status();
  SumFunction f(
      model_,
      {{std::make_shared<EnergyTerm>(), 1e-4},
       {*goal, 1.0},
       {std::make_shared<ImpressionTerm>("private", DefaultImpression("private"), classes), 0.5},
       {std::make_shared<BrightnessTerm>(), 0.0},
       {std::make_shared<BarrierTerm>(), 1e-4}});
  const Eigen::VectorXd x = model_->space().InitialPoint();
  const GradientCheckResult check = CheckGradient(f, x.data(), model_->space());
  ASSERT_TRUE(check.evaluated) << check.error;
  std::printf("sum\n%s", check.Table().c_str());
  EXPECT_LT(check.max_relative_error, 1e-4) << check.Table();
}

}  // namespace
}  // namespace radiopt
