// A spot's direct light on the leaves conserves its flux wherever it is
// aimed and however narrow its beam (direct_light.h): in a closed box every
// lumen lands on some leaf, so Σ_k A_k H_k = Φ, checked on coarse leaves
// (the hierarchy refined for a broad beam aimed away) for narrow beams aimed
// at the wall next to the light, into the corners and at the far wall.
#include "radiopt/solve/direct_light.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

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

RadiosityOptions CoarseOptions() {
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
    StatusOr<RadiositySolution> solution = SolveRadiosity(BoxWithSpot(n), CoarseOptions(), nullptr);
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
  RadiosityOptions options = CoarseOptions();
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

}  // namespace
}  // namespace radiopt
