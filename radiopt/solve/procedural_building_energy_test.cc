// The procedural building (scene/procedural_scene.h) conserves its light
// when solved: with partitions between the rooms and revealed doors, next to
// nothing lands on the back of a single-sided surface (before the walls had
// a thickness, two rooms' walls lay back to back in one plane and 13 %
// of the 3k building's emitted flux was lost there), and nothing escapes.
#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <vector>

#include "radiopt/scene/procedural_scene.h"
#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// Two storeys of 2 × 2 rooms with a door between each two neighbours,
// light furniture, one luminaire per room, grey; default solve settings.
// The old generator (walls back to back) put 16 % of the emitted flux on
// back faces here, and front and back faces together absorbed 15 % less
// than was emitted.
TEST(ProceduralBuildingEnergy, LittleLightReachesBackFacesAndNoneIsLost) {
  ProceduralBuildingOptions o;
  o.storeys = 2;
  o.rooms_x = o.rooms_z = 2;
  o.workstations_per_room = 1;
  o.segments = 3;
  o.cushion_subdivision = 1;
  o.luminaires_x = o.luminaires_z = 1;
  o.grey = true;
  StatusOr<Scene> scene = MakeFurnishedBuilding(o);
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*scene, RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  const EnergyBalance energy = ComputeEnergyBalance(*solution);
  std::cout << "[ numbers  ] building 2 x 2 x 2 (" << scene->TriangleCount() << " triangles, "
            << summary.leaves << " leaves): emitted " << energy.emitted_lm << " lm, front "
            << energy.absorbed_front_lm << ", back " << energy.absorbed_back_lm << " ("
            << 100 * energy.BackFraction() << " %"
            << (energy.back_faces.empty()
                    ? std::string()
                    : ", most on " + scene->surfaces[energy.back_faces[0].surface].name)
            << "), escaped " << energy.escaped_lm << "\n";
  ASSERT_GT(energy.rays, 0);
  EXPECT_GT(energy.emitted_lm, 1000.0);
  // What remains on back faces is the luminaires' backs, 2 cm below the
  // ceiling (0.23 % when this test was written).
  EXPECT_LT(energy.BackFraction(), 0.005);
  EXPECT_EQ(energy.escaped_lm, 0.0);
  EXPECT_NEAR(energy.absorbed_front_lm + energy.absorbed_back_lm, energy.emitted_lm,
              0.01 * energy.emitted_lm);
  const std::vector<std::string> warnings = SolveWarnings(*solution, summary, energy);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

}  // namespace
}  // namespace radiopt
