// Column balancing of the transport operator (transport.h): the transpose is
// right, a balanced operator has its rows' sums in its columns, energy is
// conserved to the solver's tolerance in closed rooms, and where visibility
// is not reciprocal the operator falls back to row normalisation.
#include "radiopt/solve/transport.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/hierarchy/visibility.h"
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

namespace radiopt {
namespace {

// A unit emitter above a unit receiver, a plate 5 cm above the receiver's
// half x < 0.5 hiding it from the emitter. The receiver's roots link to the
// emitter with V ≈ 0.5; their leaves (two levels down) gather through those
// links. With leaf visibility the hidden leaves get nothing and the open ones
// the full unoccluded transfer; inherited, both would get about half.
TEST(TransportLeafVisibility, LeavesBehindAPlateGetTheirOwnVisibility) {
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Receiver", black, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  b.AddQuad("Emitter", black, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));
  b.AddQuad("Plate", black, Vec3(-0.5, 0.05, -0.5), Vec3(0, 0, 2), Vec3(1, 0, 0));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<std::unique_ptr<RayCaster>> caster =
      MakeEmbreeRayCaster(FlattenTriangles(*scene), TwinTriangles(*scene));
  ASSERT_TRUE(caster.ok()) << caster.status();
  ElementForest forest(*scene);
  // Roots 0, 1: receiver; 2, 3: emitter; 4, 5: plate.
  std::vector<Link> links;
  for (int r = 0; r < 2; ++r) {
    for (int s = 2; s < 4; ++s) {
      Link link;
      link.receiver = r;
      link.source = s;
      link.form_factor = TriangleToTriangleFormFactor(forest[r].triangle, forest[s].triangle, 3);
      link.visibility = static_cast<float>(VisibilityFraction(
          **caster, forest[r].triangle, r, forest[s].triangle, s, VisibilityOptions{}));
      EXPECT_GT(link.visibility, 0.2f);
      EXPECT_LT(link.visibility, 0.8f);
      links.push_back(link);
    }
  }
  for (int r = 0; r < 2; ++r) {
    const int first = forest.Subdivide(r);
    for (int c = 0; c < 4; ++c) forest.Subdivide(first + c);
  }
  double unoccluded[2] = {0.0, 0.0};
  for (const Link& link : links) unoccluded[link.receiver] += link.form_factor;

  for (const bool own : {false, true}) {
    LeafVisibilityOptions leaf_visibility;
    if (own) leaf_visibility.caster = caster->get();
    const TransportOperator t(forest, links, /*normalize_rows=*/false, 3, /*threads=*/1,
                              /*balance_columns=*/false, leaf_visibility);
    EXPECT_EQ(t.link_count(), 4);
    EXPECT_EQ(t.leaf_visibility_pairs() > 0, own);
    Eigen::VectorXd radiosity = Eigen::VectorXd::Zero(t.leaf_count()), irradiance;
    for (int k = 0; k < t.leaf_count(); ++k)
      if (forest.RootOf(t.leaves()[k]) >= 2 && forest.RootOf(t.leaves()[k]) < 4) radiosity[k] = 1;
    t.Apply(radiosity, &irradiance);
    int hidden = 0, open = 0;
    for (int k = 0; k < t.leaf_count(); ++k) {
      const Element& leaf = forest[t.leaves()[k]];
      const int root = forest.RootOf(t.leaves()[k]);
      if (root >= 2) continue;
      double lo = 1e9, hi = -1e9;
      for (int v = 0; v < 3; ++v) {
        lo = std::min(lo, leaf.triangle.vertex(v).x());
        hi = std::max(hi, leaf.triangle.vertex(v).x());
      }
      if (hi < 0.45) {
        ++hidden;
        if (own)
          EXPECT_NEAR(irradiance[k], 0.0, 1e-12) << "leaf " << k;
        else
          EXPECT_GT(irradiance[k], 0.2 * unoccluded[root]) << "leaf " << k;
      } else if (lo > 0.55) {
        ++open;
        if (own)
          EXPECT_NEAR(irradiance[k], unoccluded[root], 1e-9) << "leaf " << k;
        else
          EXPECT_LT(irradiance[k], 0.8 * unoccluded[root]) << "leaf " << k;
      }
    }
    EXPECT_GT(hidden, 4);
    EXPECT_GT(open, 4);
  }
}

// A furnished room in miniature, closed so that absorbed = emitted exactly:
// a 4 × 2.6 × 3 m room (ρ = 0.5), a closed block hanging 0.3 m below the
// ceiling and 0.1 m from wall x = 0 (a shelf, a hanging panel), and a narrow
// spot lighting the top of that wall beside the block, next to the
// wall–ceiling edge. The spot's bright spot lies on the visible part of
// elements the block partly hides from the floor and the ceiling.
Scene SpotByAnEdgeRoom() {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb::Constant(0.5));
  for (const BoxFace& f : InwardBoxFaces(Vec3(4, 2.6, 3))) b.AddQuad(f.name, wall, f.o, f.u, f.v);
  b.AddBox("Block", wall, Vec3(0.1, 1.6, 0.4), Vec3(0.6, 2.3, 1.6), /*inward=*/false);
  b.AddSpotLight("Spot", Vec3(2.0, 2.4, 1.9), Vec3(-2.0, 0.05, -0.1).normalized(), 60.0, 5000.0);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *std::move(scene);
}

TEST(TransportLeafVisibility, ClosedRoomWithASpotByAnEdgeConservesEnergy) {
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(SpotByAnEdgeRoom(), RadiosityOptions(), &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  std::printf("[ numbers  ] spot by an edge: absorbed/emitted %.5f, balanced %d, leaves %d\n",
              solution->AbsorbedFluxLm() / solution->scene().EmittedFluxLm(),
              summary.columns_balanced, summary.leaves);
  // The accuracy goal (README, "Truth suite"). Before the refinement took
  // F by reciprocity for pairs whose receiver points all lie behind the
  // source's plane, the room absorbed 0.986: the spot-lit wall's coarse
  // elements straddle the block top's plane, so their pair with it was
  // dropped and the bright leaves' rows summed to 0.90 of what they see.
  EXPECT_NEAR(RelativeEnergyError(*solution), 0.0, 3e-3) << summary.FullReport();
}

// A closed 4 × 2.6 × 3 m room (ρ = 0.5) with a 1 × 0.6 m panel hanging 2 cm
// below the ceiling (a ceiling lamp, closed) and a wide spot on the floor
// lighting the ceiling around it: the ceiling's elements that the panel
// covers in part are bright beside it and dark above it.
Scene PanelUnderACeilingRoom() {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb::Constant(0.5));
  for (const BoxFace& f : InwardBoxFaces(Vec3(4, 2.6, 3))) b.AddQuad(f.name, wall, f.o, f.u, f.v);
  b.AddBox("Panel", wall, Vec3(1.5, 2.55, 1.2), Vec3(2.5, 2.58, 1.8), /*inward=*/false);
  b.AddSpotLight("Spot", Vec3(2.2, 0.3, 1.4), Vec3(0.0, 1.0, 0.0), 20.0, 5000.0);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *std::move(scene);
}

TEST(TransportLeafVisibility, CeilingAboveAHangingPanelLosesLessWithNearOccluderSplits) {
  double error[2];
  for (const bool split : {false, true}) {
    RadiosityOptions options;
    options.refinement.near_occluder_bf_factor = split ? 0.05 : 0.0;
    RadiositySummary summary;
    StatusOr<RadiositySolution> solution =
        SolveRadiosity(PanelUnderACeilingRoom(), options, &summary);
    ASSERT_TRUE(solution.ok()) << solution.status();
    error[split] = RelativeEnergyError(*solution);
    std::printf(
        "[ numbers  ] panel under a ceiling, near-occluder splits %d: energy error %.5f, "
        "links %lld\n",
        split, error[split], static_cast<long long>(summary.links));
  }
  // The room is closed: absorbed = emitted. Without the splits it loses
  // 2.1 % (the ceiling beside the panel sends with the mean visibility of
  // elements the panel covers in part), with them at 0.05 0.9 % (at 0.1,
  // with the covered-fraction weight, 1.3 %; 1.1 % before it); the rest is in
  // leaves the spot's light refinement made 50x finer than the links reach
  // (README, "Truth suite"), so the goal of 0.3 % is not met yet.
  EXPECT_GT(std::abs(error[0]), 3e-3);  // The defect, beyond the goal.
  EXPECT_LT(std::abs(error[1]), 0.6 * std::abs(error[0]));
}

}  // namespace
}  // namespace radiopt
