// Many radiosity systems with one operator (solve/): the influence vectors
// of objective/ and every colour channel's solve share the link network K,
// so their BiCGSTAB iterations run in lockstep and each iteration applies K
// to a group's right-hand sides in one traversal of the links
// (TransportOperator::ApplyMulti). Each column keeps its own scalars
// (van der Vorst 1992) and its own reflectance (so the three colour
// channels' systems share one block), and stops when its own relative
// residual is met; converged columns leave the traversals. The per-column
// vector updates are fused (five passes over a column per iteration, in
// cache-sized chunks, instead of a dozen vector operations), and the
// traversals read the still-active columns in place.
//
// Groups: a block wider than one traversal tile (kColumnTile columns) is
// solved as groups of a tile's columns, each on one thread, the groups
// spread over the threads. A group's eight work vectors (6.6 MB on the
// default room) stay in the last-level cache, where the whole block's (42
// MB for the default goals' 51 columns) streamed from memory, and a group
// needs no barrier between its steps. A column's arithmetic is its own,
// so the answer is the same to the bit however the block is grouped
// (block_solver_test): a BlockSolve of the 51 columns from zero,
// radiosity_benchmark, 2 threads, 109–122 → 82–89 ms.
//
// A column is done when its true residual meets the tolerance, not only
// the recursive one BiCGSTAB updates: that drifts, and a warm start's K X
// (handed in, or WarmStartHistory's by linearity) is K of the start only
// to rounding, so the two can differ by more than the tolerance. After a
// pass has brought every recursive residual under it, the solver measures
// the true residuals in the traversal that gives K X at the answer, and
// restarts the columns that miss from their true residual (counted in
// `restarts`), within max_iterations in all.
//
// Thread safety: reentrant.
#ifndef RADIOPT_SOLVE_BLOCK_SOLVER_H_
#define RADIOPT_SOLVE_BLOCK_SOLVER_H_

#include <Eigen/Core>
#include <vector>

#include "radiopt/solve/transport.h"

namespace radiopt {

struct BlockSolveResult {
  int iterations = 0;  // Lockstep iterations (2 traversals each).
  int traversals = 0;  // Applications of K to the block (or its active columns).
  // Passes restarted from the true residual because a column's recursive
  // residual had met the tolerance and its true one had not.
  int restarts = 0;
  double worst_relative_residual = 0.0;
  // Per column: the true relative residual at the returned X (0 for a
  // zero right-hand side, whose X is 0), or, when the start already met
  // the tolerance, the one from the K X handed in.
  std::vector<double> relative_residuals;
  // Every column's relative residual <= tolerance_relative.
  bool converged = false;
};

// Solves (I - diag(rho) K) X = rhs column by column, starting from *x (same
// size as rhs; a size mismatch resets it to zero).
[[nodiscard]] BlockSolveResult SolveTransportSystems(const TransportOperator& transport,
                                                     const Eigen::VectorXd& rho,
                                                     const Eigen::MatrixXd& rhs,
                                                     double tolerance_relative, int max_iterations,
                                                     Eigen::MatrixXd* x);

// The same with one reflectance vector per column: column j solves with
// rho.col(rho_column[j]). `threads` share the per-column vector updates.
// With `kx`: on entry, if its shape is X's, it must hold K X at the start
// *x (it replaces the first traversal: a warm start from the previous
// solve's X and its K X, which do not depend on ρ or the right-hand side);
// on exit it holds K X at the returned *x (from the traversal that checks
// the true residual), e.g. for ∂H = K ∂B without another traversal. When
// every column's start meets the tolerance, nothing is traversed and kx
// stays as handed in; when any column iterates, every column's K X is the
// final traversal's.
[[nodiscard]] BlockSolveResult SolveTransportSystems(
    const TransportOperator& transport, const Eigen::MatrixXd& rho,
    const std::vector<int>& rho_column, const Eigen::MatrixXd& rhs, double tolerance_relative,
    int max_iterations, Eigen::MatrixXd* x, int threads = 1, Eigen::MatrixXd* kx = nullptr);

// Warm starts from earlier solves of nearby systems (an optimiser's line
// search and iterations): the solutions X_i of the last few solves are
// smooth in the design, so a combination of them predicts the next one far
// better than the last alone. Improve takes the latest solution X (and
// K X, as the last Record got them) and replaces them column by column by
// the point of least residual
//     min over γ of ‖rhs − (I − diag ρ K)(X + Σ_i γ_i (X − X_i))‖
// for the new ρ and right-hand side, X_i the earlier recorded solutions,
// with K of it by linearity from the recorded K X_i (no traversal). It
// only changes where the solve starts, never to a larger residual: the
// solve still converges to its own tolerance, so its answer is as accurate
// as before. Combinations with Σ|γ_i| > 1e6 are not used: the traversals'
// rounding in the K X_i grows with the weights, and nearly equal X_i (a
// line search's repeated points) call for weights of 1e10, whose K X is
// K of the new start only to 1e-6.
//
//   WarmStartHistory history;
//   history.Improve(rho, rho_column, rhs, threads, &x, &kx);  // x, kx: last solve's
//   SolveTransportSystems(transport, rho, rho_column, rhs, tol, max, &x, threads, &kx);
//   history.Record(x, kx, threads);
class WarmStartHistory {
 public:
  // Solutions kept (the latest included), 1..4: capacity − 1 directions.
  explicit WarmStartHistory(int capacity = 3) : capacity_(capacity) {}
  // Remembers a solve's X and K X (a block of another shape clears first),
  // copied column by column on `threads`.
  void Record(const Eigen::MatrixXd& x, const Eigen::MatrixXd& kx, int threads = 1);
  // See above. A no-op when *x, *kx or the history do not have rhs's shape.
  // Returns the number of columns whose start it moved.
  int Improve(const Eigen::MatrixXd& rho, const std::vector<int>& rho_column,
              const Eigen::MatrixXd& rhs, int threads, Eigen::MatrixXd* x,
              Eigen::MatrixXd* kx) const;
  void Clear() { entries_.clear(); }
  int size() const { return static_cast<int>(entries_.size()); }

 private:
  struct Entry {
    Eigen::MatrixXd x, kx;
  };
  int capacity_;
  std::vector<Entry> entries_;  // Oldest first.
};

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_BLOCK_SOLVER_H_
