// The rug-and-poster room (testdata/coplanar/, made by its script): a rug
// lies in the floor's plane and a poster in a wall's. Read as users read it
// (coplanar parts clipped, a warning each), radiopt's solve conserves energy
// in the closed room and matches the reference light tracer surface by
// surface; the reference itself absorbs everything it emits.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "radiopt/reference/light_tracer.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

const std::string kRoom = std::string(RADIOPT_TESTDATA_DIR) + "/coplanar/rug_poster_room.gltf";

TEST(CoplanarRoom, ClippedRoomConservesEnergyAndMatchesTheReference) {
  StatusOr<Scene> scene = ReadGltfScene(kRoom);
  ASSERT_TRUE(scene.ok()) << scene.status();
  int notes = 0;
  for (const std::string& w : scene->warnings) notes += w.rfind("coplanar overlap: ", 0) == 0;
  EXPECT_EQ(notes, 2);
  EXPECT_NEAR(scene->surfaces[scene->FindSurface("Floor")].AreaM2(), 20.0 - 3.0, 1e-6);
  EXPECT_NEAR(scene->surfaces[scene->FindSurface("WallWest")].AreaM2(), 15.0 - 0.8, 1e-6);

  RadiosityOptions options;
  options.threads = 2;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const EnergyBalance energy = ComputeEnergyBalance(*solution);
  // Closed, nothing on back faces: absorbed = emitted.
  EXPECT_NEAR(energy.absorbed_front_lm, energy.emitted_lm, 3e-3 * energy.emitted_lm)
      << summary.BriefReport();

  LightTracerOptions tracer;
  tracer.photons = 2'000'000;
  tracer.batches = 16;
  tracer.threads = 2;
  StatusOr<ReferenceResult> truth = TraceReference(*scene, tracer);
  ASSERT_TRUE(truth.ok()) << truth.status();
  EXPECT_NEAR(truth->absorbed_front_lm, truth->emitted_flux_lm,
              4.0 * truth->absorbed_fraction_standard_error * truth->emitted_flux_lm);
  EXPECT_EQ(truth->absorbed_back_lm, 0.0);

  const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  std::vector<double> engine_lux;
  for (const SurfaceStatistics& s : stats) engine_lux.push_back(s.mean_illuminance_lux);
  StatusOr<ReferenceComparison> comparison = CompareWithReference(*truth, engine_lux);
  ASSERT_TRUE(comparison.ok()) << comparison.status();
  EXPECT_LT(comparison->l1_relative, 0.01);
  // Each surface within 2 % plus the reference's 4 σ; the rug and the poster
  // are the surfaces the double count inflated.
  for (size_t s = 0; s < stats.size(); ++s) {
    const SurfaceReference& r = truth->surfaces[s];
    EXPECT_NEAR(engine_lux[s], r.mean_illuminance_lux,
                0.02 * r.mean_illuminance_lux + 4.0 * r.standard_error_lux)
        << r.name;
  }
}

}  // namespace
}  // namespace radiopt
