// Analytic answers for the dense reference solver, and the hierarchical
// solver measured against it on a small furnished room.
#include "radiopt/solve/dense_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "radiopt/hierarchy/analytic_form_factors.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace {

const SurfaceStatistics& Named(const std::vector<SurfaceStatistics>& all, const std::string& name) {
  for (const SurfaceStatistics& s : all)
    if (s.name == name) return s;
  ADD_FAILURE() << "no surface " << name;
  return all.front();
}

TEST(DenseReference, FurnaceBoxReachesEOverOneMinusRho) {
  SceneBuilder b;
  // Luminance 1/π: E = 1 lm/m²; with ρ = 0.5 every leaf has B = 1/(1-ρ) = 2.
  const int m = b.AddMaterial("furnace", Rgb::Constant(0.5), Rgb::Constant(1.0 / kPi));
  b.AddBox("Box", m, Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/true);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  DenseReferenceOptions options;
  options.subdivision_levels = 2;
  DenseReferenceSummary summary;
  StatusOr<DenseReferenceSolution> dense = SolveDenseReference(*scene, options, &summary);
  ASSERT_TRUE(dense.ok()) << dense.status();
  std::cout << "furnace: " << summary.BriefReport() << "\n";
  EXPECT_EQ(summary.leaves, 12 * 16);
  EXPECT_EQ(summary.channels, 1);
  EXPECT_NEAR(summary.max_row_sum, 1.0, 1e-9) << "closed box rows must sum to 1";
  int worst = 0;
  for (int i = 0; i < summary.leaves; ++i)
    if (std::abs(dense->radiosity(i, 0) - 2.0) > std::abs(dense->radiosity(worst, 0) - 2.0))
      worst = i;
  std::cout << std::setprecision(9) << "furnace: worst leaf B = " << dense->radiosity(worst, 0)
            << " (expected 2)\n";
  EXPECT_NEAR(dense->radiosity(worst, 0), 2.0, 1e-3)
      << "leaf " << worst << " on surface " << scene->surfaces[dense->leaf_surface[worst]].name;
  // H = (B - E) / ρ = 2 lux everywhere too.
  EXPECT_NEAR(dense->irradiance(worst, 0), 2.0, 1e-3);
}

TEST(DenseReference, ColouredFurnaceSolvesEachChannel) {
  SceneBuilder b;
  const Rgb rho(0.5, 0.25, 0.75);
  const int m = b.AddMaterial("furnace", rho, Rgb::Constant(1.0 / kPi));
  b.AddBox("Box", m, Vec3(0, 0, 0), Vec3(2, 1, 1.5), /*inward=*/true);
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  DenseReferenceOptions options;
  options.subdivision_levels = 1;
  DenseReferenceSummary summary;
  StatusOr<DenseReferenceSolution> dense = SolveDenseReference(*scene, options, &summary);
  ASSERT_TRUE(dense.ok()) << dense.status();
  EXPECT_EQ(summary.channels, 3);
  for (int c = 0; c < 3; ++c) {
    const double expected = 1.0 / (1.0 - rho[c]);
    const Eigen::VectorXd b_c = dense->radiosity.col(c);
    EXPECT_NEAR(b_c.minCoeff(), expected, 1e-3 * expected) << "channel " << c;
    EXPECT_NEAR(b_c.maxCoeff(), expected, 1e-3 * expected) << "channel " << c;
  }
}

TEST(DenseReference, ParallelSquaresMatchHowell) {
  SceneBuilder b;
  const int emitter = b.AddMaterial("emitter", Rgb::Zero(), Rgb::Constant(100.0 / kPi));
  const int black = b.AddMaterial("black", Rgb::Zero());
  // Emitter at y = 1 facing down (x × z = -y), receiver at y = 0 facing up.
  b.AddQuad("Emitter", emitter, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));
  b.AddQuad("Receiver", black, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<DenseReferenceSolution> dense = SolveDenseReference(*scene, {}, nullptr);
  ASSERT_TRUE(dense.ok()) << dense.status();
  const double expected_lux = 100.0 * ParallelRectanglesFormFactor(1, 1, 1);
  ASSERT_NEAR(ParallelRectanglesFormFactor(1, 1, 1), 0.19982, 5e-5) << "Howell's tabulated value";
  const double got_lux =
      Named(DenseSurfaceStatistics(*scene, *dense), "Receiver").mean_illuminance_lux;
  std::cout << std::setprecision(9) << "parallel squares: " << got_lux << " lux, Howell "
            << expected_lux << " lux\n";
  EXPECT_NEAR(got_lux, expected_lux, 0.005 * expected_lux)
      << "relative error " << (got_lux - expected_lux) / expected_lux;
}

Scene RoomWithPointLight(double rho) {
  SceneBuilder b;
  const int m = b.AddMaterial("walls", Rgb::Constant(rho));
  b.AddBox("Room", m, Vec3(0, 0, 0), Vec3(4, 2.5, 3), /*inward=*/true);
  b.AddPointLight("Bulb", Vec3(1.7, 1.6, 1.2), 1000.0);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

TEST(DenseReference, ClosedRoomAbsorbsTheLightsFlux) {
  const Scene scene = RoomWithPointLight(0.6);
  DenseReferenceOptions options;
  options.threads = 2;
  StatusOr<DenseReferenceSolution> dense = SolveDenseReference(scene, options, nullptr);
  ASSERT_TRUE(dense.ok()) << dense.status();
  double direct_lm = 0.0;
  for (size_t k = 0; k < dense->leaves.size(); ++k)
    direct_lm += dense->leaves[k].AreaM2() * dense->direct_irradiance(k, 0);
  std::cout << std::setprecision(9) << "closed room: direct " << direct_lm << " lm, absorbed "
            << DenseAbsorbedFluxLm(scene, *dense) << " lm of 1000 lm\n";
  EXPECT_NEAR(direct_lm, 1000.0, 10.0) << "direct flux reaching the walls";
  const double absorbed_lm = DenseAbsorbedFluxLm(scene, *dense);
  EXPECT_NEAR(absorbed_lm, 1000.0, 10.0)
      << "absorbed flux, relative error " << (absorbed_lm - 1000.0) / 1000.0;
}

TEST(DenseReference, SameAnswerWithOneAndTwoThreads) {
  const Scene scene = RoomWithPointLight(0.6);
  DenseReferenceOptions options;
  options.subdivision_levels = 2;  // 192 rows: enough for ParallelFor to use two threads.
  StatusOr<DenseReferenceSolution> one = SolveDenseReference(scene, options, nullptr);
  options.threads = 2;
  StatusOr<DenseReferenceSolution> two = SolveDenseReference(scene, options, nullptr);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->radiosity, two->radiosity);
  EXPECT_EQ(one->irradiance, two->irradiance);
}

TEST(DenseReference, RejectsTooManyLeavesAndBadOptions) {
  const Scene scene = RoomWithPointLight(0.5);
  DenseReferenceOptions options;
  options.subdivision_levels = 6;  // 12 × 4096 leaves.
  StatusOr<DenseReferenceSolution> dense = SolveDenseReference(scene, options, nullptr);
  ASSERT_FALSE(dense.ok());
  EXPECT_EQ(dense.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(dense.status().message().find("max_leaves"), std::string::npos)
      << dense.status().message();

  options = DenseReferenceOptions();
  options.quadrature_points = 0;
  Status status = options.Validate();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("quadrature_points"), std::string::npos) << status.message();
  options = DenseReferenceOptions();
  options.threads = 0;
  EXPECT_NE(options.Validate().message().find("threads"), std::string::npos);
  options = DenseReferenceOptions();
  options.subdivision_levels = -1;
  EXPECT_NE(options.Validate().message().find("subdivision_levels"), std::string::npos);
}

// A 4 × 2.5 × 3 m room with a table, an emissive ceiling panel and a spot
// aimed at the table top.
Scene FurnishedRoom() {
  SceneBuilder b;
  const int walls = b.AddMaterial("walls", Rgb::Constant(0.7));
  const int floor = b.AddMaterial("floor", Rgb::Constant(0.5));
  const int table = b.AddMaterial("table", Rgb::Constant(0.6));
  const int panel = b.AddMaterial("panel", Rgb::Constant(0.5), Rgb::Constant(300.0));
  b.AddBox("Room", walls, Vec3(0, 0, 0), Vec3(4, 2.5, 3), /*inward=*/true);
  b.scene().surfaces[b.scene().FindSurface("Room_floor")].material = floor;
  b.AddBox("Table", table, Vec3(1.4, 0, 1.0), Vec3(2.6, 0.75, 1.8), /*inward=*/false);
  // Facing down (x × z = -y), 5 cm below the ceiling.
  b.AddQuad("Panel", panel, Vec3(2.5, 2.45, 1.5), Vec3(0.6, 0, 0), Vec3(0, 0, 0.6));
  const Vec3 spot(1.0, 2.3, 2.2), table_top(2.0, 0.75, 1.4);
  b.AddSpotLight("Spot", spot, (table_top - spot).normalized(), /*exponent=*/10, 800.0);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

// Σ_s A_s |H_s - H_s^ref| / Σ_s A_s H_s^ref over surfaces' mean illuminance.
double AreaWeightedRelativeL1(const std::vector<SurfaceStatistics>& got,
                              const std::vector<SurfaceStatistics>& reference) {
  double diff = 0.0, total = 0.0;
  for (size_t s = 0; s < reference.size(); ++s) {
    diff += reference[s].area_m2 *
            std::abs(got[s].mean_illuminance_lux - reference[s].mean_illuminance_lux);
    total += reference[s].area_m2 * reference[s].mean_illuminance_lux;
  }
  return diff / total;
}

std::string SurfaceTable(const std::vector<std::string>& headers,
                         const std::vector<std::vector<SurfaceStatistics>>& columns) {
  std::ostringstream table;
  char cell[64];
  std::snprintf(cell, sizeof(cell), "%-16s %8s", "surface", "area_m2");
  table << cell;
  for (const std::string& h : headers) {
    std::snprintf(cell, sizeof(cell), " %11s", h.c_str());
    table << cell;
  }
  table << "\n";
  for (size_t s = 0; s < columns[0].size(); ++s) {
    std::snprintf(cell, sizeof(cell), "%-16s %8.3f", columns[0][s].name.c_str(),
                  columns[0][s].area_m2);
    table << cell;
    for (const std::vector<SurfaceStatistics>& column : columns) {
      std::snprintf(cell, sizeof(cell), " %11.3f", column[s].mean_illuminance_lux);
      table << cell;
    }
    table << "\n";
  }
  return table.str();
}

TEST(DenseReference, HierarchicalSolverAgreesOnFurnishedRoom) {
  const Scene scene = FurnishedRoom();

  // The reference at 3 levels, and at 2 to show how fast it converges.
  DenseReferenceOptions dense_options;
  dense_options.threads = 2;
  dense_options.subdivision_levels = 2;
  DenseReferenceSummary coarse_summary;
  StatusOr<DenseReferenceSolution> coarse =
      SolveDenseReference(scene, dense_options, &coarse_summary);
  ASSERT_TRUE(coarse.ok()) << coarse.status();
  dense_options.subdivision_levels = 3;
  DenseReferenceSummary dense_summary;
  StatusOr<DenseReferenceSolution> dense =
      SolveDenseReference(scene, dense_options, &dense_summary);
  ASSERT_TRUE(dense.ok()) << dense.status();
  const std::vector<SurfaceStatistics> reference = DenseSurfaceStatistics(scene, *dense);
  const std::vector<SurfaceStatistics> coarse_stats = DenseSurfaceStatistics(scene, *coarse);

  RadiosityOptions default_options;
  default_options.threads = 2;
  RadiosityOptions fine_options = default_options;
  fine_options.refinement.bf_threshold_relative = 1e-5;
  RadiositySummary default_summary, fine_summary;
  StatusOr<RadiositySolution> hier_default =
      SolveRadiosity(scene, default_options, &default_summary);
  ASSERT_TRUE(hier_default.ok()) << hier_default.status();
  StatusOr<RadiositySolution> hier_fine = SolveRadiosity(scene, fine_options, &fine_summary);
  ASSERT_TRUE(hier_fine.ok()) << hier_fine.status();
  const std::vector<SurfaceStatistics> default_stats = ComputeSurfaceStatistics(*hier_default);
  const std::vector<SurfaceStatistics> fine_stats = ComputeSurfaceStatistics(*hier_fine);

  const double dense_self = AreaWeightedRelativeL1(coarse_stats, reference);
  const double default_error = AreaWeightedRelativeL1(default_stats, reference);
  const double fine_error = AreaWeightedRelativeL1(fine_stats, reference);
  std::ostringstream report;
  report << "mean illuminance (lux) per surface\n"
         << SurfaceTable({"dense L3", "dense L2", "hier 1e-4", "hier 1e-5"},
                         {reference, coarse_stats, default_stats, fine_stats})
         << "area-weighted relative L1 vs dense L3: dense L2 " << dense_self
         << ", hierarchical default (bf 1e-4) " << default_error << ", fine (bf 1e-5) "
         << fine_error << "\n"
         << "emitted " << scene.EmittedFluxLm() << " lm; absorbed: dense L3 "
         << DenseAbsorbedFluxLm(scene, *dense) << ", dense L2 "
         << DenseAbsorbedFluxLm(scene, *coarse) << ", hier 1e-4 " << hier_default->AbsorbedFluxLm()
         << ", hier 1e-5 " << hier_fine->AbsorbedFluxLm()
         << " lm (the rest is lost on back faces)\n"
         << "dense L2: " << coarse_summary.BriefReport() << "\n"
         << "dense L3: " << dense_summary.BriefReport() << "\n"
         << "hier 1e-4: " << default_summary.BriefReport() << "\n"
         << "hier 1e-5: " << fine_summary.BriefReport() << "\n";
  std::cout << report.str();
  RecordProperty("dense_l2_vs_l3_l1", std::to_string(dense_self));
  RecordProperty("hierarchical_default_l1", std::to_string(default_error));
  RecordProperty("hierarchical_fine_l1", std::to_string(fine_error));
  RecordProperty("dense_l3_time_s", std::to_string(dense_summary.total_time_s));
  RecordProperty("hierarchical_default_time_s", std::to_string(default_summary.total_time_s));
  RecordProperty("hierarchical_fine_time_s", std::to_string(fine_summary.total_time_s));

  // Tolerances. The L3 reference is within about 0.5 % of converged: it
  // moved by 2 % from L2 and by 0.4 % to L4 (DISABLED_ReferenceConverges
  // below). The default BF threshold 1e-4 is documented to resolve rooms
  // to about 1 % (links.h); 3 % allows for that, the reference's error and
  // the 16-sample visibility noise of coarse links. The finer threshold
  // must do clearly better: 1 % is the reference's error plus 0.5 %. Both
  // would catch a lost link class, a wrong light normalisation or a
  // mis-pushed level, which shift surfaces by 5 % or more.
  EXPECT_LT(default_error, 0.03) << report.str();
  EXPECT_LT(fine_error, 0.01) << report.str();
}

// The reference's own convergence on the furnished room, L2 -> L3 -> L4
// (6656 leaves, ~0.7 GB, about 75 s with 2 threads): run with
// --gtest_also_run_disabled_tests when changing the reference.
TEST(DenseReference, DISABLED_ReferenceConvergesWithSubdivision) {
  const Scene scene = FurnishedRoom();
  DenseReferenceOptions options;
  options.threads = 2;
  options.max_leaves = 7000;
  std::vector<std::vector<SurfaceStatistics>> stats;
  std::ostringstream report;
  for (int levels = 2; levels <= 4; ++levels) {
    options.subdivision_levels = levels;
    DenseReferenceSummary summary;
    StatusOr<DenseReferenceSolution> dense = SolveDenseReference(scene, options, &summary);
    ASSERT_TRUE(dense.ok()) << dense.status();
    stats.push_back(DenseSurfaceStatistics(scene, *dense));
    report << "L" << levels << ": " << summary.BriefReport() << "\n";
  }
  const double l2_l4 = AreaWeightedRelativeL1(stats[0], stats[2]);
  const double l3_l4 = AreaWeightedRelativeL1(stats[1], stats[2]);
  report << SurfaceTable({"dense L2", "dense L3", "dense L4"}, stats)
         << "area-weighted relative L1 vs L4: L2 " << l2_l4 << ", L3 " << l3_l4 << "\n";
  std::cout << report.str();
  // Second-order convergence would shrink the difference 4× per level; the
  // L3 reference is only trusted to 1 %, and must be converging.
  EXPECT_LT(l3_l4, 0.01) << report.str();
  EXPECT_LT(l3_l4, 0.5 * l2_l4) << report.str();
}

}  // namespace
}  // namespace radiopt
