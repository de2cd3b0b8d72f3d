// Clustered refinement (hierarchy/cluster_tree.h) against analytic answers on
// a closed box of many input triangles, where clusters carry part of the
// light.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "radiopt/hierarchy/analytic_form_factors.h"
#include "radiopt/solve/internal/test_box.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// The unit box with each face cut into k × k quads (12 k² triangles), every
// face (or only the floor, with `floor_only`) emitting 1 lm/m², all with
// reflectance ρ.
Scene SubdividedFurnace(int k, double rho, bool floor_only = false) {
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(rho), Rgb::Constant(1.0 / kPi));
  const int dark = b.AddMaterial("wall", Rgb::Constant(rho));
  for (const BoxFace& f : InwardBoxFaces(Vec3(1, 1, 1))) {
    std::vector<Triangle> triangles;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        const Vec3 a =
            f.o + f.u * (static_cast<double>(i) / k) + f.v * (static_cast<double>(j) / k);
        const Vec3 du = f.u / k, dv = f.v / k;
        triangles.push_back({a, a + du, a + du + dv});
        triangles.push_back({a, a + du + dv, a + dv});
      }
    }
    b.AddSurface(f.name, floor_only && f.name != "Floor" ? dark : m, std::move(triangles));
  }
  return *std::move(b).Build();
}

// Both algorithms on the furnace: every leaf must reach E / (1 - ρ). With
// clustering, that needs each leaf's row to sum to exactly 1, which the row
// normalisation's exact view of the cluster links' sources provides
// (solve/transport.h); their Monte Carlo estimates alone put leaves at
// -3.7 % .. +5.2 % for ρ = 0.5.
StatusOr<RadiositySolution> SolveFurnace(double rho, bool clustering, RadiositySummary* summary,
                                         bool floor_only = false) {
  RadiosityOptions options;
  options.tolerance_relative = 1e-9;
  options.refinement.clustering = clustering;
  return SolveRadiosity(SubdividedFurnace(8, rho, floor_only), options, summary);
}

void ExpectFurnace(double rho, bool clustering) {
  const double expected = 1.0 / (1.0 - rho);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveFurnace(rho, clustering, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_EQ(summary.outcome, SolveOutcome::kConverged) << summary.FullReport();
  if (clustering) {
    // Else the test would not exercise the cluster transport.
    EXPECT_GT(summary.cluster_links, 0) << summary.FullReport();
    EXPECT_GT(summary.clusters, 0);
  } else {
    EXPECT_EQ(summary.cluster_links, 0);
  }
  const Eigen::VectorXd b = solution->leaf_radiosity().col(0);
  EXPECT_NEAR(b.minCoeff(), expected, 1e-3 * expected)
      << "rho " << rho << " clustering " << clustering << "\n"
      << summary.FullReport();
  EXPECT_NEAR(b.maxCoeff(), expected, 1e-3 * expected)
      << "rho " << rho << " clustering " << clustering << "\n"
      << summary.FullReport();
}

class ClusteredFurnaceTest : public ::testing::TestWithParam<double> {};

TEST_P(ClusteredFurnaceTest, UnclusteredManyTrianglesReachEOverOneMinusRho) {
  ExpectFurnace(GetParam(), /*clustering=*/false);
}

TEST_P(ClusteredFurnaceTest, ClusteredManyTrianglesReachEOverOneMinusRho) {
  ExpectFurnace(GetParam(), /*clustering=*/true);
}

INSTANTIATE_TEST_SUITE_P(Reflectances, ClusteredFurnaceTest, ::testing::Values(0.5, 0.99));

// Clustered, the furnace conserves what the links carry: the area-weighted
// mean radiosity (every leaf of a unit box) stays near E / (1 - ρ) even
// where single leaves do not. Clustering is the default.
TEST(ClusteredRadiosity, FurnaceMeanAndDefaultOn) {
  EXPECT_TRUE(RefinementOptions().clustering);
  const double rho = 0.5, expected = 1.0 / (1.0 - rho);
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveFurnace(rho, /*clustering=*/true, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_GT(summary.cluster_links, 0) << summary.FullReport();
  double flux = 0.0, area = 0.0;
  const std::vector<int>& leaves = solution->transport().leaves();
  for (size_t k = 0; k < leaves.size(); ++k) {
    const double a = solution->forest()[leaves[k]].area_m2;
    flux += a * solution->leaf_radiosity()(static_cast<int>(k), 0);
    area += a;
  }
  EXPECT_NEAR(flux / area, expected, 0.01 * expected) << summary.FullReport();
}

// The transport's row sums, K 1: in a closed, unoccluded box every leaf sees
// exactly all of it, clustered or not.
TEST(ClusteredRadiosity, EveryLeafRowSumsToOneInAClosedBox) {
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveFurnace(0.5, /*clustering=*/true, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_GT(summary.cluster_links, 0);
  const TransportOperator& transport = solution->transport();
  EXPECT_GT(transport.cluster_view_form_factors(), 0);
  Eigen::VectorXd rows;
  transport.Apply(Eigen::VectorXd::Ones(transport.leaf_count()), &rows);
  EXPECT_NEAR(rows.minCoeff(), 1.0, 1e-9) << summary.FullReport();
  EXPECT_NEAR(rows.maxCoeff(), 1.0, 1e-9) << summary.FullReport();
}

// Energy: with only the floor emitting, a closed box absorbs what it emits,
// Σ A (1 - ρ) H = Σ A E with H = (B - E) / ρ, which needs the columns right
// (column balancing, converging only on reciprocal cluster coefficients).
TEST(ClusteredRadiosity, ClosedBoxWithOneEmittingFaceAbsorbsWhatItEmits) {
  const double rho = 0.9;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution =
      SolveFurnace(rho, /*clustering=*/true, &summary, /*floor_only=*/true);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_GT(summary.cluster_links, 0);
  double emitted = 0.0, absorbed = 0.0;
  const std::vector<int>& leaves = solution->transport().leaves();
  for (size_t k = 0; k < leaves.size(); ++k) {
    const Element& e = solution->forest()[leaves[k]];
    const double emission = solution->scene().surfaces[e.surface].name == "Floor" ? 1.0 : 0.0;
    const double b = solution->leaf_radiosity()(static_cast<int>(k), 0);
    emitted += e.area_m2 * emission;
    absorbed += e.area_m2 * (1.0 - rho) * (b - emission) / rho;
  }
  EXPECT_NEAR(emitted, 1.0, 1e-12);
  EXPECT_TRUE(solution->transport().balanced()) << summary.FullReport();
  EXPECT_NEAR(absorbed / emitted, 1.0, 1e-4) << summary.FullReport();
}

// Triangles of the parallelogram o + [0, 1] u + [0, 1] v cut into nu × nv
// quads, fronts along u × v.
std::vector<Triangle> TriangleGrid(const Vec3& o, const Vec3& u, const Vec3& v, int nu, int nv) {
  std::vector<Triangle> triangles;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const Vec3 a = o + u * (static_cast<double>(i) / nu) + v * (static_cast<double>(j) / nv);
      const Vec3 du = u / nu, dv = v / nv;
      triangles.push_back({a, a + du, a + du + dv});
      triangles.push_back({a, a + du + dv, a + dv});
    }
  }
  return triangles;
}

// Every leaf's row sums to 1, as in the closed box above, in a long closed corridor (6 × 1 × 0.5 m,
// 32 triangles a face), whose clusters take faces of every orientation, with non-flat clusters at
// the default factor. Rows summed to 0.9945 when pairs whose bound was 0 only because their
// source's estimate was (a dark source is not one that cannot be seen) were dropped. (At factor 1
// they still sum to 0.99998: pairs none of whose 16 samples face each other are dropped; see
// EstimateClusterLinks.)
TEST(ClusteredRadiosity, EveryLeafRowSumsToOneInAClosedCorridorWithNonFlatClusters) {
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(0.999), Rgb::Constant(1.0 / kPi));
  for (const BoxFace& f : InwardBoxFaces(Vec3(6.0, 1.0, 0.5)))
    b.AddSurface(f.name, m, TriangleGrid(f.o, f.u, f.v, 4, 4));
  const Scene scene = *std::move(b).Build();
  RadiosityOptions options;
  options.tolerance_relative = 1e-10;
  options.refinement.clustering = true;
  options.refinement.cluster_source_error_factor = 0.01;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, &summary);
  ASSERT_TRUE(solution.ok()) << solution.status();
  ASSERT_GT(summary.cluster_links, 0) << summary.FullReport();
  const TransportOperator& transport = solution->transport();
  Eigen::VectorXd rows;
  transport.Apply(Eigen::VectorXd::Ones(transport.leaf_count()), &rows);
  EXPECT_NEAR(rows.minCoeff(), 1.0, 1e-9) << summary.FullReport();
  EXPECT_NEAR(rows.maxCoeff(), 1.0, 1e-9) << summary.FullReport();
}

// Per surface, the flux its leaves receive (lm), on a black scene whose
// emitting surfaces radiate 1 lm in all, solved with clustering at BF 0.05.
struct ReceivedFlux {
  std::map<std::string, double> lm;
  double threshold_lm = 0.0;
  int64_t cluster_links = 0;
};

struct BlackSurface {
  std::string name;
  bool emitting = false;
  std::vector<Triangle> triangles;
};

ReceivedFlux SolveBlackScene(std::vector<BlackSurface> surfaces,
                             double cluster_source_error_factor) {
  SceneBuilder b;
  const int lit = b.AddMaterial("lit", Rgb::Constant(0.0), Rgb::Constant(1.0 / kPi));
  const int black = b.AddMaterial("black", Rgb::Constant(0.0));
  for (BlackSurface& s : surfaces)
    b.AddSurface(s.name, s.emitting ? lit : black, std::move(s.triangles));
  RadiosityOptions options;
  options.refinement.clustering = true;
  options.refinement.bf_threshold_relative = 0.05;
  options.refinement.cluster_source_error_factor = cluster_source_error_factor;
  RadiositySummary summary;
  StatusOr<RadiositySolution> solution = SolveRadiosity(*std::move(b).Build(), options, &summary);
  EXPECT_TRUE(solution.ok()) << solution.status();
  ReceivedFlux result;
  if (!solution.ok()) return result;
  const std::vector<int>& leaves = solution->transport().leaves();
  for (size_t k = 0; k < leaves.size(); ++k) {
    const Element& e = solution->forest()[leaves[k]];
    result.lm[solution->scene().surfaces[e.surface].name] +=
        e.area_m2 * solution->leaf_irradiance()(static_cast<int>(k), 0);
  }
  // The radiated flux is the emitted 1 lm (all black).
  result.threshold_lm = options.refinement.bf_threshold_relative * 1.0;
  result.cluster_links = summary.cluster_links;
  return result;
}

// A cluster of two unit faces at right angles, lit unevenly: "Lit" (x = 0,
// facing +x, exitance 1 lm/m²) and "Dark" (y = 0, facing −y, black), and a
// unit "Receiver" 6 m along +x facing them, which sees only Lit: directly
// opposed unit squares, H = E F with F from Howell's C-11. All black, so
// the receiver's irradiance is its direct view of Lit. The cluster tree
// holds the L (16 triangles) and the receiver (16) apart; the L is not
// flat, and the link Receiver <- L passes the flux bound (about 0.026 lm
// against 0.05 lm), so only the bound on the error of sending the L's mean
// radiosity (0.5 lm/m², half of what the receiver sees) keeps it apart.
ReceivedFlux SolveRightAngle(double cluster_source_error_factor) {
  return SolveBlackScene(
      {{"Lit", true, TriangleGrid(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), 2, 2)},
       {"Dark", false, TriangleGrid(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 2, 2)},
       {"Receiver", false, TriangleGrid(Vec3(6, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0), 4, 2)}},
      cluster_source_error_factor);
}

// The mean of a cluster whose faces point different ways is not what a
// receiver in one face's direction sees: sent as it is (factor 1, the flux
// bound alone), the receiver gets half its light, more than the bound's
// promise of 0.01 × the threshold; with the error bound at 0.01 (the
// default) it meets that promise, and so do flat clusters only (0).
TEST(ClusteredRadiosity, NonFlatSourceMeanIsSentOnlyWhereItsErrorIsBounded) {
  EXPECT_EQ(RefinementOptions().cluster_source_error_factor, 0.01);
  const double expected_lm = ParallelRectanglesFormFactor(1, 1, 6);
  constexpr double kFactor = 0.01;
  ReceivedFlux mean = SolveRightAngle(1.0);
  EXPECT_GT(mean.cluster_links, 0);
  EXPECT_GT(std::abs(mean.lm["Receiver"] - expected_lm), kFactor * mean.threshold_lm)
      << "received " << mean.lm["Receiver"] << " lm, expected " << expected_lm;
  for (const double factor : {kFactor, 0.0}) {
    ReceivedFlux bounded = SolveRightAngle(factor);
    EXPECT_GT(bounded.cluster_links, 0) << factor;
    EXPECT_NEAR(bounded.lm["Receiver"], expected_lm, kFactor * bounded.threshold_lm)
        << "factor " << factor;
  }
  RefinementOptions bad;
  bad.cluster_source_error_factor = 1.5;
  EXPECT_FALSE(bad.Validate().ok());
}

// The receiver side: a cluster of two unit faces at right angles, "Front"
// (x = 0, facing +x) and "Side" (y = 0, facing −y), and a unit emitting
// "Source" 6 m along +x facing them (exitance 1 lm/m²), all black. Front
// sees Source (directly opposed unit squares, Howell's C-11); Side lies in
// the plane of Source's edge, facing away, and sees none of it. The link
// L <- Source passes the flux bound; if the L takes it as one receiver,
// its mean irradiance is pushed to both faces alike and Side gets half of
// what the L receives, wrong by more than 0.01 × the threshold; only the
// bound on the push's error ("Non-flat receivers", hierarchy/links.h)
// splits it.
ReceivedFlux SolveReceivingL(double cluster_source_error_factor) {
  return SolveBlackScene(
      {{"Front", false, TriangleGrid(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), 2, 2)},
       {"Side", false, TriangleGrid(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), 2, 2)},
       {"Source", true, TriangleGrid(Vec3(6, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0), 4, 2)}},
      cluster_source_error_factor);
}

TEST(ClusteredRadiosity, NonFlatReceiverTakesItsMeanOnlyWhereItsErrorIsBounded) {
  const double expected_lm = ParallelRectanglesFormFactor(1, 1, 6);
  constexpr double kFactor = 0.01;
  ReceivedFlux mean = SolveReceivingL(1.0);
  EXPECT_GT(mean.cluster_links, 0);
  EXPECT_GT(mean.lm["Side"], kFactor * mean.threshold_lm)
      << "Side received " << mean.lm["Side"] << " lm, expected 0";
  for (const double factor : {kFactor, 0.0}) {
    ReceivedFlux bounded = SolveReceivingL(factor);
    EXPECT_GT(bounded.cluster_links, 0) << factor;
    EXPECT_NEAR(bounded.lm["Side"], 0.0, kFactor * bounded.threshold_lm) << "factor " << factor;
    EXPECT_NEAR(bounded.lm["Front"], expected_lm, kFactor * bounded.threshold_lm)
        << "factor " << factor;
  }
}

// The clustered solve's parallel phases (cluster links' estimates, the row
// normalisation's exact cluster views, the gathering) write disjoint outputs
// in a fixed order, so one and two threads give the same bits; the furnace's
// 768 triangles are enough for every ParallelFor to split, and its cluster
// links include non-flat sources and receivers at error factor 0.01.
TEST(ClusteredRadiosity, SameAnswerWithOneAndTwoThreads) {
  RadiosityOptions one;
  one.tolerance_relative = 1e-9;
  one.refinement.clustering = true;
  one.refinement.cluster_source_error_factor = 0.01;
  RadiosityOptions two = one;
  one.threads = 1;
  two.threads = 2;
  RadiositySummary summary_one, summary_two;
  StatusOr<RadiositySolution> a = SolveRadiosity(SubdividedFurnace(8, 0.5), one, &summary_one);
  StatusOr<RadiositySolution> b = SolveRadiosity(SubdividedFurnace(8, 0.5), two, &summary_two);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_GT(summary_one.cluster_links, 0) << summary_one.FullReport();
  EXPECT_EQ(summary_one.links, summary_two.links);
  EXPECT_EQ(summary_one.cluster_links, summary_two.cluster_links);
  ASSERT_EQ(a->leaf_radiosity().rows(), b->leaf_radiosity().rows());
  ASSERT_EQ(a->leaf_radiosity().cols(), b->leaf_radiosity().cols());
  EXPECT_EQ((a->leaf_radiosity() - b->leaf_radiosity()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a->leaf_irradiance() - b->leaf_irradiance()).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ClusteredRadiosity, MaxLinksIsReportedInTheSummary) {
  RadiosityOptions options;
  options.refinement.clustering = true;
  RadiositySummary free;
  ASSERT_TRUE(SolveRadiosity(SubdividedFurnace(8, 0.5), options, &free).ok());
  EXPECT_FALSE(free.link_budget_reached);
  options.refinement.max_links = free.links / 2;
  RadiositySummary capped;
  StatusOr<RadiositySolution> solution =
      SolveRadiosity(SubdividedFurnace(8, 0.5), options, &capped);
  ASSERT_TRUE(solution.ok()) << solution.status();
  EXPECT_TRUE(capped.link_budget_reached) << capped.FullReport();
  EXPECT_LE(capped.links, options.refinement.max_links) << capped.FullReport();
  EXPECT_NE(capped.BriefReport().find("link budget reached"), std::string::npos);
  EXPECT_NE(capped.FullReport().find("link budget reached yes"), std::string::npos);
  options.refinement.max_links = -1;
  EXPECT_FALSE(SolveRadiosity(SubdividedFurnace(1, 0.5), options, nullptr).ok());
}

}  // namespace
}  // namespace radiopt
