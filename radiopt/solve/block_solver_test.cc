#include "radiopt/solve/block_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "radiopt/solve/radiosity.h"

namespace radiopt {
namespace {

// A grey room with a block in it, solved.
StatusOr<RadiositySolution> SolvedRoomWithBlock(double reflectance) {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb::Constant(reflectance), Rgb::Constant(1.0 / kPi));
  b.AddBox("room", m, Vec3(0, 0, 0), Vec3(3, 2, 2), /*inward=*/true);
  b.AddBox("block", m, Vec3(1, 0.01, 0.5), Vec3(1.5, 0.8, 1.2), /*inward=*/false);
  return SolveRadiosity(*std::move(b).Build(), RadiosityOptions(), nullptr);
}

TEST(BlockSolver, MatchesSingleSolvesAndSharesTraversals) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.8);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  const Eigen::VectorXd rho = Eigen::VectorXd::Constant(n, 0.8);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, 4).cwiseAbs();
  rhs.col(2).setZero();  // A zero right-hand side stays zero.
  Eigen::MatrixXd x;
  const BlockSolveResult result = SolveTransportSystems(t, rho, rhs, 1e-10, 500, &x);
  EXPECT_TRUE(result.converged);
  EXPECT_LT(result.worst_relative_residual, 1e-9);
  EXPECT_EQ(result.traversals, 2 * result.iterations + 2);
  for (int j = 0; j < 4; ++j) {
    Eigen::VectorXd single = Eigen::VectorXd::Zero(n);
    double residual = 0.0;
    const int single_iterations =
        SolveTransportSystem(t, rho, rhs.col(j), 1e-12, 500, &single, &residual);
    EXPECT_LT(single_iterations, 500) << "column " << j;
    EXPECT_LE(residual, 1e-12) << "column " << j;
    const double scale = std::max(single.norm(), 1e-300);
    EXPECT_LT((x.col(j) - single).norm() / (j == 2 ? 1.0 : scale), 1e-8) << "column " << j;
  }
  // ApplyMulti agrees with Apply column by column.
  Eigen::MatrixXd multi;
  t.ApplyMulti(rhs, &multi);
  for (int j = 0; j < 4; ++j) {
    Eigen::VectorXd one;
    t.Apply(rhs.col(j), &one);
    EXPECT_LT((multi.col(j) - one).norm(), 1e-12 * std::max(1.0, one.norm()));
  }
  // A warm start at the answer needs no iteration.
  const BlockSolveResult again = SolveTransportSystems(t, rho, rhs, 1e-8, 500, &x);
  EXPECT_EQ(again.iterations, 0);
}

// A column's iterations depend on it alone: solved in a block of 20 (three
// groups, on two threads, some columns restarting from a warm start) it
// is the same to the bit as solved by itself, X and K X.
TEST(BlockSolver, EachColumnIsSolvedAsIfAlone) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.8);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  constexpr int kColumns = 20;
  Eigen::MatrixXd rho(n, 2);
  rho.col(0).setConstant(0.8);
  rho.col(1) = 0.5 * (Eigen::VectorXd::Random(n).array() + 1.0);
  std::vector<int> rho_column(kColumns);
  for (int j = 0; j < kColumns; ++j) rho_column[j] = j % 2;
  const Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, kColumns).cwiseAbs();
  for (int threads : {1, 2}) {
    // A warm start: the half-converged answer of a loose solve.
    Eigen::MatrixXd x, kx;
    ASSERT_TRUE(
        SolveTransportSystems(t, rho, rho_column, rhs, 1e-3, 500, &x, threads, &kx).converged);
    const Eigen::MatrixXd x_start = x, kx_start = kx;
    const BlockSolveResult block =
        SolveTransportSystems(t, rho, rho_column, rhs, 1e-9, 500, &x, threads, &kx);
    ASSERT_TRUE(block.converged);
    ASSERT_EQ(block.relative_residuals.size(), static_cast<size_t>(kColumns));
    int most_iterations = 0;
    for (int j = 0; j < kColumns; ++j) {
      Eigen::MatrixXd x_one = x_start.col(j), kx_one = kx_start.col(j);
      const BlockSolveResult one = SolveTransportSystems(t, rho, {rho_column[j]}, rhs.col(j), 1e-9,
                                                         500, &x_one, /*threads=*/1, &kx_one);
      most_iterations = std::max(most_iterations, one.iterations);
      EXPECT_EQ(one.relative_residuals[0], block.relative_residuals[j]) << "column " << j;
      EXPECT_TRUE((x_one.col(0).array() == x.col(j).array()).all())
          << threads << " threads, column " << j;
      EXPECT_TRUE((kx_one.col(0).array() == kx.col(j).array()).all())
          << threads << " threads, column " << j;
    }
    EXPECT_EQ(block.iterations, most_iterations);
  }
}

// The block is solved in groups of columns, and the answer must not
// depend on that: when any column iterates, K X on exit is the final
// traversal's for every column, also for a group whose start met the
// tolerance with a K X handed in that is K of its start only to rounding.
TEST(BlockSolver, KTimesXIsTheFinalTraversalsInEveryGroupWhenAnyColumnIterates) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.7);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  constexpr int kColumns = 20;
  const Eigen::VectorXd rho = Eigen::VectorXd::Constant(n, 0.7);
  const Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, kColumns).cwiseAbs();
  // The first group's columns start at their answer with a K X off by
  // rounding; the others start at zero.
  Eigen::MatrixXd x, kx;
  ASSERT_TRUE(SolveTransportSystems(t, Eigen::MatrixXd(rho), std::vector<int>(kColumns, 0), rhs,
                                    1e-12, 500, &x, 2, &kx)
                  .converged);
  const int group = TransportOperator::kColumnTile;
  kx.leftCols(group) *= 1.0 + 1e-15;
  x.rightCols(kColumns - group).setZero();
  kx.rightCols(kColumns - group).setZero();
  const BlockSolveResult result = SolveTransportSystems(
      t, Eigen::MatrixXd(rho), std::vector<int>(kColumns, 0), rhs, 1e-9, 500, &x, 2, &kx);
  ASSERT_TRUE(result.converged);
  ASSERT_GT(result.iterations, 0);
  Eigen::MatrixXd fresh;
  t.ApplyMulti(x, &fresh);
  EXPECT_TRUE((kx.array() == fresh.array()).all());
}

// ApplyMulti runs tiles of 8 columns and a last tile of at most 4 columns
// 4 wide: every width and remainder agrees with Apply column by column.
TEST(TransportOperator, ApplyMultiAgreesWithApplyForEveryTileWidth) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.6);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  for (int m : {1, 3, 4, 5, 7, 8, 9, 12, 13, 17}) {
    const Eigen::MatrixXd x = Eigen::MatrixXd::Random(n, m).cwiseAbs();
    Eigen::MatrixXd multi;
    t.ApplyMulti(x, &multi);
    ASSERT_EQ(multi.cols(), m);
    for (int j = 0; j < m; ++j) {
      Eigen::VectorXd one;
      t.Apply(x.col(j), &one);
      EXPECT_LT((multi.col(j) - one).norm(), 1e-12 * std::max(1.0, one.norm()))
          << m << " columns, column " << j;
    }
  }
}

// With `kx` the solver returns K X, and a warm start handed X and K X
// takes the same iterations to the same answer as one that traverses for
// K X itself, with one traversal fewer.
TEST(BlockSolver, ReturnsAndReusesKTimesX) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.7);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  // Two reflectance columns, as the colour channels of an influence block.
  Eigen::MatrixXd rho(n, 2);
  rho.col(0).setConstant(0.7);
  rho.col(1).setConstant(0.4);
  const std::vector<int> rho_column = {0, 1, 0};
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, 3).cwiseAbs();
  Eigen::MatrixXd x, kx;
  const BlockSolveResult first =
      SolveTransportSystems(t, rho, rho_column, rhs, 1e-6, 500, &x, 1, &kx);
  ASSERT_TRUE(first.converged);
  Eigen::MatrixXd expected;
  t.ApplyMulti(x, &expected);
  ASSERT_EQ(kx.rows(), n);
  ASSERT_EQ(kx.cols(), 3);
  EXPECT_EQ((kx - expected).cwiseAbs().maxCoeff(), 0.0);
  // A nearby problem (changed reflectance and right-hand sides), from the
  // first answer: once with its K X, once without.
  rho.col(1).setConstant(0.45);
  rhs.col(0) *= 1.1;
  rhs.col(2).setZero();  // Zeroed, with its K X.
  Eigen::MatrixXd x_reused = x, kx_reused = kx, x_fresh = x;
  const BlockSolveResult reused =
      SolveTransportSystems(t, rho, rho_column, rhs, 1e-10, 500, &x_reused, 1, &kx_reused);
  const BlockSolveResult fresh =
      SolveTransportSystems(t, rho, rho_column, rhs, 1e-10, 500, &x_fresh, 1);
  EXPECT_TRUE(reused.converged);
  EXPECT_GT(reused.iterations, 0);
  EXPECT_EQ(reused.iterations, fresh.iterations);
  EXPECT_EQ(reused.traversals + 1, fresh.traversals);
  EXPECT_EQ((x_reused - x_fresh).cwiseAbs().maxCoeff(), 0.0);
  t.ApplyMulti(x_reused, &expected);
  EXPECT_EQ((kx_reused - expected).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(x_reused.col(2).cwiseAbs().maxCoeff(), 0.0);
  // A K X of the wrong shape is not used, and is returned right.
  Eigen::MatrixXd x_small = x, kx_small = Eigen::MatrixXd::Zero(n, 1);
  const BlockSolveResult resized =
      SolveTransportSystems(t, rho, rho_column, rhs, 1e-10, 500, &x_small, 1, &kx_small);
  EXPECT_EQ(resized.traversals, fresh.traversals);
  t.ApplyMulti(x_small, &expected);
  EXPECT_EQ((kx_small - expected).cwiseAbs().maxCoeff(), 0.0);
}

// Each column's reported residual is its own true one, a zero right-hand
// side is solved exactly, and the columns that converge first (their
// systems are easier) leave the block without changing the others' answers.
TEST(BlockSolver, ReportsEachColumnsTrueResidual) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.8);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  // Column 0 sees reflectance 0.1 (converges in a few iterations), the
  // others 0.8.
  Eigen::MatrixXd rho(n, 2);
  rho.col(0).setConstant(0.1);
  rho.col(1).setConstant(0.8);
  const std::vector<int> rho_column = {0, 1, 1, 1};
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, 4).cwiseAbs();
  rhs.col(3).setZero();
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(n, 4), kx;
  const BlockSolveResult result =
      SolveTransportSystems(t, rho, rho_column, rhs, 1e-9, 500, &x, 2, &kx);
  ASSERT_TRUE(result.converged);
  ASSERT_EQ(result.relative_residuals.size(), 4u);
  Eigen::MatrixXd k_of_x;
  t.ApplyMulti(x, &k_of_x);
  double worst = 0.0;
  for (int j = 0; j < 4; ++j) {
    const Eigen::VectorXd residual =
        rhs.col(j) - (x.col(j) - rho.col(rho_column[j]).cwiseProduct(k_of_x.col(j)));
    const double relative = j == 3 ? residual.norm() : residual.norm() / rhs.col(j).norm();
    EXPECT_NEAR(result.relative_residuals[j], relative, 1e-6 * std::max(relative, 1e-12))
        << "column " << j;
    EXPECT_LE(result.relative_residuals[j], 1e-8) << "column " << j;
    worst = std::max(worst, result.relative_residuals[j]);
  }
  EXPECT_EQ(result.worst_relative_residual, worst);
  EXPECT_EQ(x.col(3).cwiseAbs().maxCoeff(), 0.0);
  // Each column alone reaches the same answer.
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd single = Eigen::VectorXd::Zero(n);
    double residual = 0.0;
    const int iterations =
        SolveTransportSystem(t, rho.col(rho_column[j]), rhs.col(j), 1e-12, 500, &single, &residual);
    ASSERT_LE(residual, 1e-12) << "column " << j << " alone, after " << iterations << " iterations";
    EXPECT_LT((x.col(j) - single).norm(), 1e-7 * single.norm()) << "column " << j;
  }
}

// A family of nearby systems, as an optimiser's steps give: reflectance
// and right-hand sides change smoothly with t.
struct NearbySystems {
  Eigen::MatrixXd rho_at(double t) const {
    Eigen::MatrixXd rho(n, 2);
    rho.col(0).setConstant(0.6 + 0.05 * t);
    rho.col(1) = (0.3 + 0.04 * t * t) * Eigen::VectorXd::Ones(n) + 0.1 * variation;
    return rho;
  }
  Eigen::MatrixXd rhs_at(double t) const { return rhs0 + t * rhs1 + 0.1 * t * t * rhs2; }
  int n = 0;
  Eigen::VectorXd variation;
  Eigen::MatrixXd rhs0, rhs1, rhs2;
  std::vector<int> rho_column = {0, 1, 0, 1};
};

NearbySystems MakeNearbySystems(int n) {
  NearbySystems f;
  f.n = n;
  f.variation = Eigen::VectorXd::Random(n).cwiseAbs();
  f.rhs0 = Eigen::MatrixXd::Random(n, 4).cwiseAbs();
  f.rhs1 = Eigen::MatrixXd::Random(n, 4);
  f.rhs2 = Eigen::MatrixXd::Random(n, 4);
  return f;
}

// Each column's relative residual ‖rhs − (I − diag ρ K) x‖ / ‖rhs‖, with
// K x from a traversal (not from the warm start's own K x).
std::vector<double> TrueResiduals(const TransportOperator& t, const Eigen::MatrixXd& rho,
                                  const std::vector<int>& rho_column, const Eigen::MatrixXd& rhs,
                                  const Eigen::MatrixXd& x) {
  Eigen::MatrixXd kx;
  t.ApplyMulti(x, &kx);
  std::vector<double> out;
  for (int j = 0; j < rhs.cols(); ++j)
    out.push_back(
        (rhs.col(j) - (x.col(j) - rho.col(rho_column[j]).cwiseProduct(kx.col(j)))).norm() /
        rhs.col(j).norm());
  return out;
}

// Two systems on one reflectance, 0.8 everywhere.
struct TwoGreySystems {
  explicit TwoGreySystems(const TransportOperator& t)
      : n(t.leaf_count()), rho(Eigen::MatrixXd::Constant(n, 1, 0.8)) {}
  int n;
  Eigen::MatrixXd rho;
  std::vector<int> rho_column = {0, 0};
};

// A warm start's K X that is K of the start only to 1e-5 of the right-hand
// side (as WarmStartHistory's by linearity was, from nearly equal
// solutions): BiCGSTAB's recursive residual starts from the wrong residual
// and meets the tolerance while the true one stays at 1e-5. The solver
// restarts the column from its true residual and returns an answer that
// meets the tolerance.
TEST(BlockSolver, RestartsFromTheTrueResidualWhenTheGivenKXIsOff) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.8);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const TwoGreySystems g(t);
  const int n = g.n;
  const Eigen::MatrixXd& rho = g.rho;
  const std::vector<int>& rho_column = g.rho_column;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(n, 2).cwiseAbs();
  Eigen::MatrixXd x, kx;
  ASSERT_TRUE(SolveTransportSystems(t, rho, rho_column, rhs, 1e-8, 500, &x, 1, &kx).converged);
  // A nearby problem, from that answer, with column 1's K X off.
  rhs *= 1.05;
  rhs.col(1) += 0.1 * Eigen::VectorXd::Random(n).cwiseAbs();
  const Eigen::VectorXd error = Eigen::VectorXd::Random(n);
  kx.col(1) += (1e-5 * rhs.col(1).norm() / (0.8 * error.norm())) * error;
  const double tolerance = 1e-8;
  const BlockSolveResult result =
      SolveTransportSystems(t, rho, rho_column, rhs, tolerance, 500, &x, 1, &kx);
  const std::vector<double> truth = TrueResiduals(t, rho, rho_column, rhs, x);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LE(truth[j], tolerance) << "column " << j << " after " << result.iterations
                                   << " iterations, " << result.restarts << " restarts";
    EXPECT_NEAR(result.relative_residuals[j], truth[j], 1e-3 * tolerance) << "column " << j;
  }
  EXPECT_TRUE(result.converged);
  EXPECT_GE(result.restarts, 1);
  Eigen::MatrixXd expected;
  t.ApplyMulti(x, &expected);
  EXPECT_EQ((kx - expected).cwiseAbs().maxCoeff(), 0.0);
}

// A start 1e9 times larger than the answer: the recursive residual loses
// what rounding of the start's scale costs, ε ‖A‖ ‖x0‖ / ‖rhs‖ ≈ 1e-7,
// and meets the tolerance while the true residual does not. Both solvers
// restart from the true residual and meet it.
TEST(BlockSolver, AFarStartStillMeetsTheToleranceInTheTrueResidual) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.8);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const TwoGreySystems g(t);
  const Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(g.n, 2).cwiseAbs();
  const Eigen::MatrixXd far = 1e9 * Eigen::MatrixXd::Random(g.n, 2);
  const double tolerance = 1e-10;
  Eigen::MatrixXd x = far;
  const BlockSolveResult block =
      SolveTransportSystems(t, g.rho, g.rho_column, rhs, tolerance, 1000, &x);
  const std::vector<double> truth = TrueResiduals(t, g.rho, g.rho_column, rhs, x);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LE(truth[j], tolerance) << "block column " << j << ", " << block.restarts << " restarts";
    Eigen::VectorXd single = far.col(j);
    double residual = 0.0;
    const int iterations =
        SolveTransportSystem(t, g.rho.col(0), rhs.col(j), tolerance, 1000, &single, &residual);
    const std::vector<double> single_truth =
        TrueResiduals(t, g.rho, {0}, Eigen::MatrixXd(rhs.col(j)), Eigen::MatrixXd(single));
    EXPECT_LE(single_truth[0], tolerance)
        << "single column " << j << ", " << iterations << " iterations";
    EXPECT_NEAR(residual, single_truth[0], 1e-3 * tolerance);
  }
}

// From the solutions at t = 0, 0.1, 0.2 the least-residual start for t = 0.3 is
// far closer than the t = 2 solution alone, its K X is K of it (by
// linearity, to rounding), and the solve from it reaches the same answer in
// fewer iterations.
TEST(WarmStartHistory, PredictsANearbySystemsSolution) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.7);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const NearbySystems f = MakeNearbySystems(t.leaf_count());
  WarmStartHistory history(3);
  Eigen::MatrixXd x, kx;
  for (int step = 0; step < 3; ++step) {
    const double at = 0.1 * step;
    EXPECT_EQ(history.Improve(f.rho_at(at), f.rho_column, f.rhs_at(at), 1, &x, &kx),
              step < 2 ? 0 : 4)
        << "step " << step;  // Nothing before there are two solutions.
    const BlockSolveResult r =
        SolveTransportSystems(t, f.rho_at(at), f.rho_column, f.rhs_at(at), 1e-12, 500, &x, 1, &kx);
    ASSERT_TRUE(r.converged) << "step " << step;
    history.Record(x, kx);
  }
  EXPECT_EQ(history.size(), 3);
  const Eigen::MatrixXd rho = f.rho_at(0.3), rhs = f.rhs_at(0.3);
  const std::vector<double> plain = TrueResiduals(t, rho, f.rho_column, rhs, x);
  Eigen::MatrixXd x_plain = x, kx_plain = kx;
  EXPECT_EQ(history.Improve(rho, f.rho_column, rhs, 2, &x, &kx), 4);
  Eigen::MatrixXd expected_kx;
  t.ApplyMulti(x, &expected_kx);
  EXPECT_LT((kx - expected_kx).cwiseAbs().maxCoeff(), 1e-12 * expected_kx.cwiseAbs().maxCoeff());
  const std::vector<double> improved = TrueResiduals(t, rho, f.rho_column, rhs, x);
  for (int j = 0; j < 4; ++j)
    EXPECT_LT(improved[j], 0.1 * plain[j])
        << "column " << j << ": " << plain[j] << " -> " << improved[j];
  const BlockSolveResult from_plain =
      SolveTransportSystems(t, rho, f.rho_column, rhs, 1e-10, 500, &x_plain, 1, &kx_plain);
  const BlockSolveResult from_improved =
      SolveTransportSystems(t, rho, f.rho_column, rhs, 1e-10, 500, &x, 1, &kx);
  ASSERT_TRUE(from_plain.converged);
  ASSERT_TRUE(from_improved.converged);
  EXPECT_LT(from_improved.iterations, from_plain.iterations);
  for (int j = 0; j < 4; ++j)
    EXPECT_LT((x.col(j) - x_plain.col(j)).norm(), 1e-8 * x_plain.col(j).norm()) << "column " << j;
}

// Solutions of unrelated systems never make a start worse, and a block of
// another shape is no history.
TEST(WarmStartHistory, NeverRaisesTheResidualAndForgetsOtherShapes) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.7);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  const NearbySystems f = MakeNearbySystems(n);
  WarmStartHistory history(3);
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd noise = Eigen::MatrixXd::Random(n, 4);
    Eigen::MatrixXd k_noise;
    t.ApplyMulti(noise, &k_noise);
    history.Record(noise, k_noise);
  }
  Eigen::MatrixXd x, kx;
  ASSERT_TRUE(
      SolveTransportSystems(t, f.rho_at(0), f.rho_column, f.rhs_at(0), 1e-6, 500, &x, 1, &kx)
          .converged);
  history.Record(x, kx);
  const Eigen::MatrixXd rho = f.rho_at(0.5), rhs = f.rhs_at(0.5);
  const std::vector<double> before = TrueResiduals(t, rho, f.rho_column, rhs, x);
  history.Improve(rho, f.rho_column, rhs, 1, &x, &kx);
  const std::vector<double> after = TrueResiduals(t, rho, f.rho_column, rhs, x);
  for (int j = 0; j < 4; ++j) EXPECT_LE(after[j], before[j] * (1.0 + 1e-9)) << "column " << j;
  // Another shape clears the history: nothing to combine.
  Eigen::MatrixXd narrow = x.leftCols(2), k_narrow = kx.leftCols(2);
  history.Record(narrow, k_narrow);
  EXPECT_EQ(history.size(), 1);
  const Eigen::MatrixXd narrow_before = narrow;
  std::vector<int> narrow_rho = {0, 1};
  EXPECT_EQ(
      history.Improve(rho, narrow_rho, Eigen::MatrixXd(rhs.leftCols(2)), 1, &narrow, &k_narrow), 0);
  EXPECT_EQ((narrow - narrow_before).cwiseAbs().maxCoeff(), 0.0);
}

// Nearly equal solutions (a line search's repeated points) call for a
// combination with weight 1e10, whose K X by linearity would carry the
// traversals' rounding times 1e10: K X of 1e-6 relative error, more than
// the solves' tolerances. Whatever Improve returns, its K X is K of its X.
TEST(WarmStartHistory, KeepsKXExactWhenTheSolutionsNearlyCoincide) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.8);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const TwoGreySystems g(t);
  Eigen::MatrixXd x0, kx0;
  ASSERT_TRUE(SolveTransportSystems(t, g.rho, g.rho_column,
                                    Eigen::MatrixXd::Random(g.n, 2).cwiseAbs(), 1e-10, 500, &x0, 1,
                                    &kx0)
                  .converged);
  const int n = g.n;
  const Eigen::MatrixXd& rho = g.rho;
  const std::vector<int>& rho_column = g.rho_column;
  // x1 = x0 + d with ‖d‖ = 1e-12 ‖x0‖, each K X from its own traversal.
  Eigen::MatrixXd d = Eigen::MatrixXd::Random(n, 2);
  for (int j = 0; j < 2; ++j) d.col(j) *= 1e-12 * x0.col(j).norm() / d.col(j).norm();
  const Eigen::MatrixXd x1 = x0 + d;
  Eigen::MatrixXd kx1, kd;
  t.ApplyMulti(x1, &kx1);
  t.ApplyMulti(d, &kd);
  WarmStartHistory history(2);
  history.Record(x0, kx0);
  history.Record(x1, kx1);
  // The system whose solution is x1 + 1e10 d: the least residual start is
  // 1e10 times the recorded difference away.
  const double weight = 1e10;
  const Eigen::MatrixXd rhs =
      (x1 - rho.col(0).asDiagonal() * kx1) + weight * (d - rho.col(0).asDiagonal() * kd);
  Eigen::MatrixXd x = x1, kx = kx1;
  history.Improve(rho, rho_column, rhs, 1, &x, &kx);
  Eigen::MatrixXd expected;
  t.ApplyMulti(x, &expected);
  for (int j = 0; j < 2; ++j)
    EXPECT_LT((0.8 * (kx.col(j) - expected.col(j))).norm(), 1e-10 * rhs.col(j).norm())
        << "column " << j;
  const std::vector<double> before = TrueResiduals(t, rho, rho_column, rhs, x1);
  const std::vector<double> after = TrueResiduals(t, rho, rho_column, rhs, x);
  for (int j = 0; j < 2; ++j) EXPECT_LE(after[j], before[j] * (1.0 + 1e-9)) << "column " << j;
}

// ApplyMulti into the first columns of a larger block, in place, is
// ApplyMulti of those columns.
TEST(TransportOperator, ApplyMultiIntoLeadingColumnsOfABlock) {
  const StatusOr<RadiositySolution> solution = SolvedRoomWithBlock(0.5);
  ASSERT_TRUE(solution.ok()) << solution.status();
  const TransportOperator& t = solution->transport();
  const int n = t.leaf_count();
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(n, 11);
  Eigen::MatrixXd whole;
  t.ApplyMulti(Eigen::MatrixXd(x.leftCols(9)), &whole);
  Eigen::MatrixXd block = Eigen::MatrixXd::Constant(n, 11, 7.0);
  t.ApplyMulti(x.leftCols(9), block.leftCols(9));
  EXPECT_EQ((block.leftCols(9) - whole).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((block.rightCols(2).array() - 7.0).abs().maxCoeff(), 0.0);
}

TEST(TransportOperator, ApplyMultiIsTheSameOnTwoThreads) {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb::Constant(0.6), Rgb::Constant(1.0 / kPi));
  b.AddBox("room", m, Vec3(0, 0, 0), Vec3(3, 2, 2), /*inward=*/true);
  const Scene scene = *std::move(b).Build();
  RadiosityOptions one, two;
  two.threads = 2;
  StatusOr<RadiositySolution> a = SolveRadiosity(scene, one, nullptr);
  StatusOr<RadiositySolution> c = SolveRadiosity(scene, two, nullptr);
  ASSERT_TRUE(a.ok() && c.ok());
  const int n = a->transport().leaf_count();
  ASSERT_EQ(n, c->transport().leaf_count());
  // A lone tile (its rows shared), three tiles (two side by side, the
  // third's rows shared) and four (two and two).
  for (int columns : {5, 19, 32}) {
    const Eigen::MatrixXd x = Eigen::MatrixXd::Random(n, columns);
    Eigen::MatrixXd ha, hc;
    a->transport().ApplyMulti(x, &ha);
    c->transport().ApplyMulti(x, &hc);
    EXPECT_EQ((ha - hc).cwiseAbs().maxCoeff(), 0.0) << columns << " columns";
    EXPECT_GT(ha.cwiseAbs().maxCoeff(), 0.0) << columns << " columns";
  }
}

}  // namespace
}  // namespace radiopt
