// Scenes as Blender 3.4's own glTF exporter writes them:
// testdata/blender/ (regenerate with the commands in make_office.py).
//  * office.glb: one-object room (three material slots, normals outwards,
//    doubleSided), textured double-sided desk on legs, emissive panels, a
//    spot and a point light.
//  * office_inward.glb: the same room with inward, single-sided faces.
// The two must solve alike, conserve energy and raise no warning; the
// office with its back sides removed (what radiopt did before) must warn.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

const std::string kBlender = std::string(RADIOPT_TESTDATA_DIR) + "/blender/";

Scene Read(const std::string& file) {
  StatusOr<Scene> scene = ReadGltfScene(kBlender + file);
  EXPECT_TRUE(scene.ok()) << scene.status();
  return scene.ok() ? *scene : Scene();
}

struct Solved {
  RadiositySolution solution;
  RadiositySummary summary;
  std::vector<SurfaceStatistics> stats;
};

Solved Solve(const Scene& scene) {
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, RadiosityOptions(), &summary);
  EXPECT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
  return Solved{std::move(*solution), summary, std::move(stats)};
}

const SurfaceStatistics* Find(const Solved& s, const std::string& name) {
  for (const SurfaceStatistics& st : s.stats)
    if (st.name == name) return &st;
  return nullptr;
}

TEST(BlenderOffice, ReadsMaterialSlotsAsSurfacesAndBothSides) {
  const Scene office = Read("office.glb");
  for (const char* name : {"Room/Wall", "Room/Wall (back)", "Room/Floor", "Room/Floor (back)",
                           "Room/Ceiling", "Room/Ceiling (back)", "Desk", "Desk (back)"}) {
    const int s = office.FindSurface(name);
    ASSERT_GE(s, 0) << name;
    EXPECT_GE(office.surfaces[s].twin, 0) << name;
  }
  // The panels are single-sided (backface culling on in Blender).
  ASSERT_GE(office.FindSurface("PanelA"), 0);
  EXPECT_EQ(office.FindSurface("PanelA (back)"), -1);
  const Scene inward = Read("office_inward.glb");
  EXPECT_EQ(inward.FindSurface("Room/Wall (back)"), -1);
  ASSERT_GE(inward.FindSurface("Room/Wall"), 0);
  EXPECT_EQ(inward.surfaces[inward.FindSurface("Room/Wall")].twin, -1);
  EXPECT_EQ(office.lights.size(), 2u);
}

TEST(BlenderOffice, OutwardDoubleSidedRoomSolvesLikeItsInwardSingleSidedTwin) {
  const Solved office = Solve(Read("office.glb"));
  const Solved inward = Solve(Read("office_inward.glb"));
  // The lit side: the back of the office's outward room, the front of the
  // inward one. Everything else is the same model.
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"Room/Wall (back)", "Room/Wall"},
      {"Room/Floor (back)", "Room/Floor"},
      {"Room/Ceiling (back)", "Room/Ceiling"},
      {"Desk", "Desk"},
      {"PanelA", "PanelA"}};
  for (const auto& [a, b] : pairs) {
    const SurfaceStatistics* sa = Find(office, a);
    const SurfaceStatistics* sb = Find(inward, b);
    ASSERT_NE(sa, nullptr) << a;
    ASSERT_NE(sb, nullptr) << b;
    std::cout << "[ numbers  ] " << a << " " << sa->mean_illuminance_lux << " lx vs " << b << " "
              << sb->mean_illuminance_lux << " lx\n";
    EXPECT_GT(sa->mean_illuminance_lux, 1.0) << a;
    EXPECT_NEAR(sa->mean_illuminance_lux, sb->mean_illuminance_lux,
                0.005 * sb->mean_illuminance_lux)
        << a << " vs " << b;
  }
  // The outside of the outward room receives nothing; nor does the inside
  // of the closed double-sided desk top, though its legs touch it.
  EXPECT_EQ(Find(office, "Room/Wall")->max_illuminance_lux, 0.0);
  for (const Solved* s : {&office, &inward})
    EXPECT_LT(Find(*s, "Desk (back)")->max_illuminance_lux,
              1e-3 * Find(*s, "Desk")->mean_illuminance_lux);
  const double a = office.solution.AbsorbedFluxLm(), b = inward.solution.AbsorbedFluxLm();
  std::cout << "[ numbers  ] absorbed " << a << " lm vs " << b << " lm\n";
  EXPECT_NEAR(a, b, 0.005 * b);
}

TEST(BlenderOffice, ClosedRoomAbsorbsWhatItEmitsWithoutWarnings) {
  for (const char* file : {"office.glb", "office_inward.glb"}) {
    SCOPED_TRACE(file);
    const Solved s = Solve(Read(file));
    const EnergyBalance energy = ComputeEnergyBalance(s.solution);
    std::cout << "[ numbers  ] " << file << ": emitted " << energy.emitted_lm << " lm, front "
              << energy.absorbed_front_lm << ", back " << energy.absorbed_back_lm << ", escaped "
              << energy.escaped_lm << "\n";
    EXPECT_GT(energy.emitted_lm, 1000.0);
    // Closed: nothing escapes and all is absorbed, most by front faces; the
    // single-sided panels' black backs, 1 cm below the ceiling, take < 1 %.
    EXPECT_EQ(energy.escaped_lm, 0.0);
    EXPECT_NEAR(energy.absorbed_front_lm + energy.absorbed_back_lm, energy.emitted_lm,
                0.01 * energy.emitted_lm);
    EXPECT_LT(energy.BackFraction(), 0.01);
    ASSERT_FALSE(energy.back_faces.empty());
    EXPECT_EQ(s.solution.scene().surfaces[energy.back_faces[0].surface].name.rfind("Panel", 0), 0u);
    EXPECT_TRUE(SolveWarnings(s.solution, s.summary, energy).empty());
  }
}

// What radiopt did before doubleSided was read: the outward room's inside
// is the back of one-sided faces. The light must be accounted for and the
// user told which surfaces to fix.
TEST(BlenderOffice, InsideOutRoomWarnsNamingTheSurfaces) {
  Scene scene = Read("office.glb");
  Scene one_sided = scene;
  one_sided.surfaces.clear();
  for (Surface s : scene.surfaces) {
    if (s.back_side) continue;
    s.twin = -1;
    one_sided.surfaces.push_back(std::move(s));
  }
  ASSERT_TRUE(ValidateScene(one_sided, "inside-out office").ok());
  const Solved s = Solve(one_sided);
  const EnergyBalance energy = ComputeEnergyBalance(s.solution);
  std::cout << "[ numbers  ] inside out: emitted " << energy.emitted_lm << " lm, front "
            << energy.absorbed_front_lm << ", back " << energy.absorbed_back_lm << ", escaped "
            << energy.escaped_lm << "\n";
  // Nearly all the light ends on the room's back faces; the balance closes.
  EXPECT_GT(energy.BackFraction(), 0.8);
  EXPECT_NEAR(energy.absorbed_front_lm + energy.absorbed_back_lm + energy.escaped_lm,
              energy.emitted_lm, 0.01 * energy.emitted_lm);
  const std::vector<std::string> warnings = SolveWarnings(s.solution, s.summary, energy);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("'Room/Wall'"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("is the mesh inside out? set doubleSided or flip its normals"),
            std::string::npos)
      << warnings[0];
}

// A solve that did not converge is never reported as a plain result.
TEST(BlenderOffice, UnconvergedSolveWarns) {
  const Scene scene = Read("office_inward.glb");
  RadiosityOptions options;
  options.max_solver_iterations = 1;
  options.tolerance_relative = 1e-12;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_EQ(summary.outcome, SolveOutcome::kNotConverged);
  const std::vector<std::string> warnings =
      SolveWarnings(*solution, summary, ComputeEnergyBalance(*solution));
  ASSERT_FALSE(warnings.empty());
  EXPECT_EQ(warnings[0].rfind("the solve did not converge (relative residual ", 0), 0u)
      << warnings[0];
}

}  // namespace
}  // namespace radiopt
