// Column balancing of the transport operator (transport.h): the transpose is
// right, a balanced operator has its rows' sums in its columns, energy is
// conserved to the solver's tolerance in closed rooms, and where visibility
// is not reciprocal the operator falls back to row normalisation.
#include "radiopt/solve/transport.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/internal/test_box.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// A closed 2 m box of reflectance rho lit by a point light and by its own
// emitting wall x = 0 (no one-sided tile: light behind one would leave the
// room); with `block`, an occluding box stands inside.
Scene LitBox(double rho, bool block) {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb::Constant(rho));
  const int lamp = b.AddMaterial("lamp", Rgb::Constant(rho), Rgb::Constant(50.0 / kPi));
  for (const BoxFace& f : InwardBoxFaces(Vec3(2, 2, 2)))
    b.AddQuad(f.name, f.name == "WallX0" ? lamp : wall, f.o, f.u, f.v);
  b.AddPointLight("Bulb", Vec3(1.3, 1.7, 0.6), 500.0);
  if (block) b.AddBox("Block", wall, Vec3(0.8, 0.01, 0.8), Vec3(1.4, 0.9, 1.5), /*inward=*/false);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *std::move(scene);
}

double RelativeEnergyError(const RadiositySolution& solution) {
  const double emitted = solution.scene().EmittedFluxLm();
  return (solution.AbsorbedFluxLm() - emitted) / emitted;
}

TEST(TransportBalance, ColumnSumsAreTheTransposeOfApply) {
  RadiosityOptions options;
  options.refinement.bf_threshold_relative = 1e-2;  // A few hundred leaves.
  for (const bool balance : {false, true}) {
    options.balance_columns = balance;
    StatusOr<RadiositySolution> solution = SolveRadiosity(LitBox(0.7, true), options, nullptr);
    ASSERT_TRUE(solution.ok()) << solution.status();
    const TransportOperator& t = solution->transport();
    const int n = t.leaf_count();
    ASSERT_LT(n, 2000);
    // Brute force: column m of K is K e_m; weigh its entries by area.
    const Eigen::VectorXd columns = t.ColumnSums();
    double worst = 0.0;
    for (int m = 0; m < n; ++m) {
      Eigen::VectorXd unit = Eigen::VectorXd::Zero(n), column;
      unit[m] = 1.0;
      t.Apply(unit, &column);
      double sent = 0.0;
      for (int l = 0; l < n; ++l) sent += solution->forest()[t.leaves()[l]].area_m2 * column[l];
      const double expected = sent / solution->forest()[t.leaves()[m]].area_m2;
      worst = std::max(worst, std::abs(columns[m] - expected) / std::max(expected, 1e-300));
    }
    EXPECT_LT(worst, 1e-12) << "balance " << balance << ", " << n << " leaves";
  }
}

TEST(TransportBalance, BalancedColumnsEqualTheRowSumsAndRowsStay) {
  RadiosityOptions plain, balanced;
  plain.balance_columns = false;
  RadiositySummary summary;
  StatusOr<RadiositySolution> a = SolveRadiosity(LitBox(0.9, false), plain, nullptr);
  StatusOr<RadiositySolution> b = SolveRadiosity(LitBox(0.9, false), balanced, &summary);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(summary.columns_balanced) << summary.FullReport();
  EXPECT_LE(summary.balance_error, 1e-6);
  const TransportOperator& t = b->transport();
  const int n = t.leaf_count();
  Eigen::VectorXd rows_plain, rows_balanced;
  a->transport().Apply(Eigen::VectorXd::Ones(n), &rows_plain);
  t.Apply(Eigen::VectorXd::Ones(n), &rows_balanced);
  // Same hierarchy (balancing happens after refinement): rows unchanged,
  // columns now equal to them, where before they were not.
  ASSERT_EQ(a->transport().leaf_count(), n);
  EXPECT_LT((rows_balanced - rows_plain).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::VectorXd before = a->transport().ColumnSums(), after = t.ColumnSums();
  const double error_before = (before - rows_plain).cwiseQuotient(rows_plain).cwiseAbs().maxCoeff();
  const double error_after = (after - rows_plain).cwiseQuotient(rows_plain).cwiseAbs().maxCoeff();
  std::printf(
      "[ numbers  ] closed box: %d leaves, worst column-sum error %.3g unbalanced, "
      "%.3g balanced (%d iterations)\n",
      n, error_before, error_after, summary.balance_iterations);
  EXPECT_LT(error_after, 1e-6);
  EXPECT_GT(error_before, 1e-4);  // There was something to correct.
}

TEST(TransportBalance, ClosedBoxConservesEnergyToTheSolverTolerance) {
  for (const double rho : {0.5, 0.9, 0.99}) {
    RadiosityOptions plain, balanced;
    plain.balance_columns = false;
    balanced.tolerance_relative = 1e-10;
    RadiositySummary summary;
    StatusOr<RadiositySolution> a = SolveRadiosity(LitBox(rho, false), plain, nullptr);
    StatusOr<RadiositySolution> b = SolveRadiosity(LitBox(rho, false), balanced, &summary);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(summary.columns_balanced);
    std::printf(
        "[ numbers  ] closed box rho=%g, default threshold: energy error %.3g "
        "unbalanced, %.3g balanced\n",
        rho, RelativeEnergyError(*a), RelativeEnergyError(*b));
    // The linear solve's tolerance, amplified by 1 / (1 - rho).
    EXPECT_LT(std::abs(RelativeEnergyError(*b)), 1e-10 / (1.0 - rho) * 10.0) << "rho " << rho;
  }
}

TEST(TransportBalance, FallsBackToRowNormalisationInTheFurnishedRoom) {
  // The default conference room: visibility estimated per link is not
  // reciprocal between differently refined links (row sums range from 0.1
  // to 1.9), so balancing cannot converge within bounded factors and the
  // operator must be exactly the row-normalised one.
  StatusOr<Scene> scene =
      ReadGltfScene(std::string(RADIOPT_TESTDATA_DIR) + "/default/conference_room.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  RadiosityOptions plain, balanced;
  plain.balance_columns = false;
  RadiositySummary summary;
  StatusOr<RadiositySolution> a = SolveRadiosity(*scene, plain, nullptr);
  StatusOr<RadiositySolution> b = SolveRadiosity(*scene, balanced, &summary);
  ASSERT_TRUE(a.ok() && b.ok());
  std::printf(
      "[ numbers  ] conference room: balanced=%d after %d iterations (column error %.3g); "
      "energy error %.3g\n",
      summary.columns_balanced, summary.balance_iterations, summary.balance_error,
      RelativeEnergyError(*b));
  EXPECT_FALSE(summary.columns_balanced);
  EXPECT_EQ(b->transport().source_scale(), Eigen::VectorXd::Ones(b->transport().leaf_count()));
  EXPECT_EQ(b->transport().normalization(), a->transport().normalization());
  EXPECT_EQ(b->AbsorbedFluxLm(), a->AbsorbedFluxLm());
}

}  // namespace
}  // namespace radiopt
