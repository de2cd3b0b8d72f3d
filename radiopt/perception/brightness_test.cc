#include "radiopt/perception/brightness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace radiopt {
namespace {

using Eigen::VectorXd;

// Relative difference, safe when both are 0.
double RelativeError(double actual, double expected) {
  if (actual == expected) return 0.0;
  return std::abs(actual - expected) / std::max(std::abs(expected), std::abs(actual));
}

// Log-uniform radiosities in [lo, hi] lm/m², uniform areas in [0.05, 3] m².
void RandomRoom(int n, double lo, double hi, unsigned seed, VectorXd* radiosity, VectorXd* area,
                VectorXd* g) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> log10_b(std::log10(lo), std::log10(hi));
  std::uniform_real_distribution<double> a(0.05, 3.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  radiosity->resize(n);
  area->resize(n);
  g->resize(n);
  for (int i = 0; i < n; ++i) {
    (*radiosity)[i] = std::pow(10.0, log10_b(rng));
    (*area)[i] = a(rng);
    (*g)[i] = u(rng);
  }
}

TEST(Brightness, UniformRoomMatchesDirectEvaluation) {
  const VectorXd area = (VectorXd(5) << 0.5, 1.0, 2.0, 3.5, 0.25).finished();
  for (double b : {1e-3, 0.1, 1.0, 37.0, 100.0, 500.0, 1e4, 1e6}) {
    const VectorXd radiosity = VectorXd::Constant(5, b);
    StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area);
    ASSERT_TRUE(result.ok()) << result.status();
    // The same model written with natural logs and std::pow.
    const double luminance_lambert = b / 10000.0;
    const double log10_lw = std::log(luminance_lambert) / std::log(10.0) + 0.84;
    const double alpha = 0.4 * log10_lw + 2.92;
    const double beta = -0.4 * log10_lw * log10_lw - 2.584 * log10_lw + 2.0208;
    const double p = std::pow(10.0, beta) * std::pow(luminance_lambert, alpha);
    const AdaptationState& s = result->adaptation;
    EXPECT_NEAR(s.mean_log10_luminance_lambert, std::log(luminance_lambert) / std::log(10.0), 1e-12)
        << "B=" << b;
    EXPECT_NEAR(s.log10_white_luminance_lambert, log10_lw, 1e-12) << "B=" << b;
    EXPECT_NEAR(s.alpha, alpha, 1e-12) << "B=" << b;
    EXPECT_NEAR(s.beta, beta, 1e-11) << "B=" << b;
    EXPECT_NEAR(s.total_area_m2, 7.25, 1e-14);
    for (int i = 0; i < 5; ++i) {
      EXPECT_LT(RelativeError(result->brightness_brils[i], p), 1e-11)
          << "B=" << b << " element " << i << ": " << result->brightness_brils[i] << " vs " << p;
    }
  }
}

TEST(Brightness, WorkedExampleAtHundredLux) {
  // Header example: L = 0.01 lambert, a = -2, w = -1.16,
  // alpha = 0.4(-1.16) + 2.92 = 2.456,
  // beta = -0.4(1.3456) + 2.584(1.16) + 2.0208 = 4.48.
  const VectorXd radiosity = VectorXd::Constant(3, 100.0);
  const VectorXd area = VectorXd::Ones(3);
  StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_NEAR(result->adaptation.mean_log10_luminance_lambert, -2.0, 1e-14);
  EXPECT_NEAR(result->adaptation.log10_white_luminance_lambert, -1.16, 1e-14);
  EXPECT_NEAR(result->adaptation.alpha, 2.456, 1e-14);
  EXPECT_NEAR(result->adaptation.beta, 4.48, 1e-13);
  EXPECT_NEAR(result->brightness_brils[0], 0.369828179, 1e-9) << result->adaptation.ToString();
}

TEST(Brightness, EveryUniformRoomLooksEquallyBright) {
  // log10 P = beta(w) + alpha(w)(w - 0.84) = -0.432 exactly, for every w.
  const double expected = std::pow(10.0, -0.432);
  for (double log10_b = -6.0; log10_b <= 7.0; log10_b += 0.5) {
    const double b = std::pow(10.0, log10_b);
    StatusOr<BrightnessResult> result =
        ComputeBrightness(VectorXd::Constant(4, b), VectorXd::Constant(4, 0.7));
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_LT(RelativeError(result->brightness_brils[2], expected), 1e-12)
        << "B=" << b << " P=" << result->brightness_brils[2];
  }
}

TEST(Brightness, IncreasesWithRadiosityAtFixedAdaptation) {
  StatusOr<AdaptationState> room =
      ComputeAdaptation(VectorXd::Constant(2, 200.0), VectorXd::Ones(2));
  ASSERT_TRUE(room.ok()) << room.status();
  double previous = -1.0;
  for (double log10_b = -6.0; log10_b <= 7.0 + 1e-9; log10_b += 0.05) {
    const double b = std::pow(10.0, log10_b);
    const double p = BrightnessBrils(b, *room);
    ASSERT_TRUE(std::isfinite(p)) << "B=" << b;
    EXPECT_GT(p, previous) << "B=" << b;
    EXPECT_GT(BrightnessDerivativeAtFixedAdaptation(b, *room), 0.0) << "B=" << b;
    previous = p;
  }
}

TEST(Brightness, BrighterSurroundDarkensAnElementWhenAdaptationVaries) {
  // Element 0 stays at 100 lm/m²; the 9 others brighten from 10 to 1e4.
  constexpr int kN = 10;
  const VectorXd area = VectorXd::Ones(kN);
  BrightnessOptions options;
  options.adaptation_varies = true;
  double previous = std::numeric_limits<double>::infinity();
  for (double surround = 10.0; surround <= 1e4; surround *= 1.5) {
    VectorXd radiosity = VectorXd::Constant(kN, surround);
    radiosity[0] = 100.0;
    StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area, options);
    ASSERT_TRUE(result.ok()) << result.status();
    const double p0 = result->brightness_brils[0];
    EXPECT_LT(p0, previous) << "surround " << surround << " lm/m²";
    previous = p0;
    // The same statement as a derivative: dP_0/dB_j < 0 for the surround.
    StatusOr<VectorXd> dp0_db =
        BrightnessGradientToRadiosity(radiosity, area, *result, VectorXd::Unit(kN, 0));
    ASSERT_TRUE(dp0_db.ok()) << dp0_db.status();
    EXPECT_GT((*dp0_db)[0], 0.0) << "surround " << surround;
    for (int j = 1; j < kN; ++j) EXPECT_LT((*dp0_db)[j], 0.0) << "surround " << surround;
  }
}

// Central differences of F = g·P; relative error of every component.
void CheckGradientByFiniteDifferences(bool adaptation_varies, unsigned seed) {
  constexpr int kN = 60;
  VectorXd radiosity, area, g;
  RandomRoom(kN, 1e-3, 1e5, seed, &radiosity, &area, &g);
  BrightnessOptions options;
  options.adaptation_varies = adaptation_varies;
  StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area, options);
  ASSERT_TRUE(result.ok()) << result.status();
  StatusOr<VectorXd> analytic = BrightnessGradientToRadiosity(radiosity, area, *result, g);
  ASSERT_TRUE(analytic.ok()) << analytic.status();

  double worst = 0.0;
  for (int j = 0; j < kN; ++j) {
    // P spans ~20 decades over 1e-3..1e5 lm/m², so F is dominated by the
    // brightest elements and, with adaptation varying, rounding in a moves F
    // by ~1e-16 |F| whichever element is perturbed: the rounding error of the
    // difference quotient is ~1e-16 |F| / h. h = 1e-4 B balances it against
    // the O(h²) truncation error (measured: 1e-8 worst; 1e-5 B gives 1e-6).
    const double h = 1e-4 * radiosity[j];
    VectorXd plus = radiosity, minus = radiosity;
    plus[j] += h;
    minus[j] -= h;
    double numeric;
    if (adaptation_varies) {
      StatusOr<BrightnessResult> p_plus = ComputeBrightness(plus, area, options);
      StatusOr<BrightnessResult> p_minus = ComputeBrightness(minus, area, options);
      ASSERT_TRUE(p_plus.ok() && p_minus.ok());
      numeric = g.dot(p_plus->brightness_brils - p_minus->brightness_brils) / (plus[j] - minus[j]);
    } else {
      // Adaptation held at the unperturbed room's.
      numeric = g[j] *
                (BrightnessBrils(plus[j], result->adaptation) -
                 BrightnessBrils(minus[j], result->adaptation)) /
                (plus[j] - minus[j]);
    }
    const double error = RelativeError((*analytic)[j], numeric);
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-6) << "element " << j << " B=" << radiosity[j] << ": analytic "
                           << (*analytic)[j] << " numeric " << numeric;
  }
  ::testing::Test::RecordProperty(
      adaptation_varies ? "worst_relative_error_varying" : "worst_relative_error_fixed", worst);
  std::printf("[ info ] adaptation_varies=%d seed=%u worst relative error %.3g\n",
              adaptation_varies, seed, worst);
}

TEST(BrightnessGradient, MatchesFiniteDifferencesAtFixedAdaptation) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) CheckGradientByFiniteDifferences(false, seed);
}

TEST(BrightnessGradient, MatchesFiniteDifferencesWithVaryingAdaptation) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) CheckGradientByFiniteDifferences(true, seed);
}

TEST(BrightnessGradient, ScalingTheRoomOnlyChangesContrast) {
  // F = Σ A_i ln P_i. Scaling every B by e^t moves log10 P_i by
  // 0.4 (log10 L_i - a) t / ln10 with adaptation varying, whose area-weighted
  // sum is 0, so Σ_j B_j dF/dB_j = 0; at fixed adaptation it is alpha Σ A.
  VectorXd radiosity, area, unused;
  RandomRoom(25, 1e-2, 1e4, 7, &radiosity, &area, &unused);
  for (bool varies : {false, true}) {
    BrightnessOptions options;
    options.adaptation_varies = varies;
    StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area, options);
    ASSERT_TRUE(result.ok()) << result.status();
    const VectorXd g = area.cwiseQuotient(result->brightness_brils);
    StatusOr<VectorXd> df_db = BrightnessGradientToRadiosity(radiosity, area, *result, g);
    ASSERT_TRUE(df_db.ok()) << df_db.status();
    const double directional = radiosity.dot(*df_db);
    const double expected = varies ? 0.0 : result->adaptation.alpha * area.sum();
    EXPECT_NEAR(directional, expected, 1e-12 * result->adaptation.alpha * area.sum())
        << "adaptation_varies=" << varies;
  }
}

TEST(Brightness, BlackElementsAreFiniteWithZeroDerivative) {
  VectorXd radiosity = (VectorXd(4) << 0.0, 150.0, 0.0, 2000.0).finished();
  radiosity[2] = -1e-15;  // Round-off below zero counts as black.
  const VectorXd area = (VectorXd(4) << 1.0, 2.0, 0.5, 1.5).finished();
  const VectorXd g = (VectorXd(4) << 1.0, -0.5, 2.0, 0.25).finished();
  for (bool varies : {false, true}) {
    BrightnessOptions options;
    options.adaptation_varies = varies;
    StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area, options);
    ASSERT_TRUE(result.ok()) << result.status();
    // Black elements enter the adaptation as log10 L = log10(1e-12) = -12.
    const double a = (1.0 * -12 + 2.0 * std::log10(0.015) + 0.5 * -12 + 1.5 * std::log10(0.2)) / 5;
    EXPECT_NEAR(result->adaptation.mean_log10_luminance_lambert, a, 1e-13);
    for (int i = 0; i < 4; ++i) {
      EXPECT_TRUE(std::isfinite(result->brightness_brils[i])) << i;
      EXPECT_GE(result->brightness_brils[i], 0.0) << i;
    }
    const double black_p =
        std::pow(10.0, result->adaptation.beta) * std::pow(1e-12, result->adaptation.alpha);
    EXPECT_LT(RelativeError(result->brightness_brils[0], black_p), 1e-12)
        << result->brightness_brils[0] << " vs " << black_p;
    StatusOr<VectorXd> df_db = BrightnessGradientToRadiosity(radiosity, area, *result, g);
    ASSERT_TRUE(df_db.ok()) << df_db.status();
    EXPECT_EQ((*df_db)[0], 0.0) << "varies=" << varies;
    EXPECT_EQ((*df_db)[2], 0.0) << "varies=" << varies;
    EXPECT_TRUE(std::isfinite((*df_db)[1]) && (*df_db)[1] != 0.0) << "varies=" << varies;
    EXPECT_TRUE(std::isfinite((*df_db)[3]) && (*df_db)[3] != 0.0) << "varies=" << varies;
    EXPECT_EQ(BrightnessDerivativeAtFixedAdaptation(0.0, result->adaptation), 0.0);
  }
  // An all-black room: a = -12 and every derivative is exactly 0.
  StatusOr<BrightnessResult> black = ComputeBrightness(VectorXd::Zero(3), VectorXd::Ones(3));
  ASSERT_TRUE(black.ok()) << black.status();
  EXPECT_NEAR(black->adaptation.mean_log10_luminance_lambert, -12.0, 1e-14);
  EXPECT_TRUE(black->brightness_brils.allFinite());
  black->options.adaptation_varies = true;
  StatusOr<VectorXd> df_db = BrightnessGradientToRadiosity(VectorXd::Zero(3), VectorXd::Ones(3),
                                                           *black, VectorXd::Ones(3));
  ASSERT_TRUE(df_db.ok()) << df_db.status();
  EXPECT_EQ(df_db->cwiseAbs().maxCoeff(), 0.0);
}

TEST(Brightness, FiniteAndMonotonicFromMicroluxToTenMegalux) {
  // A test element (1% of the area) swept through 1e-6..1e7 lm/m² in a room
  // lit at 100 lm/m², and uniform rooms at the same levels.
  constexpr int kN = 100;
  const VectorXd area = VectorXd::Ones(kN);
  const VectorXd g = VectorXd::LinSpaced(kN, -1.0, 1.0);
  BrightnessOptions fixed, varying;
  varying.adaptation_varies = true;
  double previous_fixed = -1.0, previous_varying = -1.0;
  int steps = 0;
  for (double log10_b = -6.0; log10_b <= 7.0 + 1e-9; log10_b += 0.1, ++steps) {
    const double b = std::pow(10.0, log10_b);
    VectorXd radiosity = VectorXd::Constant(kN, 100.0);
    radiosity[0] = b;
    for (const BrightnessOptions& options : {fixed, varying}) {
      StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area, options);
      ASSERT_TRUE(result.ok()) << result.status();
      ASSERT_TRUE(result->brightness_brils.allFinite()) << "B=" << b;
      StatusOr<VectorXd> df_db = BrightnessGradientToRadiosity(radiosity, area, *result, g);
      ASSERT_TRUE(df_db.ok()) << df_db.status();
      ASSERT_TRUE(df_db->allFinite()) << "B=" << b << " varies=" << options.adaptation_varies;
      double& previous = options.adaptation_varies ? previous_varying : previous_fixed;
      EXPECT_GT(result->brightness_brils[0], previous)
          << "B=" << b << " varies=" << options.adaptation_varies;
      previous = result->brightness_brils[0];

      StatusOr<BrightnessResult> uniform =
          ComputeBrightness(VectorXd::Constant(kN, b), area, options);
      ASSERT_TRUE(uniform.ok()) << uniform.status();
      ASSERT_TRUE(uniform->brightness_brils.allFinite()) << "uniform B=" << b;
      StatusOr<VectorXd> uniform_df_db =
          BrightnessGradientToRadiosity(VectorXd::Constant(kN, b), area, *uniform, g);
      ASSERT_TRUE(uniform_df_db.ok()) << uniform_df_db.status();
      ASSERT_TRUE(uniform_df_db->allFinite()) << "uniform B=" << b;
    }
  }
  EXPECT_EQ(steps, 131);
}

TEST(Brightness, AlphaVanishesAtTheBottomOfTheModelRange) {
  // Documented limit: alpha = 0.4 w + 2.92 = 0 at w = -7.3.
  EXPECT_NEAR(AdaptationFromLog10WhiteLuminance(-7.3).alpha, 0.0, 1e-15);
  EXPECT_GT(AdaptationFromLog10WhiteLuminance(-7.2).alpha, 0.0);
  EXPECT_LT(AdaptationFromLog10WhiteLuminance(-7.4).alpha, 0.0);
}

TEST(Adaptation, SplittingAnElementInHalvesChangesNothing) {
  VectorXd radiosity, area, unused;
  RandomRoom(12, 1e-1, 1e4, 11, &radiosity, &area, &unused);
  VectorXd split_radiosity(13), split_area(13);
  split_radiosity << radiosity, radiosity[5];
  split_area << area, 0.0;
  split_area[5] = area[5] / 2;
  split_area[12] = area[5] / 2;
  StatusOr<BrightnessResult> whole = ComputeBrightness(radiosity, area);
  StatusOr<BrightnessResult> halves = ComputeBrightness(split_radiosity, split_area);
  ASSERT_TRUE(whole.ok() && halves.ok());
  const AdaptationState& w = whole->adaptation;
  const AdaptationState& h = halves->adaptation;
  EXPECT_NEAR(h.mean_log10_luminance_lambert, w.mean_log10_luminance_lambert, 1e-13);
  EXPECT_NEAR(h.alpha, w.alpha, 1e-13);
  EXPECT_NEAR(h.beta, w.beta, 1e-13);
  EXPECT_NEAR(h.total_area_m2, w.total_area_m2, 1e-13);
  EXPECT_LT(RelativeError(halves->brightness_brils[5], whole->brightness_brils[5]), 1e-12);
  EXPECT_LT(RelativeError(halves->brightness_brils[12], whole->brightness_brils[5]), 1e-12);
  // Unequal weights do matter: doubling one element's area moves a.
  VectorXd heavier = area;
  heavier[5] *= 2;
  StatusOr<AdaptationState> moved = ComputeAdaptation(radiosity, heavier);
  ASSERT_TRUE(moved.ok());
  EXPECT_GT(std::abs(moved->mean_log10_luminance_lambert - w.mean_log10_luminance_lambert), 1e-3);
}

TEST(Brightness, ScalarHelpersAgreeWithTheVectorForm) {
  VectorXd radiosity, area, unused;
  RandomRoom(8, 1e-3, 1e5, 5, &radiosity, &area, &unused);
  StatusOr<BrightnessResult> result = ComputeBrightness(radiosity, area);
  ASSERT_TRUE(result.ok());
  for (int j = 0; j < 8; ++j) {
    EXPECT_LT(RelativeError(BrightnessBrils(radiosity[j], result->adaptation),
                            result->brightness_brils[j]),
              1e-15);
    StatusOr<VectorXd> dp_db =
        BrightnessGradientToRadiosity(radiosity, area, *result, VectorXd::Unit(8, j));
    ASSERT_TRUE(dp_db.ok());
    EXPECT_LT(RelativeError(BrightnessDerivativeAtFixedAdaptation(radiosity[j], result->adaptation),
                            (*dp_db)[j]),
              1e-15);
    EXPECT_EQ(FlooredLuminanceLambert(radiosity[j]), 1e-4 * radiosity[j]);
  }
}

TEST(Brightness, OutputOverloadsReuseStorage) {
  VectorXd radiosity, area, g;
  RandomRoom(64, 1e-3, 1e5, 9, &radiosity, &area, &g);
  BrightnessResult result;
  ASSERT_TRUE(ComputeBrightness(radiosity, area, {}, &result).ok());
  const double* p_data = result.brightness_brils.data();
  VectorXd df_db;
  ASSERT_TRUE(BrightnessGradientToRadiosity(radiosity, area, result, g, &df_db).ok());
  const double* g_data = df_db.data();
  radiosity *= 3.0;
  ASSERT_TRUE(ComputeBrightness(radiosity, area, {}, &result).ok());
  ASSERT_TRUE(BrightnessGradientToRadiosity(radiosity, area, result, g, &df_db).ok());
  EXPECT_EQ(result.brightness_brils.data(), p_data);
  EXPECT_EQ(df_db.data(), g_data);
}

TEST(Brightness, RejectsBadInputWithMessagesThatNameTheElement) {
  const VectorXd ones = VectorXd::Ones(3);
  auto message = [](const Status& s) { return s.message(); };

  StatusOr<BrightnessResult> r = ComputeBrightness(ones, VectorXd::Ones(2));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(message(r.status()).find("area_m2 has 2"), std::string::npos) << r.status();

  VectorXd nan_b = ones;
  nan_b[1] = std::nan("");
  r = ComputeBrightness(nan_b, ones);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(message(r.status()).find("radiosity_lm_per_m2[1]"), std::string::npos) << r.status();

  VectorXd negative_area = ones;
  negative_area[2] = -1.0;
  r = ComputeBrightness(ones, negative_area);
  EXPECT_NE(message(r.status()).find("area_m2[2] = -1"), std::string::npos) << r.status();

  r = ComputeBrightness(ones, VectorXd::Zero(3));
  EXPECT_NE(message(r.status()).find("total area"), std::string::npos) << r.status();

  r = ComputeBrightness(VectorXd(), VectorXd());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);

  BrightnessOptions bad;
  bad.min_luminance_lambert = 0.0;
  r = ComputeBrightness(ones, ones, bad);
  EXPECT_NE(message(r.status()).find("min_luminance_lambert = 0"), std::string::npos) << r.status();

  StatusOr<BrightnessResult> good = ComputeBrightness(ones, ones);
  ASSERT_TRUE(good.ok());
  StatusOr<VectorXd> grad = BrightnessGradientToRadiosity(ones, ones, *good, VectorXd::Ones(4));
  EXPECT_EQ(grad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(message(grad.status()).find("df_dbrightness has 4"), std::string::npos)
      << grad.status();

  BrightnessResult never_computed;
  never_computed.brightness_brils = ones;
  grad = BrightnessGradientToRadiosity(ones, ones, never_computed, ones);
  EXPECT_EQ(grad.status().code(), StatusCode::kFailedPrecondition) << grad.status();
}

TEST(Brightness, AcceptsStdVectorThroughEigenMap) {
  const std::vector<double> radiosity = {10.0, 100.0, 1000.0};
  const std::vector<double> area = {1.0, 1.0, 1.0};
  StatusOr<BrightnessResult> result = ComputeBrightness(
      Eigen::Map<const VectorXd>(radiosity.data(), 3), Eigen::Map<const VectorXd>(area.data(), 3));
  ASSERT_TRUE(result.ok()) << result.status();
  // a = log10(1e-3 · 1e-2 · 1e-1) / 3 = -2.
  EXPECT_NEAR(result->adaptation.mean_log10_luminance_lambert, -2.0, 1e-14);
}

}  // namespace
}  // namespace radiopt
