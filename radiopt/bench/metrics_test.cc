// The error metrics on inputs small enough to check by hand.
#include "radiopt/bench/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace radiopt {
namespace {

SurfaceMeans Surface(const std::string& name, double area_m2, double radiosity_y,
                     double illuminance_y, std::array<double, 3> rgb = {0, 0, 0}) {
  return SurfaceMeans{name, area_m2, rgb, radiosity_y, illuminance_y};
}

TEST(RelativeL1, WeightsEachTermByItsWeight) {
  // (2 |3 − 2| + 1 |1 − 4|) / (2 · 2 + 1 · 4) = 5 / 8.
  EXPECT_DOUBLE_EQ(RelativeL1({{2.0, 3.0, 2.0}, {1.0, 1.0, 4.0}}), 0.625);
}

TEST(RelativeL1, UsesTheReferencesMagnitude) {
  // |−1 − (−2)| / |−2| = 0.5: a negative reference is not a negative error.
  EXPECT_DOUBLE_EQ(RelativeL1({{1.0, -1.0, -2.0}}), 0.5);
}

TEST(RelativeL1, IsNanWithoutAReference) {
  EXPECT_TRUE(std::isnan(RelativeL1({})));
  EXPECT_TRUE(std::isnan(RelativeL1({{1.0, 3.0, 0.0}})));
}

TEST(SelfConvergedError, AreaWeightedOverSurfacesTheReferenceHas) {
  const std::vector<SurfaceMeans> run = {Surface("Floor", 4.0, 11.0, 0.0),
                                         Surface("Wall", 1.0, 6.0, 0.0),
                                         Surface("Extra", 100.0, 50.0, 0.0)};
  const std::vector<SurfaceMeans> reference = {Surface("Floor", 4.0, 10.0, 0.0),
                                               Surface("Wall", 1.0, 8.0, 0.0)};
  // (4 · 1 + 1 · 2) / (4 · 10 + 1 · 8) = 6 / 48; "Extra" is not in the reference.
  EXPECT_DOUBLE_EQ(SelfConvergedError(run, reference), 0.125);
}

TEST(PeerError, SumsRgbChannelsWithThePeersAreas) {
  std::map<std::string, PeerPolygon> peer;
  peer["a"] = {2.0, {1.0, 2.0, 3.0}};
  peer["b"] = {1.0, {4.0, 4.0, 4.0}};
  // Our areas (10, 99) must not matter: the peer's are the weights.
  const std::vector<SurfaceMeans> run = {Surface("a", 10.0, 0, 0, {2.0, 2.0, 2.0}),
                                         Surface("b", 99.0, 0, 0, {4.0, 4.0, 6.0}),
                                         Surface("not_in_peer", 5.0, 0, 0, {9.0, 9.0, 9.0})};
  // RGB: 2 (1 + 0 + 1) + 1 (0 + 0 + 2) = 6 over 2 · 6 + 1 · 12 = 24.
  EXPECT_DOUBLE_EQ(PeerError(peer, run, PeerChannel::kRgbSummed), 0.25);
  // Red alone: 2 · 1 / (2 · 1 + 1 · 4) = 1/3.
  EXPECT_DOUBLE_EQ(PeerError(peer, run, PeerChannel::kRed), 1.0 / 3.0);
  // Blue alone: (2 · 1 + 1 · 2) / (2 · 3 + 1 · 4) = 0.4.
  EXPECT_DOUBLE_EQ(PeerError(peer, run, PeerChannel::kBlue), 0.4);
}

TEST(PeerError, LuminanceIsOneTermPerPolygon) {
  std::map<std::string, PeerPolygon> peer;
  peer["a"] = {1.0, {1.0, 1.0, 1.0}};  // Y = 1.
  // Ours: R + 1 only, so Y = 1 + 0.2126; error 0.2126 / 1.
  const std::vector<SurfaceMeans> run = {Surface("a", 1.0, 0, 0, {2.0, 1.0, 1.0})};
  EXPECT_NEAR(PeerError(peer, run, PeerChannel::kY), 0.2126, 1e-15);
  // Summed RGB counts the same difference against three channels: 1 / 3.
  EXPECT_DOUBLE_EQ(PeerError(peer, run, PeerChannel::kRgbSummed), 1.0 / 3.0);
}

TEST(AnalyticErrors, UniformRadiosity) {
  const std::vector<SurfaceMeans> run = {Surface("a", 1.0, 2.2, 0), Surface("b", 3.0, 1.9, 0)};
  // (1 · 0.2 + 3 · 0.1) / (4 · 2) = 0.0625.
  EXPECT_NEAR(UniformRadiosityError(run, 2.0), 0.0625, 1e-15);
}

TEST(AnalyticErrors, MeanIlluminanceIsOneAreaWeightedMean) {
  // Mean (1 · 10 + 3 · 30) / 4 = 25 lx against 20: 0.25. Per-surface terms
  // would give (10 + 30) / 80 = 0.5 instead.
  const std::vector<SurfaceMeans> run = {Surface("a", 1.0, 0, 10.0), Surface("b", 3.0, 0, 30.0)};
  EXPECT_DOUBLE_EQ(MeanIlluminanceError(run, 20.0), 0.25);
}

TEST(AnalyticErrors, SurfaceIlluminanceByName) {
  const std::vector<SurfaceMeans> run = {Surface("Emitter", 1.0, 0, 99.0),
                                         Surface("Receiver", 1.0, 0, 18.0)};
  EXPECT_DOUBLE_EQ(SurfaceIlluminanceError(run, "Receiver", 20.0), 0.1);
  EXPECT_TRUE(std::isnan(SurfaceIlluminanceError(run, "Nowhere", 20.0)));
}

TEST(AnalyticErrors, ReceivedFluxAgainstAnInterval) {
  // Floor flux = 25 lx × 4 m² = 100 lm.
  const std::vector<SurfaceMeans> run = {Surface("Floor", 4.0, 0, 25.0)};
  EXPECT_DOUBLE_EQ(ReceivedFluxError(run, "Floor", 90.0, 110.0), 0.0);    // Inside.
  EXPECT_DOUBLE_EQ(ReceivedFluxError(run, "Floor", 110.0, 125.0), 0.08);  // 10 below / 125.
  EXPECT_DOUBLE_EQ(ReceivedFluxError(run, "Floor", 80.0, 80.0), 0.25);    // One value.
  EXPECT_TRUE(std::isnan(ReceivedFluxError(run, "Ceiling", 80.0, 80.0)));
}

TEST(MaxRelativeError, RelativeToTheLargerEntryWithAFloor) {
  Eigen::VectorXd r(3), g(3);
  r << 10.0, 1.0, 0.0;
  g << 11.0, 1.0, 1e-4;
  // Entry 0: 1 / 11; entry 2: 1e-4 / max(1e-4, 0, 1e-4 · 10 = 1e-3) = 0.1.
  EXPECT_DOUBLE_EQ(MaxRelativeError(g, r), 0.1);
  EXPECT_EQ(MaxRelativeError(r, r), 0.0);
}

TEST(FastestWithin, PicksTheFastestQualifyingRun) {
  const double nan = std::nan("");
  const std::vector<TimedError> runs = {{0.1, 0.05, 1e-3},  // Fast, too coarse.
                                        {0.9, 0.004, 1e-4},
                                        {0.5, 0.01, 3e-4},  // At the limit: counts.
                                        {0.2, nan, 1e-5},   // No reference.
                                        {nan, 0.0, 1e-6}};  // No time.
  EXPECT_EQ(FastestWithin(runs, 0.01), 2);
  EXPECT_EQ(FastestWithin(runs, 0.001), -1);
  EXPECT_EQ(FastestWithin(runs, 0.1), 0);
}

TEST(FitPowerLaw, RecoversExactPowerLaws) {
  for (const double k : {-0.5, 1.0, 1.2, 2.0}) {
    for (const double c : {3e-6, 1.0, 250.0}) {
      std::vector<double> x, y;
      for (const double xi : {1e3, 3.3e3, 1e4, 4.1e4, 1e5, 1e6}) {
        x.push_back(xi);
        y.push_back(c * std::pow(xi, k));
      }
      const PowerLawFit fit = FitPowerLaw(x, y);
      ASSERT_TRUE(fit.ok);
      EXPECT_EQ(fit.points, 6);
      EXPECT_NEAR(fit.exponent, k, 1e-12) << "c " << c;
      EXPECT_NEAR(fit.coefficient / c, 1.0, 1e-9) << "k " << k;
    }
  }
}

TEST(FitPowerLaw, IsTheLeastSquaresLineOnLogLog) {
  // ln y = 0, 1, 3 at ln x = 0, 1, 2: slope Σ(dx dy)/Σ dx² = (−1·−4/3 + 1·5/3) / 2 = 1.5,
  // intercept mean(ln y) − 1.5 mean(ln x) = 4/3 − 1.5 = −1/6.
  const std::vector<double> x = {1.0, std::exp(1.0), std::exp(2.0)};
  const std::vector<double> y = {1.0, std::exp(1.0), std::exp(3.0)};
  const PowerLawFit fit = FitPowerLaw(x, y);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.exponent, 1.5, 1e-12);
  EXPECT_NEAR(std::log(fit.coefficient), -1.0 / 6.0, 1e-12);
}

TEST(FitPowerLaw, SkipsUnusablePointsAndNeedsTwoDistinctOnes) {
  const double nan = std::nan("");
  const PowerLawFit skipped =
      FitPowerLaw({10.0, 100.0, 0.0, 1000.0, nan}, {20.0, 200.0, 5.0, -1.0, 3.0});
  ASSERT_TRUE(skipped.ok);
  EXPECT_EQ(skipped.points, 2);
  EXPECT_NEAR(skipped.exponent, 1.0, 1e-12);
  EXPECT_FALSE(FitPowerLaw({10.0}, {3.0}).ok);
  EXPECT_FALSE(FitPowerLaw({10.0, 10.0}, {3.0, 4.0}).ok);
  EXPECT_TRUE(std::isnan(FitPowerLaw({}, {}).exponent));
}

}  // namespace
}  // namespace radiopt
