// Objective terms: per-leaf math against hand-computed values, terms on
// hand-made lighting states, constraint reporting, barrier bounds, and the
// TermFunction/SumFunction plumbing. Gradients through full re-solves are
// in gradient_check_test.cc.
#include "radiopt/objective/terms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "radiopt/objective/internal/test_room.h"
#include "radiopt/objective/objective_terms.h"

namespace radiopt {
namespace {

Scene SmallRoom(std::optional<double> spot_efficacy_lm_per_w = std::nullopt) {
  return testing_internal::SmallTestRoom(spot_efficacy_lm_per_w);
}

std::unique_ptr<LightingModel> MakeCoarseModel(const Scene& scene,
                                               std::vector<VariableSpec> specs) {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-3;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, nullptr);
  EXPECT_TRUE(solution.ok()) << solution.status();
  StatusOr<DesignSpace> space = DesignSpace::Create(scene, std::move(specs));
  EXPECT_TRUE(space.ok()) << space.status();
  StatusOr<std::unique_ptr<LightingModel>> model = LightingModel::Create(
      std::move(solution).value(), std::move(space).value(), LightingModelOptions());
  EXPECT_TRUE(model.ok()) << model.status();
  return std::move(model).value();
}

// A hand-made state: radiosity and illuminance per leaf from functions of
// the leaf's surface name.
LightingState MakeState(const LightingModel& model,
                        const std::function<double(const std::string&, int)>& radiosity,
                        const std::function<double(const std::string&, int)>& illuminance) {
  LightingState state;
  const int n = model.leaf_count();
  state.radiosity_lm_per_m2.resize(n);
  state.illuminance_lux.resize(n);
  for (int i = 0; i < n; ++i) {
    const std::string& name = model.space().scene().surfaces[model.leaf_surface()[i]].name;
    state.radiosity_lm_per_m2[i] = radiosity(name, i);
    state.illuminance_lux[i] = illuminance(name, i);
  }
  return state;
}

TermGradient ZeroPartials(const LightingModel& model) {
  TermGradient g;
  g.d_radiosity = Eigen::VectorXd::Zero(model.leaf_count());
  g.d_illuminance = Eigen::VectorXd::Zero(model.leaf_count());
  g.d_x = Eigen::VectorXd::Zero(model.space().size());
  return g;
}

// ---------------------------------------------------------------------------
// Surface classes.

TEST(ClassifySurfaces, ByAreaWeightedNormal) {
  SceneBuilder b;
  const int m = b.AddMaterial("m", Rgb::Constant(0.5));
  b.AddQuad("Up", m, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  b.AddQuad("Down", m, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));
  b.AddQuad("Vertical", m, Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));
  // Normal (sin 60°, cos 60°, 0): n_y = 0.5, neither wall nor horizontal.
  b.AddQuad("Slope60", m, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0.5, -std::sqrt(0.75), 0));
  // Normal (sin 30°, cos 30°, 0): n_y = 0.866, horizontal.
  b.AddQuad("Slope30", m, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(std::sqrt(0.75), -0.5, 0));
  // n_y = 0.25: a wall leaning a little.
  b.AddQuad("Lean", m, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0.25, -std::sqrt(1 - 0.0625), 0));
  // A vertical triangle pair with one big upward triangle: area-weighted.
  b.AddSurface("Mixed", m,
               {Triangle{Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(4, 0, 0)},    // up, area 8
                Triangle{Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}});  // +x, area 0.5
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const std::vector<SurfaceClass> c = ClassifySurfaces(*scene);
  ASSERT_EQ(c.size(), 7u);
  EXPECT_EQ(c[0], SurfaceClass::kHorizontal);
  EXPECT_EQ(c[1], SurfaceClass::kOther) << "a ceiling is not horizontal";
  EXPECT_EQ(c[2], SurfaceClass::kWall);
  EXPECT_EQ(c[3], SurfaceClass::kOther);
  EXPECT_EQ(c[4], SurfaceClass::kHorizontal);
  EXPECT_EQ(c[5], SurfaceClass::kWall);
  EXPECT_EQ(c[6], SurfaceClass::kHorizontal) << "n_y = 8/sqrt(64.25) = 0.998";
  SurfaceClass parsed;
  EXPECT_TRUE(ParseSurfaceClass("wall", &parsed));
  EXPECT_EQ(parsed, SurfaceClass::kWall);
  EXPECT_FALSE(ParseSurfaceClass("Wall", &parsed));
}

// ---------------------------------------------------------------------------
// Per-leaf math.

TEST(MaskedAreaMean, HandComputedValueAndDerivative) {
  const Eigen::VectorXd v = (Eigen::VectorXd(4) << 1, 2, 4, 100).finished();
  const Eigen::VectorXd a = (Eigen::VectorXd(4) << 1, 3, 4, 5).finished();
  const std::vector<bool> mask = {true, true, true, false};
  Eigen::VectorXd d = Eigen::VectorXd::Constant(4, 1.0);  // Added to.
  const double m = MaskedAreaMean(v, a, mask, 2.0, &d);
  EXPECT_NEAR(m, (1 + 6 + 16) / 8.0, 1e-15);
  EXPECT_NEAR(d[0], 1 + 2.0 / 8, 1e-15);
  EXPECT_NEAR(d[1], 1 + 6.0 / 8, 1e-15);
  EXPECT_NEAR(d[2], 1 + 8.0 / 8, 1e-15);
  EXPECT_EQ(d[3], 1.0);
  EXPECT_EQ(MaskedAreaMean(v, a, {false, false, false, false}, 1.0, &d), 0.0);
}

// Walls 0, 1, 2 in a chain plus a non-wall leaf 3 next to 1 and an
// isolated wall leaf 4:
//   Pbar_0 = P_1 = 2 (d = 1);  Pbar_1 = (1·1 + 1·4)/2 = 2.5 (d = 0.5);
//   Pbar_2 = 2 (d = −2);  leaf 4 has no neighbour (d = 0);
//   S = 1·1 + 2·0.25 + 1·4 = 5.5,  W = 1 + 2 + 1 + 3 = 7.
TEST(NonUniformity, HandComputedExample) {
  const Eigen::VectorXd p = (Eigen::VectorXd(5) << 1, 2, 4, 10, 7).finished();
  const Eigen::VectorXd a = (Eigen::VectorXd(5) << 1, 2, 1, 5, 3).finished();
  const std::vector<bool> wall = {true, true, true, false, true};
  const std::vector<std::vector<int>> nb = {{1}, {0, 2, 3}, {1}, {1}, {}};
  const double eps = 1e-3;
  EXPECT_NEAR(NonUniformity(p, a, wall, nb, eps, 1.0, nullptr), -std::sqrt(5.5 / 7 + eps * eps),
              1e-14);
  // Central differences of the free function.
  Eigen::VectorXd d = Eigen::VectorXd::Zero(5);
  NonUniformity(p, a, wall, nb, eps, 3.0, &d);
  for (int k = 0; k < 5; ++k) {
    const double h = 1e-6;
    Eigen::VectorXd pp = p, pm = p;
    pp[k] += h;
    pm[k] -= h;
    const double fd = 3.0 *
                      (NonUniformity(pp, a, wall, nb, eps, 1.0, nullptr) -
                       NonUniformity(pm, a, wall, nb, eps, 1.0, nullptr)) /
                      (2 * h);
    EXPECT_NEAR(d[k], fd, 1e-8) << "leaf " << k;
  }
  EXPECT_EQ(d[3], 0.0) << "a non-wall leaf does not count";
  EXPECT_EQ(d[4], 0.0) << "an isolated wall leaf has Pbar = P";
}

TEST(NonUniformity, UniformWallsGiveMinusEpsilonAndZeroGradient) {
  const Eigen::VectorXd p = Eigen::VectorXd::Constant(3, 0.37);
  const Eigen::VectorXd a = (Eigen::VectorXd(3) << 1, 2, 3).finished();
  const std::vector<std::vector<int>> nb = {{1}, {0, 2}, {1}};
  Eigen::VectorXd d = Eigen::VectorXd::Zero(3);
  EXPECT_NEAR(NonUniformity(p, a, {true, true, true}, nb, 1e-3, 1.0, &d), -1e-3, 1e-15);
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(NonUniformity(p, a, {false, false, false}, nb, 1e-3, 1.0, &d), -1e-3);
}

TEST(SmoothExtreme, BoundsExactnessAndMeshIndependence) {
  const Eigen::VectorXd v = (Eigen::VectorXd(3) << 100, 300, 500).finished();
  const Eigen::VectorXd a = (Eigen::VectorXd(3) << 2, 1, 1).finished();
  const double mean = (200 + 300 + 500) / 4.0;
  const double k = 30.0 / 500.0;
  const double smax = SmoothExtreme(v, a, 1.0, k, 1.0, nullptr);
  // Between the mean and the max, within ln(1/w_max)/k of the max.
  EXPECT_LE(smax, 500.0);
  EXPECT_GE(smax, 500.0 - std::log(4.0) / k);
  EXPECT_GT(smax, mean);
  // Direct sum (no overflow at these values): (1/k) ln Σ w e^{k v}.
  const double direct =
      std::log(0.5 * std::exp(k * 100) + 0.25 * std::exp(k * 300) + 0.25 * std::exp(k * 500)) / k;
  EXPECT_NEAR(smax, direct, 1e-10);
  const double smin = SmoothExtreme(v, a, -1.0, k, 1.0, nullptr);
  EXPECT_GE(smin, 100.0);
  EXPECT_LE(smin, 100.0 + std::log(2.0) / k);
  // Equal values: exact.
  EXPECT_NEAR(SmoothExtreme(Eigen::VectorXd::Constant(3, 42.0), a, 1.0, k, 1.0, nullptr), 42.0,
              1e-12);
  // Splitting the max leaf in two halves changes nothing.
  const Eigen::VectorXd v4 = (Eigen::VectorXd(4) << 100, 300, 500, 500).finished();
  const Eigen::VectorXd a4 = (Eigen::VectorXd(4) << 2, 1, 0.5, 0.5).finished();
  EXPECT_NEAR(SmoothExtreme(v4, a4, 1.0, k, 1.0, nullptr), smax, 1e-10);
  // Huge sharpness does not overflow.
  EXPECT_NEAR(SmoothExtreme(v, a, 1.0, 1e3, 1.0, nullptr), 500.0 - std::log(4.0) / 1e3, 1e-9);
  // Derivative: softmax weights, against central differences.
  Eigen::VectorXd d = Eigen::VectorXd::Zero(3);
  SmoothExtreme(v, a, -1.0, k, 2.0, &d);
  for (int i = 0; i < 3; ++i) {
    const double h = 1e-4;
    Eigen::VectorXd vp = v, vm = v;
    vp[i] += h;
    vm[i] -= h;
    const double fd = 2.0 *
                      (SmoothExtreme(vp, a, -1.0, k, 1.0, nullptr) -
                       SmoothExtreme(vm, a, -1.0, k, 1.0, nullptr)) /
                      (2 * h);
    EXPECT_NEAR(d[i], fd, 1e-8) << "leaf " << i;
  }
  EXPECT_NEAR(d.sum(), 2.0, 1e-12) << "softmax weights sum to 1";
}

// ---------------------------------------------------------------------------
// Terms on hand-made states.

TEST(EnergyTerm, CountsLumensWattsAndEmitters) {
  // Panel: E = π 300 lm/m² over 0.36 m² = 339.29 lm.
  const double panel_lm = kPi * 300.0 * 0.36;
  {
    const Scene scene = SmallRoom();
    std::unique_ptr<LightingModel> model = MakeCoarseModel(
        scene, {{VariableKind::kReflectance, scene.FindSurface("Floor"), 0.1, 0.9}});
    const Eigen::VectorXd x = model->space().InitialPoint();
    const LightingState empty;
    double f = 0.0;
    TermGradient g = ZeroPartials(*model);
    ASSERT_TRUE(EnergyTerm().Evaluate({*model, empty, x.data()}, &f, &g));
    EXPECT_NEAR(f, 800.0 + panel_lm, 1e-9);
    EXPECT_EQ(g.d_x[0], 0.0) << "a reflectance costs no energy";
  }
  {
    // 100 lm/W: the spot counts 8 W; with its flux free in [0, 2000] lm at
    // u = 0.25 it is 5 W, and ∂f/∂u = 2000/100 W. The panel's exitance free
    // in [0, 3000] at u = 0.5: 1500 × 0.36 lm, ∂f/∂u = 3000 × 0.36.
    const Scene scene = SmallRoom(100.0);
    std::unique_ptr<LightingModel> model = MakeCoarseModel(
        scene, {{VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0},
                {VariableKind::kEmission, scene.FindSurface("Panel"), 0.0, 3000.0}});
    const LightingState empty;
    double f = 0.0;
    Eigen::VectorXd x = model->space().InitialPoint();
    ASSERT_TRUE(EnergyTerm().Evaluate({*model, empty, x.data()}, &f, nullptr));
    EXPECT_NEAR(f, 8.0 + panel_lm, 1e-9);
    x << 0.25, 0.5;
    TermGradient g = ZeroPartials(*model);
    ASSERT_TRUE(EnergyTerm().Evaluate({*model, empty, x.data()}, &f, &g));
    EXPECT_NEAR(f, 5.0 + 1500.0 * 0.36, 1e-9);
    EXPECT_NEAR(g.d_x[0], 20.0, 1e-12);
    EXPECT_NEAR(g.d_x[1], 1080.0, 1e-9);
    EXPECT_EQ(g.d_radiosity.norm() + g.d_illuminance.norm(), 0.0);
  }
}

TEST(BrightnessTerm, EvenlyLitRoomIsPoint37Brils) {
  // brightness.h: any evenly lit room maps to 10^-0.432 brils.
  const Scene scene = SmallRoom();
  std::unique_ptr<LightingModel> model =
      MakeCoarseModel(scene, {{VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}});
  const Eigen::VectorXd x = model->space().InitialPoint();
  for (double b : {1.0, 100.0, 1e4}) {
    const LightingState state = MakeState(
        *model, [b](const std::string&, int) { return b; },
        [](const std::string&, int) { return 0.0; });
    double f = 0.0;
    ASSERT_TRUE(BrightnessTerm().Evaluate({*model, state, x.data()}, &f, nullptr));
    EXPECT_NEAR(f, -std::pow(10.0, -0.432), 1e-12) << "B = " << b;
    // Uniform walls, same brightness everywhere: non-uniformity −ε,
    // peripheral 0.
    const std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
    ASSERT_TRUE(NonUniformTerm(classes).Evaluate({*model, state, x.data()}, &f, nullptr));
    EXPECT_NEAR(f, -1e-3, 1e-12);
    ASSERT_TRUE(PeripheralTerm(classes).Evaluate({*model, state, x.data()}, &f, nullptr));
    EXPECT_NEAR(f, 0.0, 1e-12);
  }
}

// ∂f/∂B of each perceptual term against central differences of the term on
// a non-uniform hand-made state, in the three adaptation modes. The
// paper's fixed-adaptation derivative is checked against differences taken
// with the adaptation frozen where it is (what that derivative means).
TEST(PatternTerms, RadiosityPartialsMatchCentralDifferences) {
  const Scene scene = SmallRoom();
  std::unique_ptr<LightingModel> model =
      MakeCoarseModel(scene, {{VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}});
  const Eigen::VectorXd x = model->space().InitialPoint();
  const std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
  LightingState state = MakeState(
      *model,
      [&](const std::string& name, int i) {
        const Vec3 c = model->leaf_normal()[i];  // Vary by leaf and surface.
        return 50.0 + 30.0 * std::sin(1.7 * i) + 20.0 * c.y() + (name == "Desk" ? 200.0 : 0.0);
      },
      [](const std::string&, int) { return 0.0; });
  StatusOr<AdaptationState> current =
      ComputeAdaptation(state.radiosity_lm_per_m2, model->leaf_area_m2());
  ASSERT_TRUE(current.ok()) << current.status();
  std::printf("%d leaves\n", model->leaf_count());
  enum Mode { kVarying, kFrozen, kFixedAtCurrent };
  for (Mode mode : {kVarying, kFrozen, kFixedAtCurrent}) {
    PatternTermOptions options;  // Varying by default.
    if (mode == kFrozen) {
      options.frozen_adaptation = AdaptationFromLog10WhiteLuminance(-1.5);
    }
    if (mode == kFixedAtCurrent) options.brightness.adaptation_varies = false;
    // The differences of the fixed-at-current mode hold a where it is.
    PatternTermOptions fd_options = options;
    if (mode == kFixedAtCurrent) fd_options.frozen_adaptation = *current;
    auto make = [&](const PatternTermOptions& o) -> std::vector<std::shared_ptr<ObjectiveTerm>> {
      return {
          std::make_shared<BrightnessTerm>(o), std::make_shared<NonUniformTerm>(classes, o),
          std::make_shared<PeripheralTerm>(classes, o),
          std::make_shared<ImpressionTerm>("clear", DefaultImpression("clear"), classes, o),
          std::make_shared<ImpressionTerm>("private", DefaultImpression("private"), classes, o)};
    };
    const std::vector<std::shared_ptr<ObjectiveTerm>> terms = make(options);
    const std::vector<std::shared_ptr<ObjectiveTerm>> fd_terms = make(fd_options);
    for (size_t t = 0; t < terms.size(); ++t) {
      TermGradient g = ZeroPartials(*model);
      double f = 0.0;
      ASSERT_TRUE(terms[t]->Evaluate({*model, state, x.data()}, &f, &g)) << terms[t]->name();
      double worst = 0.0;
      const double scale = g.d_radiosity.cwiseAbs().maxCoeff();
      ASSERT_GT(scale, 0.0) << terms[t]->name();
      // About 60 leaves spread over the room; a step of 1e-4 B keeps the
      // round-off of the room-wide sums (15k leaves) below the truncation
      // error.
      const int stride = std::max(1, model->leaf_count() / 60);
      for (int i = 0; i < model->leaf_count(); i += stride) {
        const double b = state.radiosity_lm_per_m2[i];
        const double h = 1e-4 * b;
        double fp = 0.0, fm = 0.0;
        state.radiosity_lm_per_m2[i] = b + h;
        ASSERT_TRUE(fd_terms[t]->Evaluate({*model, state, x.data()}, &fp, nullptr));
        state.radiosity_lm_per_m2[i] = b - h;
        ASSERT_TRUE(fd_terms[t]->Evaluate({*model, state, x.data()}, &fm, nullptr));
        state.radiosity_lm_per_m2[i] = b;
        worst = std::max(worst, std::abs((fp - fm) / (2 * h) - g.d_radiosity[i]) / scale);
      }
      EXPECT_LT(worst, 1e-6) << terms[t]->name() << " mode " << mode;
      EXPECT_EQ(g.d_illuminance.norm(), 0.0) << terms[t]->name();
    }
  }
}

TEST(ImpressionTerm, IsTheStatedCombinationOfThePatternTerms) {
  EXPECT_TRUE(IsImpressionName("pleasant"));
  EXPECT_FALSE(IsImpressionName("cosy"));
  const ImpressionCoefficients clear = DefaultImpression("clear");
  EXPECT_EQ(clear.brightness, 1.0);
  EXPECT_EQ(clear.non_uniform, 1.0);
  EXPECT_EQ(clear.peripheral, 0.2);
  const ImpressionCoefficients pleasant = DefaultImpression("pleasant");
  EXPECT_EQ(pleasant.brightness, 0.0);
  EXPECT_EQ(pleasant.non_uniform, -1.0);
  EXPECT_EQ(pleasant.peripheral, 1.0);
  const ImpressionCoefficients priv = DefaultImpression("private");
  EXPECT_EQ(priv.brightness, -1.0);
  EXPECT_EQ(priv.non_uniform, -1.0);
  EXPECT_EQ(priv.peripheral, 1.0);
  EXPECT_EQ(DefaultImpression("cosy").brightness, 0.0);

  const Scene scene = SmallRoom();
  std::unique_ptr<LightingModel> model =
      MakeCoarseModel(scene, {{VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0}});
  const Eigen::VectorXd x = model->space().InitialPoint();
  const LightingState& state = **model->Evaluate(x.data(), false);
  const TermInput input{*model, state, x.data()};
  const std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
  double fb = 0, fn = 0, fp = 0;
  ASSERT_TRUE(BrightnessTerm().Evaluate(input, &fb, nullptr));
  ASSERT_TRUE(NonUniformTerm(classes).Evaluate(input, &fn, nullptr));
  ASSERT_TRUE(PeripheralTerm(classes).Evaluate(input, &fp, nullptr));
  const ImpressionCoefficients c{0.7, -1.3, 2.1};
  double fi = 0.0;
  ASSERT_TRUE(ImpressionTerm("custom", c, classes).Evaluate(input, &fi, nullptr));
  EXPECT_NEAR(fi, 0.7 * fb + 1.3 * fn + 2.1 * fp, 1e-12);
  EXPECT_LT(fb, 0.0);
  EXPECT_LT(fn, -1e-3) << "a spot-lit room has non-uniform walls";
  EXPECT_EQ(ImpressionTerm("custom", c, classes).name(), "impression custom");
}

// ---------------------------------------------------------------------------
// Design goals.

class ConstraintTermTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = SmallRoom();
    model_ =
        MakeCoarseModel(scene_, {{VariableKind::kFlux, scene_.FindLight("Spot"), 0.0, 2000.0}});
    x_ = model_->space().InitialPoint();
    desk_ = scene_.FindSurface("Desk");
    floor_ = scene_.FindSurface("Floor");
    // Desk leaves alternate 300 / 600 lux by leaf order; the floor is 100
    // lux; radiosity = 0.4 × illuminance on the desk.
    state_ = MakeState(
        *model_,
        [](const std::string& name, int i) {
          return name == "Desk" ? (i % 2 ? 240.0 : 120.0) : 10.0;
        },
        [](const std::string& name, int i) {
          return name == "Desk" ? (i % 2 ? 600.0 : 300.0) : 100.0;
        });
    double a300 = 0.0, a600 = 0.0;
    for (int i = 0; i < model_->leaf_count(); ++i) {
      if (model_->leaf_surface()[i] != desk_) continue;
      (i % 2 ? a600 : a300) += model_->leaf_area_m2()[i];
    }
    share300_ = a300 / (a300 + a600);
    desk_mean_ = (300.0 * a300 + 600.0 * a600) / (a300 + a600);
  }
  std::shared_ptr<ConstraintTerm> Make(ConstraintSpec spec) {
    StatusOr<std::shared_ptr<ConstraintTerm>> term = ConstraintTerm::Create(scene_, spec);
    EXPECT_TRUE(term.ok()) << term.status();
    return *term;
  }
  double Value(const ConstraintTerm& term) {
    double f = -1.0;
    EXPECT_TRUE(term.Evaluate({*model_, state_, x_.data()}, &f, nullptr)) << term.name();
    return f;
  }
  TermInput Input() const { return {*model_, state_, x_.data()}; }

  Scene scene_;
  std::unique_ptr<LightingModel> model_;
  Eigen::VectorXd x_;
  LightingState state_;
  int desk_ = -1, floor_ = -1;
  double share300_ = 0.0, desk_mean_ = 0.0;
};

TEST_F(ConstraintTermTest, MeanGoalsAgainstHandComputation) {
  ASSERT_GT(share300_, 0.05);
  ASSERT_LT(share300_, 0.95);
  ConstraintSpec spec;
  spec.surfaces = {desk_};
  spec.min = 500.0;
  spec.weight = 3.0;
  std::shared_ptr<ConstraintTerm> term = Make(spec);
  EXPECT_EQ(term->name(), "constraint Desk illuminance mean >= 500");
  const double r = std::max(0.0, (500.0 - desk_mean_) / 500.0);
  EXPECT_NEAR(term->Achieved(Input()), desk_mean_, 1e-9);
  EXPECT_NEAR(term->Violation(Input()), r, 1e-12);
  EXPECT_NEAR(Value(*term), 3.0 * r * r, 1e-12);

  spec.min.reset();
  spec.equal = 400.0;
  spec.penalty = PenaltyKind::kQuartic;
  term = Make(spec);
  const double re = (desk_mean_ - 400.0) / 400.0;
  EXPECT_NEAR(term->Violation(Input()), std::abs(re), 1e-12);
  EXPECT_NEAR(Value(*term), 3.0 * std::pow(re, 4), 1e-12);

  // Desk + floor, radiosity, range [50, 80] lm/m²; and a met goal.
  spec = ConstraintSpec();
  spec.surfaces = {desk_, floor_};
  spec.quantity = ConstraintQuantity::kRadiosity;
  spec.min = 50.0;
  spec.max = 80.0;
  term = Make(spec);
  EXPECT_EQ(term->name(), "constraint Desk+Floor radiosity mean in [50, 80]");
  double area = 0.0, sum = 0.0;
  for (int i = 0; i < model_->leaf_count(); ++i) {
    const int s = model_->leaf_surface()[i];
    if (s != desk_ && s != floor_) continue;
    area += model_->leaf_area_m2()[i];
    sum += model_->leaf_area_m2()[i] * state_.radiosity_lm_per_m2[i];
  }
  // Floor 12 m² at 10, desk 1 m² at 120..240: mean about 25 < 50.
  EXPECT_NEAR(term->Achieved(Input()), sum / area, 1e-9);
  const double r_lo = (50.0 - sum / area) / 50.0;
  ASSERT_GT(r_lo, 0.0);
  EXPECT_NEAR(term->Violation(Input()), r_lo, 1e-12);
  EXPECT_NEAR(Value(*term), r_lo * r_lo, 1e-12);
  spec.min = 0.0;
  term = Make(spec);
  EXPECT_EQ(Value(*term), 0.0);
  EXPECT_EQ(term->Violation(Input()), 0.0);

  // A target of 0 normalises by 1: "<= 0 lux" on the floor at 100 lux.
  spec = ConstraintSpec();
  spec.surfaces = {floor_};
  spec.max = 0.0;
  term = Make(spec);
  EXPECT_NEAR(term->Violation(Input()), 100.0, 1e-9);
  EXPECT_NEAR(Value(*term), 1e4, 1e-6);
}

TEST_F(ConstraintTermTest, EachMinAndMaxGoals) {
  ConstraintSpec spec;
  spec.surfaces = {desk_};
  spec.aggregate = ConstraintAggregate::kEach;
  spec.min = 500.0;
  std::shared_ptr<ConstraintTerm> term = Make(spec);
  // Only the 300-lux leaves violate, by 0.4 each.
  EXPECT_NEAR(Value(*term), share300_ * 0.16, 1e-12);
  EXPECT_NEAR(term->Violation(Input()), 0.4, 1e-12);
  EXPECT_EQ(term->Achieved(Input()), 300.0) << "the leaf closest to failing";
  spec.min.reset();
  spec.max = 1000.0;
  term = Make(spec);
  EXPECT_EQ(Value(*term), 0.0);
  EXPECT_EQ(term->Violation(Input()), 0.0);
  EXPECT_EQ(term->Achieved(Input()), 600.0);

  // Smooth min with k = 30/500 per lux: within ln(1/share300)/k of 300,
  // and between 300 and the mean.
  spec = ConstraintSpec();
  spec.surfaces = {desk_};
  spec.aggregate = ConstraintAggregate::kMin;
  spec.min = 500.0;
  term = Make(spec);
  const double k = 30.0 / 500.0;
  const double v = term->Achieved(Input());
  const double expected = 300.0 - std::log(share300_ + (1 - share300_) * std::exp(-k * 300.0)) / k;
  EXPECT_NEAR(v, expected, 1e-9);
  EXPECT_GE(v, 300.0);
  EXPECT_LE(v, 300.0 + std::log(1.0 / share300_) / k);
  EXPECT_NEAR(term->Violation(Input()), (500.0 - v) / 500.0, 1e-12);
  EXPECT_NEAR(Value(*term), std::pow((500.0 - v) / 500.0, 2), 1e-12);
  spec.aggregate = ConstraintAggregate::kMax;
  spec.min.reset();
  spec.max = 550.0;
  term = Make(spec);
  const double vmax = term->Achieved(Input());
  EXPECT_LE(vmax, 600.0);
  EXPECT_GE(vmax, 600.0 - std::log(1.0 / (1 - share300_)) / (30.0 / 550.0));
  EXPECT_NEAR(term->Violation(Input()), (vmax - 550.0) / 550.0, 1e-12);
}

TEST_F(ConstraintTermTest, PartialsGoToTheRightQuantityAndLeaves) {
  ConstraintSpec spec;
  spec.surfaces = {desk_};
  spec.aggregate = ConstraintAggregate::kEach;
  spec.min = 500.0;
  spec.weight = 2.0;
  TermGradient g = ZeroPartials(*model_);
  double f = 0.0;
  ASSERT_TRUE(Make(spec)->Evaluate(Input(), &f, &g));
  EXPECT_EQ(g.d_radiosity.norm(), 0.0);
  for (int i = 0; i < model_->leaf_count(); ++i) {
    const double share = model_->leaf_area_m2()[i] / scene_.surfaces[desk_].AreaM2();
    // ∂/∂H_i of 2 share (0.4)² at H_i = 300: 2 share 2 (0.4)(−1/500).
    const double expected = model_->leaf_surface()[i] == desk_ && i % 2 == 0
                                ? 2.0 * share * 2 * 0.4 * (-1.0 / 500)
                                : 0.0;
    EXPECT_NEAR(g.d_illuminance[i], expected, 1e-12) << "leaf " << i;
  }
}

TEST(ConstraintTermCreate, RejectsBadSpecsNamingTheField) {
  const Scene scene = SmallRoom();
  auto error = [&](ConstraintSpec spec) {
    StatusOr<std::shared_ptr<ConstraintTerm>> t = ConstraintTerm::Create(scene, spec);
    EXPECT_FALSE(t.ok());
    return t.ok() ? std::string() : t.status().message();
  };
  ConstraintSpec spec;
  EXPECT_NE(error(spec).find("'surfaces' is empty"), std::string::npos);
  spec.surfaces = {42};
  spec.min = 1.0;
  EXPECT_NE(error(spec).find("surface index 42"), std::string::npos);
  spec.surfaces = {0, 0};
  EXPECT_NE(error(spec).find("listed twice"), std::string::npos);
  spec.surfaces = {0};
  spec.min.reset();
  EXPECT_NE(error(spec).find("needs 'equal', 'min' or 'max'"), std::string::npos);
  spec.equal = 3.0;
  spec.max = 4.0;
  EXPECT_NE(error(spec).find("'equal' excludes"), std::string::npos);
  spec.equal.reset();
  spec.min = 5.0;
  EXPECT_NE(error(spec).find("'min' 5 exceeds 'max' 4"), std::string::npos);
  spec.min = -1.0;
  EXPECT_NE(error(spec).find("'min' is -1"), std::string::npos);
  spec.min = 1.0;
  spec.weight = -2.0;
  EXPECT_NE(error(spec).find("'weight' is -2"), std::string::npos);
  ConstraintAggregate a;
  EXPECT_TRUE(ParseConstraintAggregate("each", &a));
  EXPECT_EQ(a, ConstraintAggregate::kEach);
  ConstraintQuantity q;
  EXPECT_FALSE(ParseConstraintQuantity("lux", &q));
  PenaltyKind p;
  EXPECT_TRUE(ParsePenaltyKind("quartic", &p));
  EXPECT_EQ(p, PenaltyKind::kQuartic);
}

// ---------------------------------------------------------------------------
// Barrier.

TEST(BarrierTerm, ZeroAtCentreFalseOutsideBounds) {
  const Scene scene = SmallRoom();
  std::unique_ptr<LightingModel> model =
      MakeCoarseModel(scene, {{VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0},
                              {VariableKind::kDirection, scene.FindLight("Spot")},
                              {VariableKind::kExponent, scene.FindLight("Spot"), 1.0, 50.0}});
  const LightingState empty;
  Eigen::VectorXd x = model->space().InitialPoint();
  const BarrierTerm barrier;
  double f = -1.0;
  x[0] = 0.5;
  x[4] = 0.5;
  TermGradient g = ZeroPartials(*model);
  ASSERT_TRUE(barrier.Evaluate({*model, empty, x.data()}, &f, &g));
  EXPECT_NEAR(f, 0.0, 1e-15);
  EXPECT_NEAR(g.d_x.norm(), 0.0, 1e-15);
  // Direction entries (1..3) are not barriers, even if far outside [0, 1].
  x.segment<3>(1) = Vec3(0.0, -1.0, 0.0);
  x[0] = 0.25;
  x[4] = 0.9;
  g = ZeroPartials(*model);
  ASSERT_TRUE(barrier.Evaluate({*model, empty, x.data()}, &f, &g));
  const double expected =
      -std::log(0.25) - std::log(0.75) - std::log(0.9) - std::log(0.1) - 4 * std::log(2.0);
  EXPECT_NEAR(f, expected, 1e-12);
  EXPECT_NEAR(g.d_x[0], -4.0 + 1.0 / 0.75, 1e-12);
  EXPECT_NEAR(g.d_x[4], -1.0 / 0.9 + 10.0, 1e-12);
  EXPECT_EQ(g.d_x.segment<3>(1).norm(), 0.0);
  // At a bound: finite (capped at -log 1e-100); beyond it: false.
  x[0] = 0.0;
  ASSERT_TRUE(barrier.Evaluate({*model, empty, x.data()}, &f, nullptr));
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_GT(f, 229.0);
  x[0] = -1e-12;
  EXPECT_FALSE(barrier.Evaluate({*model, empty, x.data()}, &f, nullptr));
  x[0] = 0.5;
  x[4] = 1.0 + 1e-12;
  EXPECT_FALSE(barrier.Evaluate({*model, empty, x.data()}, &f, nullptr));
  x[4] = std::nan("");
  EXPECT_FALSE(barrier.Evaluate({*model, empty, x.data()}, &f, nullptr));

  // Through TermFunction (Ceres' view): false, and the model is never asked.
  TermFunction function(model.get(), std::make_shared<BarrierTerm>(), 1e-4);
  x[0] = 0.25;
  x[4] = 1.5;
  double cost = 0.0;
  const int64_t evaluations = model->counters().evaluations;
  EXPECT_FALSE(function.Evaluate(x.data(), &cost, nullptr));
  x[4] = 0.5;
  Eigen::VectorXd gradient(model->space().size());
  ASSERT_TRUE(function.Evaluate(x.data(), &cost, gradient.data()));
  EXPECT_NEAR(cost, 1e-4 * (-std::log(0.25) - std::log(0.75) - 2 * std::log(2.0)), 1e-15);
  EXPECT_NEAR(gradient[0], 1e-4 * (-4.0 + 1.0 / 0.75), 1e-15);
  EXPECT_EQ(model->counters().evaluations, evaluations) << "the barrier needs no lighting";
}

// ---------------------------------------------------------------------------
// TermFunction / SumFunction.

// Counts its evaluations; fails (returns false) when asked to.
class ProbeTerm : public ObjectiveTerm {
 public:
  explicit ProbeTerm(bool fail, double value = 1.0) : fail_(fail), value_(value) {}
  std::string name() const override { return "probe"; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override {
    ++calls_;
    if (fail_) return false;
    *value = value_;
    if (gradient != nullptr) gradient->d_illuminance.setConstant(0.0);
    (void)input;
    return true;
  }
  mutable int calls_ = 0;

 private:
  bool fail_;
  double value_;
};

TEST(SumFunction, SkipsZeroWeightTermsAndRemembersWeightedValues) {
  const Scene scene = SmallRoom();
  std::unique_ptr<LightingModel> model = MakeCoarseModel(
      scene, {{VariableKind::kFlux, scene.FindLight("Spot"), 0.0, 2000.0},
              {VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.05, 0.9}});
  auto failing = std::make_shared<ProbeTerm>(/*fail=*/true);
  auto counting = std::make_shared<ProbeTerm>(/*fail=*/false, 2.5);
  auto energy = std::make_shared<EnergyTerm>();
  const Eigen::VectorXd x = model->space().InitialPoint();
  Eigen::VectorXd gradient(model->space().size());
  double cost = 0.0;
  {
    SumFunction f(model.get(), {{failing, 0.0}, {counting, 2.0}, {energy, 1e-3}});
    EXPECT_EQ(f.NumParameters(), 2);
    ASSERT_TRUE(f.Evaluate(x.data(), &cost, gradient.data()));
    EXPECT_EQ(failing->calls_, 0) << "a zero-weight term is not evaluated";
    EXPECT_EQ(counting->calls_, 1);
    EXPECT_NEAR(cost, 5.0 + 1e-3 * (800.0 + kPi * 300 * 0.36), 1e-12);
    ASSERT_EQ(f.last_values().size(), 3u);
    EXPECT_EQ(f.last_values()[0], 0.0);
    EXPECT_EQ(f.last_values()[1], 5.0);
    EXPECT_NEAR(gradient[0], 1e-3 * 2000.0, 1e-12);
    EXPECT_EQ(gradient[1], 0.0);
  }
  {
    SumFunction f(model.get(), {{failing, 1.0}, {counting, 2.0}});
    EXPECT_FALSE(f.Evaluate(x.data(), &cost, nullptr));
    EXPECT_EQ(failing->calls_, 1);
    TermFunction t(model.get(), failing, 0.0);
    ASSERT_TRUE(t.Evaluate(x.data(), &cost, gradient.data()));
    EXPECT_EQ(cost, 0.0);
    EXPECT_EQ(failing->calls_, 1) << "TermFunction with weight 0 does not evaluate";
  }
  // Only energy and barrier (no lighting needed): the model is not asked.
  {
    const int64_t evaluations = model->counters().evaluations;
    SumFunction f(model.get(), {{energy, 1.0},
                                {std::make_shared<BarrierTerm>(), 1.0},
                                {std::make_shared<BrightnessTerm>(), 0.0}});
    Eigen::VectorXd y = x;
    y[1] = 0.4;
    ASSERT_TRUE(f.Evaluate(y.data(), &cost, gradient.data()));
    EXPECT_EQ(model->counters().evaluations, evaluations);
  }
}

TEST(SumFunction, NonFiniteValuesAndCostOnlyCalls) {
  const Scene scene = SmallRoom();
  std::unique_ptr<LightingModel> model = MakeCoarseModel(
      scene, {{VariableKind::kReflectance, scene.FindSurface("WallX0"), 0.05, 0.9}});
  Eigen::VectorXd x = model->space().InitialPoint();
  double cost = 0.0;
  SumFunction nan(
      model.get(),
      {{std::make_shared<ProbeTerm>(false, std::numeric_limits<double>::quiet_NaN()), 1.0}});
  EXPECT_FALSE(nan.Evaluate(x.data(), &cost, nullptr));
  TermFunction inf(model.get(),
                   std::make_shared<ProbeTerm>(false, std::numeric_limits<double>::infinity()),
                   1.0);
  EXPECT_FALSE(inf.Evaluate(x.data(), &cost, nullptr));
  // An infeasible x makes the model fail: false, not a crash.
  Eigen::VectorXd bad = x;
  bad[0] = 2.0;
  SumFunction brightness(model.get(), {{std::make_shared<BrightnessTerm>(), 1.0}});
  EXPECT_FALSE(brightness.Evaluate(bad.data(), &cost, nullptr));
  // A cost-only call at a new point computes no influence vectors.
  x[0] = 0.3;
  const int64_t influence = model->counters().influence_solves;
  ASSERT_TRUE(brightness.Evaluate(x.data(), &cost, nullptr));
  EXPECT_EQ(model->counters().influence_solves, influence);
  EXPECT_LT(cost, 0.0);
}

}  // namespace
}  // namespace radiopt
