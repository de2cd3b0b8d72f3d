// A spot's direct light on the leaves conserves its flux wherever it is
// aimed and however narrow its beam (direct_light.h): in a closed box every
// lumen lands on some leaf, so Σ_k A_k H_k = Φ, checked on coarse leaves
// (the hierarchy refined for a broad beam aimed away) for narrow beams aimed
// at the wall next to the light, into the corners and at the far wall.
#include "radiopt/solve/direct_light.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/internal/test_box.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// A 4 × 3 × 4 m closed grey box with a spot 0.3 m from the wall x = 0, aimed
// at the floor; the leaves stay as coarse as the broad start needs.
Scene BoxWithSpot(double exponent) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddBox("Room", grey, Vec3(0, 0, 0), Vec3(4, 3, 4), /*inward=*/true);
  b.AddSpotLight("Spot", Vec3(0.3, 2.5, 2.0), Vec3(0, -1, 0), exponent, 1000.0);
  return *std::move(b).Build();
}

RadiosityOptions CoarseDirectLightOptions() {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-2;
  options.max_refinement_passes = 1;
  return options;
}

// Σ_k A_k H_k / Φ for the spot at `axis` and exponent n.
double ReceivedFraction(const RadiositySolution& solution, const Vec3& axis, double n) {
  LightBeam beam = LightBeam::FromLight(solution.scene().lights[0]);
  beam.axis = axis.normalized();
  beam.exponent = n;
  return ReceivedFluxFraction(solution, 0, beam);
}

const std::vector<Vec3>& Aims() {
  static const std::vector<Vec3> aims = {
      Vec3(-1, 0, 0),  Vec3(-1, 0.3, 0.2), Vec3(-1, -0.5, 0.7), Vec3(0, 1, 0),
      Vec3(-1, 1, 1),  Vec3(1, 0, 0),      Vec3(0.2, -1, 0.1),  Vec3(-0.3, 0.05, -1),
      Vec3(-1, 1, -1), Vec3(0.5, 0.5, 0.5)};
  return aims;
}

// The scene's own exponent is the narrowest beam: its samples resolve it.
TEST(DirectLight, NarrowSpotDeliversItsFluxWhereverAimed) {
  for (double n : {0.0, 1.0, 20.0, 200.0}) {
    StatusOr<RadiositySolution> solution =
        SolveRadiosity(BoxWithSpot(n), CoarseDirectLightOptions(), nullptr);
    ASSERT_TRUE(solution.ok()) << solution.status();
    for (const Vec3& aim : Aims()) {
      const double fraction = ReceivedFraction(*solution, aim, n);
      EXPECT_NEAR(fraction, 1.0, 0.01) << "n " << n << " aim " << aim.transpose() << ", "
                                       << solution->transport().leaf_count() << " leaves";
    }
  }
}

// A broad spot whose exponent an optimiser may raise to 200: the samples
// resolve the bound (RadiosityOptions::spot_exponents), so the narrowed
// beam keeps its flux, and the unresolved pieces are counted (none here).
TEST(DirectLight, SamplesResolveTheExponentBound) {
  RadiosityOptions options = CoarseDirectLightOptions();
  options.spot_exponents = {200.0};
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(BoxWithSpot(2.0), options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_GT(summary.direct_light_pieces, summary.leaves);
  EXPECT_EQ(summary.unresolved_direct_light_pieces, 0);
  for (const Vec3& aim : Aims())
    for (double n : {2.0, 60.0, 200.0})
      EXPECT_NEAR(ReceivedFraction(*solution, aim, n), 1.0, 0.01)
          << "n " << n << " aim " << aim.transpose();
  options.spot_exponents = {-1.0};
  EXPECT_FALSE(SolveRadiosity(BoxWithSpot(2.0), options, nullptr).ok());
}

// A narrow spot 5 mm below the ceiling: the ceiling's leaves next to it
// stay wider than the beam resolves after the last split, and the solve
// says so instead of passing the coarser light on silently.
TEST(DirectLight, UnresolvedPiecesAreCountedAndWarned) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddBox("Room", grey, Vec3(0, 0, 0), Vec3(4, 3, 4), /*inward=*/true);
  b.AddSpotLight("Spot", Vec3(2.0, 2.995, 2.0), Vec3(0, -1, 0), 200.0, 1000.0);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(*std::move(b).Build(), CoarseDirectLightOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_GT(summary.unresolved_direct_light_pieces, 0);
  const std::vector<std::string> warnings =
      SolveWarnings(*solution, summary, ComputeEnergyBalance(*solution));
  const std::string expected = std::to_string(summary.unresolved_direct_light_pieces) + " of " +
                               std::to_string(summary.direct_light_pieces) +
                               " pieces of the leaves' direct light";
  EXPECT_TRUE(std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) {
    return w.find(expected) != std::string::npos;
  })) << expected;
}

// Largest |a − b| over `scale`.
double ScaledDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double scale) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  if (a.size() == 0 || a.rows() != b.rows() || a.cols() != b.cols()) return 0.0;
  return (a - b).cwiseAbs().maxCoeff() / std::max(scale, 1e-300);
}

// The largest sum of a receiver's terms' magnitudes in ∂/∂n and ∂/∂V of a
// spot's pattern: both sums cancel (a leaf that catches the whole beam keeps
// its flux whatever n), so rounding is relative to the terms, not the sum.
void DerivativeTermScales(const std::vector<DirectLightSample>& samples, int receivers,
                          const LightBeam& beam, double* exponent_scale, double* axis_scale) {
  Eigen::VectorXd exponent_terms = Eigen::VectorXd::Zero(receivers);
  Eigen::VectorXd axis_terms = Eigen::VectorXd::Zero(receivers);
  const double n = beam.exponent;
  for (const DirectLightSample& s : samples) {
    const double c = beam.axis.dot(s.direction);
    if (!(c > 0.0)) continue;
    const double c_n = std::pow(c, n);
    exponent_terms[s.receiver] += s.geometry * c_n * (1.0 + (n + 1.0) * std::abs(std::log(c)));
    axis_terms[s.receiver] += s.geometry * (n + 1.0) * n * c_n / c / beam.axis_length;
  }
  *exponent_scale = exponent_terms.maxCoeff() / (2.0 * kPi);
  *axis_scale = axis_terms.maxCoeff() / (2.0 * kPi);
}

// The optimiser's fast path (receiver runs, packets, runs behind the beam
// skipped) gives the sample-by-sample pattern and derivatives, on the
// leaves' pieces (resolving n = 200) and on calculation points, at any aim
// (unnormalised), exponent and thread count, for a spot and a point light.
TEST(DirectLight, PatternOfRunsEqualsSampleBySample) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddBox("Room", grey, Vec3(0, 0, 0), Vec3(4, 3, 4), /*inward=*/true);
  b.AddSpotLight("Spot", Vec3(0.3, 2.5, 2.0), Vec3(0, -1, 0), 2.0, 1000.0);
  b.AddPointLight("Bulb", Vec3(2.0, 1.5, 1.0), 500.0);
  const Scene scene = *std::move(b).Build();
  RadiosityOptions options = CoarseDirectLightOptions();
  options.spot_exponents = {200.0};
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, nullptr);
  ASSERT_TRUE(solution.ok()) << solution.status();
  std::vector<Vec3> positions, normals;
  for (int i = 0; i < 40; ++i) {
    positions.push_back(Vec3(0.1 * i, 0.75, 0.05 + 0.09 * i));
    normals.push_back(Vec3(0, 1, 0));
  }
  const DirectLightQuadrature points =
      DirectLightQuadrature::ForPoints(scene, solution->ray_caster(), positions, normals, 1e-4, 1);
  int behind = 0;
  for (const DirectLightQuadrature* q : {&solution->direct_light(), &points}) {
    for (int l = 0; l < 2; ++l) {
      const Light& light = scene.lights[l];
      for (const Vec3& aim : Aims()) {
        for (double n : {0.0, 0.5, 1.0, 2.5, 15.0, 60.0, 200.0}) {
          LightBeam beam = LightBeam::FromLight(light);
          beam.axis = aim.normalized();
          beam.axis_length = 1.7;
          beam.exponent = n;
          DirectLightPattern reference;
          reference.Compute(light, q->samples(l), q->receivers(), beam, true, true);
          double exponent_scale = 0.0, axis_scale = 0.0;
          DerivativeTermScales(q->samples(l), q->receivers(), beam, &exponent_scale, &axis_scale);
          for (int threads : {1, 2}) {
            DirectLightPattern fast;
            q->Pattern(l, light, beam, true, true, threads, &fast);
            EXPECT_LE(ScaledDifference(fast.lux_per_lm, reference.lux_per_lm,
                                       reference.lux_per_lm.maxCoeff()),
                      1e-12)
                << light.name << " n " << n << " aim " << aim.transpose();
            if (light.type != LightType::kSpot) continue;
            EXPECT_LE(ScaledDifference(fast.d_axis, reference.d_axis, axis_scale), 1e-12)
                << light.name << " n " << n << " aim " << aim.transpose();
            EXPECT_LE(ScaledDifference(fast.d_exponent, reference.d_exponent, exponent_scale),
                      1e-12)
                << light.name << " n " << n << " aim " << aim.transpose();
          }
          if (light.type == LightType::kSpot) behind += q->RunsBehind(l, beam);
        }
      }
    }
  }
  // Runs were skipped (so the skip is what the comparison checked).
  EXPECT_GT(behind, 0);
}

}  // namespace
}  // namespace radiopt
