#include "radiopt/solve/block_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "radiopt/base/parallel.h"

namespace radiopt {
namespace {

// The per-column vector updates run in chunks that stay in the L1 cache,
// so each fused step reads and writes a column once (and Eigen vectorises
// the chunk's arithmetic and dot products).
constexpr int kChunk = 256;

// Most solutions WarmStartHistory::Improve combines.
constexpr int kMaxHistory = 4;

// Largest Σ|γ_i| Improve uses. Its K X comes by linearity from traversals
// each exact only to rounding, ε ‖K X_i‖, and those errors are multiplied
// by the weights: nearly equal solutions (a line search's repeated points)
// drew weights of 3e10 and a K X off by 1e-6 of the right-hand side, ten
// times the influence tolerance, in the default optimisation. At 1e6 the
// error stays near 1e-10, a hundredth of the tightest tolerance.
constexpr double kMaxCombinationWeight = 1e6;

using Column = Eigen::Ref<Eigen::VectorXd>;
using ConstColumn = Eigen::Ref<const Eigen::VectorXd>;

// res = rhs − (x − ρ ∘ kx); returns res·res.
double Residual(ConstColumn rho, ConstColumn rhs, ConstColumn x, ConstColumn kx, Column res) {
  const Eigen::Index n = rhs.size();
  double rr = 0.0;
  for (Eigen::Index k = 0; k < n; k += kChunk) {
    const Eigen::Index len = std::min<Eigen::Index>(kChunk, n - k);
    auto out = res.segment(k, len);
    out = rhs.segment(k, len) -
          (x.segment(k, len) - rho.segment(k, len).cwiseProduct(kx.segment(k, len)));
    rr += out.squaredNorm();
  }
  return rr;
}

}  // namespace

BlockSolveResult SolveTransportSystems(const TransportOperator& transport,
                                       const Eigen::VectorXd& rho, const Eigen::MatrixXd& rhs,
                                       double tolerance_relative, int max_iterations,
                                       Eigen::MatrixXd* x) {
  return SolveTransportSystems(transport, Eigen::MatrixXd(rho), std::vector<int>(rhs.cols(), 0),
                               rhs, tolerance_relative, max_iterations, x);
}

namespace {

// A block of columns solved in lockstep (see the header): rhs, x and kx
// are the block's columns of the caller's matrices, rho_column their
// reflectance columns, rhs_norm their norms; kx null or of x's shape,
// holding K x on entry when kx_given. `threads` share the block's
// per-column work and traversals.
BlockSolveResult SolveColumnBlock(const TransportOperator& transport, const Eigen::MatrixXd& rho,
                                  const int* rho_column,
                                  const Eigen::Ref<const Eigen::MatrixXd>& rhs,
                                  double tolerance_relative, int max_iterations,
                                  const double* rhs_norm, Eigen::Ref<Eigen::MatrixXd> x,
                                  int threads, Eigen::Ref<Eigen::MatrixXd>* kx, bool kx_given) {
  BlockSolveResult result;
  const int n = static_cast<int>(rhs.rows());
  const int m = static_cast<int>(rhs.cols());
  // The iteration works on packed blocks: their first `a` columns are the
  // systems still iterating (column i solves system active[i]), which the
  // traversals read in place; a converged system's X is written back and
  // the last active column takes its place. Work blocks are kept per
  // thread: influence solves repeat with the same shape every optimiser
  // iteration, and fresh multi-megabyte blocks cost more in page faults
  // than the arithmetic; they only grow (the channels' block and the
  // influence groups alternate, 3 and 8 columns wide), and only the first
  // m columns are used. The pool threads below must see the caller's
  // blocks, not their own thread-local ones: bind references first and
  // capture those.
  thread_local Eigen::MatrixXd buffers[8];
  Eigen::MatrixXd &xa = buffers[0], &r = buffers[1], &r0 = buffers[2], &p = buffers[3],
                  &v = buffers[4], &s = buffers[5], &t = buffers[6], &k_out = buffers[7];
  for (Eigen::MatrixXd& b : buffers)
    if (b.rows() != n || b.cols() < m) b.resize(n, std::max(m, TransportOperator::kColumnTile));
  // Per packed column: its system, its scalars, and r0·r and r·r of its
  // current residual.
  std::vector<int> active(m);
  // Compaction's plan: per packed column, where its data comes from, and
  // the systems that leave with the packed column they leave from.
  std::vector<int> from(m), leaving_system(m), leaving_from(m);
  for (int i = 0; i < m; ++i) from[i] = i;
  std::vector<double> rho_old(m, 1.0), alpha(m, 1.0), omega(m, 1.0), r0_r(m), r_r(m);
  auto rho_of = [&](int system) { return rho.col(rho_column[system]); };
  auto relative = [&](int system, double norm) {
    return rhs_norm[system] > 0.0 ? norm / rhs_norm[system] : norm;
  };
  auto traverse = [&](const Eigen::Ref<const Eigen::MatrixXd>& in, int columns) {
    transport.ApplyMulti(in.leftCols(columns), k_out.leftCols(columns), threads);
    ++result.traversals;
  };
  // Column loops run on `threads`; each column's work depends on it alone.
  auto for_columns = [&](int columns, auto&& body) {
    ParallelFor(
        columns, threads,
        [&](int begin, int end) {
          for (int i = begin; i < end; ++i) body(i);
        },
        /*min_chunk=*/1);
  };

  // Measures each column's residual r = rhs − (X − ρ K X) from *x and
  // k_of_x = K X, and packs the columns above the tolerance into the block
  // with a fresh BiCGSTAB start from it (r0 = r, p = v = 0). The residuals
  // go to t first (free between iterations), column by column on the
  // threads; only the packing order is decided in turn.
  int a = 0;
  std::vector<double> start_rr(m);
  auto start = [&](const Eigen::Ref<const Eigen::MatrixXd>& k_of_x) {
    for_columns(m, [&](int j) {
      if (rhs_norm[j] == 0.0) {
        // Solved exactly by X = 0.
        x.col(j).setZero();
        if (kx != nullptr) kx->col(j).setZero();
        start_rr[j] = 0.0;
        return;
      }
      start_rr[j] = Residual(rho_of(j), rhs.col(j), x.col(j), k_of_x.col(j), t.col(j));
    });
    a = 0;
    result.worst_relative_residual = 0.0;
    result.relative_residuals.assign(m, 0.0);
    for (int j = 0; j < m; ++j) {
      if (rhs_norm[j] == 0.0) continue;
      const double res = relative(j, std::sqrt(start_rr[j]));
      result.relative_residuals[j] = res;
      result.worst_relative_residual = std::max(result.worst_relative_residual, res);
      if (!(res > tolerance_relative)) continue;
      active[a] = j;
      rho_old[a] = alpha[a] = omega[a] = 1.0;
      r0_r[a] = r_r[a] = start_rr[j];
      ++a;
    }
    for (int i = 0; i < m; ++i) from[i] = i;
    for_columns(a, [&](int i) {
      const int j = active[i];
      r.col(i) = t.col(j);
      r0.col(i) = t.col(j);
      xa.col(i) = x.col(j);
      p.col(i).setZero();
      v.col(i).setZero();
    });
  };
  // p = r + β (p − ω v), an iteration's first step.
  auto update_direction = [&](int i) {
    if (std::abs(r0_r[i]) < 1e-300) {
      // Breakdown: restart this column's shadow residual.
      r0.col(i) = r.col(i);
      p.col(i).setZero();
      v.col(i).setZero();
      rho_old[i] = alpha[i] = omega[i] = 1.0;
      r0_r[i] = r_r[i];
    }
    const double beta = (r0_r[i] / rho_old[i]) * (alpha[i] / omega[i]);
    p.col(i) = r.col(i) + beta * (p.col(i) - omega[i] * v.col(i));
    rho_old[i] = r0_r[i];
  };

  // Start: K X given or from one traversal.
  // K X out: the traversal's block, column by column on the threads.
  auto copy_kx = [&] {
    if (kx != nullptr) for_columns(m, [&](int j) { kx->col(j) = k_out.col(j); });
  };
  if (!kx_given) {
    traverse(x, m);
    copy_kx();
  }
  if (kx_given)
    start(*kx);
  else
    start(k_out);
  // BiCGSTAB's recursive residual drifts from the true one, and a given
  // K X may be K of the start only to rounding (WarmStartHistory's comes by
  // linearity): a pass ends when every column's recursive residual meets
  // the tolerance, then measures the true ones (the traversal for K X at
  // the answer, which the caller gets anyway) and restarts the columns that
  // miss it from their true residual, within max_iterations in all.
  while (a > 0) {
    for_columns(a, update_direction);
    for (; a > 0 && result.iterations < max_iterations; ++result.iterations) {
      traverse(p, a);
      // v = (I − ρ K) p, α = r0·r / r0·v, s = r − α v.
      for_columns(a, [&](int i) {
        const auto rj = rho_of(active[i]);
        double denominator = 0.0;
        for (int k = 0; k < n; k += kChunk) {
          const int len = std::min(kChunk, n - k);
          auto vi = v.col(i).segment(k, len);
          vi = p.col(i).segment(k, len) -
               rj.segment(k, len).cwiseProduct(k_out.col(i).segment(k, len));
          denominator += r0.col(i).segment(k, len).dot(vi);
        }
        alpha[i] = std::abs(denominator) > 1e-300 ? rho_old[i] / denominator : 0.0;
        s.col(i) = r.col(i) - alpha[i] * v.col(i);
      });
      traverse(s, a);
      // t = (I − ρ K) s, ω = t·s / t·t, X += α p + ω s, r = s − ω t, and
      // r0·r and r·r for the next step and the convergence test.
      for_columns(a, [&](int i) {
        const auto rj = rho_of(active[i]);
        double tt = 0.0, ts = 0.0;
        for (int k = 0; k < n; k += kChunk) {
          const int len = std::min(kChunk, n - k);
          auto ti = t.col(i).segment(k, len);
          const auto si = s.col(i).segment(k, len);
          ti = si - rj.segment(k, len).cwiseProduct(k_out.col(i).segment(k, len));
          tt += ti.squaredNorm();
          ts += ti.dot(si);
        }
        const double al = alpha[i];
        const double om = tt > 0.0 ? ts / tt : 0.0;
        double r0r = 0.0, rr = 0.0;
        for (int k = 0; k < n; k += kChunk) {
          const int len = std::min(kChunk, n - k);
          const auto si = s.col(i).segment(k, len);
          auto ri = r.col(i).segment(k, len);
          xa.col(i).segment(k, len) += al * p.col(i).segment(k, len) + om * si;
          ri = si - om * t.col(i).segment(k, len);
          r0r += r0.col(i).segment(k, len).dot(ri);
          rr += ri.squaredNorm();
        }
        r0_r[i] = r0r;
        r_r[i] = rr;
        omega[i] = om == 0.0 ? 1.0 : om;  // 1 keeps β finite next time.
        // The next iteration's first step while r, p and v are in cache
        // (wasted on a column about to leave; the compaction moves p).
        update_direction(i);
      });
      // Converged systems leave the block; the last active column moves in.
      // The moves are planned on indices (from[i]: the packed column that
      // ends up in column i), then copied on the threads: the systems'
      // answers first, as a move may overwrite a converged column.
      int left = 0;
      for (int i = 0; i < a;) {
        if (relative(active[i], std::sqrt(r_r[i])) > tolerance_relative) {
          ++i;
          continue;
        }
        leaving_system[left] = active[i];
        leaving_from[left++] = from[i];
        const int last = --a;
        if (i == last) continue;
        from[i] = from[last];
        active[i] = active[last];
        rho_old[i] = rho_old[last];
        alpha[i] = alpha[last];
        omega[i] = omega[last];
        r0_r[i] = r0_r[last];
        r_r[i] = r_r[last];
      }
      if (left > 0) {
        for_columns(left, [&](int q) { x.col(leaving_system[q]) = xa.col(leaving_from[q]); });
        // Sources are at or past the new `a`, destinations before it.
        for_columns(a, [&](int i) {
          if (from[i] == i) return;
          for (Eigen::MatrixXd* block : {&xa, &r, &r0, &p, &v}) block->col(i) = block->col(from[i]);
        });
        for (int i = 0; i < m; ++i) from[i] = i;
      }
    }
    for_columns(a, [&](int i) { x.col(active[i]) = xa.col(i); });
    traverse(x, m);
    copy_kx();
    const bool budget_left = result.iterations < max_iterations;
    start(k_out);
    if (!budget_left) break;
    if (a > 0) ++result.restarts;
  }
  result.converged = !(result.worst_relative_residual > tolerance_relative);
  return result;
}

}  // namespace

BlockSolveResult SolveTransportSystems(const TransportOperator& transport,
                                       const Eigen::MatrixXd& rho,
                                       const std::vector<int>& rho_column,
                                       const Eigen::MatrixXd& rhs, double tolerance_relative,
                                       int max_iterations, Eigen::MatrixXd* x, int threads,
                                       Eigen::MatrixXd* kx) {
  const int n = static_cast<int>(rhs.rows());
  const int m = static_cast<int>(rhs.cols());
  const bool x_given = x->rows() == n && x->cols() == m;
  if (!x_given) *x = Eigen::MatrixXd::Zero(n, m);
  bool kx_given = x_given && kx != nullptr && kx->rows() == n && kx->cols() == m;
  if (kx != nullptr && !kx_given) kx->setZero(n, m);
  BlockSolveResult result;
  result.converged = true;
  if (m == 0) return result;
  // Groups of one traversal tile, each solved on one thread, the groups on
  // the threads (header); a single group shares its work among them.
  const int group_width = TransportOperator::kColumnTile;
  const int groups = (m + group_width - 1) / group_width;
  const Eigen::VectorXd rhs_norm = rhs.colwise().norm().transpose();
  std::vector<BlockSolveResult> group_results(groups);
  auto solve_group = [&](int g, int group_threads) {
    const int begin = g * group_width;
    const int width = std::min(group_width, m - begin);
    Eigen::Ref<Eigen::MatrixXd> group_x = x->middleCols(begin, width);
    Eigen::Ref<Eigen::MatrixXd> group_kx =
        kx != nullptr ? kx->middleCols(begin, width) : x->middleCols(begin, width);
    group_results[g] =
        SolveColumnBlock(transport, rho, rho_column.data() + begin, rhs.middleCols(begin, width),
                         tolerance_relative, max_iterations, rhs_norm.data() + begin, group_x,
                         group_threads, kx != nullptr ? &group_kx : nullptr, kx_given);
  };
  if (groups == 1) {
    solve_group(0, threads);
  } else {
    ParallelFor(
        groups, threads,
        [&](int begin, int end) {
          for (int g = begin; g < end; ++g) solve_group(g, 1);
        },
        /*min_chunk=*/1);
    // A group whose start met the tolerance kept the K X handed in, which
    // is K of the start only to rounding. The answer must not depend on
    // the grouping: when any group traversed, those groups take the final
    // traversal too (as one block's would; a column whose true residual
    // then misses restarts).
    bool any_traversed = false;
    for (const BlockSolveResult& group : group_results)
      any_traversed = any_traversed || group.traversals > 0;
    if (any_traversed) {
      kx_given = false;
      ParallelFor(
          groups, threads,
          [&](int begin, int end) {
            for (int g = begin; g < end; ++g)
              if (group_results[g].traversals == 0) solve_group(g, 1);
          },
          /*min_chunk=*/1);
    }
  }
  for (const BlockSolveResult& group : group_results) {
    result.iterations = std::max(result.iterations, group.iterations);
    result.traversals += group.traversals;
    result.restarts += group.restarts;
    result.worst_relative_residual =
        std::max(result.worst_relative_residual, group.worst_relative_residual);
    result.relative_residuals.insert(result.relative_residuals.end(),
                                     group.relative_residuals.begin(),
                                     group.relative_residuals.end());
    result.converged = result.converged && group.converged;
  }
  return result;
}

void WarmStartHistory::Record(const Eigen::MatrixXd& x, const Eigen::MatrixXd& kx, int threads) {
  if (!entries_.empty() &&
      (entries_.back().x.rows() != x.rows() || entries_.back().x.cols() != x.cols() ||
       kx.rows() != x.rows() || kx.cols() != x.cols()))
    entries_.clear();
  if (kx.rows() != x.rows() || kx.cols() != x.cols()) return;
  Entry entry;
  if (static_cast<int>(entries_.size()) >= std::clamp(capacity_, 1, kMaxHistory)) {
    // Reuse the oldest entry's storage (multi-megabyte blocks).
    entry = std::move(entries_.front());
    entries_.erase(entries_.begin());
  }
  entry.x.resize(x.rows(), x.cols());
  entry.kx.resize(x.rows(), x.cols());
  ParallelFor(
      static_cast<int>(x.cols()), threads,
      [&](int begin, int end) {
        for (int j = begin; j < end; ++j) {
          entry.x.col(j) = x.col(j);
          entry.kx.col(j) = kx.col(j);
        }
      },
      /*min_chunk=*/1);
  entries_.push_back(std::move(entry));
}

namespace {

// One column of WarmStartHistory::Improve with H directions X − X_i, whose
// images A (X − X_i) = (X − X_i) − ρ ∘ K (X − X_i) need no traversal:
// the normal equations of the least residual, then the move. Returns
// whether it moved.
template <int H>
bool ImproveColumn(Eigen::Index n, const double* rho, const double* rhs, const double* const* xi,
                   const double* const* kxi, double* x, double* kx) {
  Eigen::Matrix<double, H, H> gram = Eigen::Matrix<double, H, H>::Zero();
  Eigen::Matrix<double, H, 1> b = Eigen::Matrix<double, H, 1>::Zero();
  double rr = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double r = rhs[k] - (x[k] - rho[k] * kx[k]);
    Eigen::Matrix<double, H, 1> ad;
    for (int i = 0; i < H; ++i) ad[i] = (x[k] - xi[i][k]) - rho[k] * (kx[k] - kxi[i][k]);
    gram.noalias() += ad * ad.transpose();
    b += r * ad;
    rr += r * r;
  }
  if (!(rr > 0.0)) return false;
  // Rank-revealing: directions that coincide or vanish get no weight.
  Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, H, H>> cod;
  cod.setThreshold(1e-12);
  cod.compute(gram);
  const Eigen::Matrix<double, H, 1> gamma = cod.solve(b);
  // ‖r − A D γ‖² = rr − 2 γ·b + γᵀ G γ: move only if it falls.
  const double predicted = rr - 2.0 * gamma.dot(b) + gamma.dot(gram * gamma);
  if (!gamma.allFinite() || !(gamma.cwiseAbs().sum() <= kMaxCombinationWeight) || !(predicted < rr))
    return false;
  for (Eigen::Index k = 0; k < n; ++k) {
    double dx = 0.0, dkx = 0.0;
    for (int i = 0; i < H; ++i) {
      dx += gamma[i] * (x[k] - xi[i][k]);
      dkx += gamma[i] * (kx[k] - kxi[i][k]);
    }
    x[k] += dx;
    kx[k] += dkx;
  }
  return true;
}

}  // namespace

int WarmStartHistory::Improve(const Eigen::MatrixXd& rho, const std::vector<int>& rho_column,
                              const Eigen::MatrixXd& rhs, int threads, Eigen::MatrixXd* x,
                              Eigen::MatrixXd* kx) const {
  const Eigen::Index n = rhs.rows(), m = rhs.cols();
  if (x->rows() != n || x->cols() != m || kx->rows() != n || kx->cols() != m) return 0;
  // The directions X − X_i from the entries before the latest (X itself,
  // whose direction would be zero).
  std::vector<const Entry*> entries;
  for (int e = static_cast<int>(entries_.size()) - 2; e >= 0; --e)
    if (entries_[e].x.rows() == n && entries_[e].x.cols() == m) entries.push_back(&entries_[e]);
  const int h = std::min(static_cast<int>(entries.size()), kMaxHistory - 1);
  if (h == 0) return 0;
  std::vector<int> moved(m, 0);
  ParallelFor(
      static_cast<int>(m), threads,
      [&](int begin, int end) {
        for (int j = begin; j < end; ++j) {
          const double* xi[kMaxHistory];
          const double* kxi[kMaxHistory];
          for (int i = 0; i < h; ++i) {
            xi[i] = entries[i]->x.col(j).data();
            kxi[i] = entries[i]->kx.col(j).data();
          }
          const double* rj = rho.col(rho_column[j]).data();
          const double* sj = rhs.col(j).data();
          double* xj = x->col(j).data();
          double* kxj = kx->col(j).data();
          bool m_j = false;
          switch (h) {
            case 1:
              m_j = ImproveColumn<1>(n, rj, sj, xi, kxi, xj, kxj);
              break;
            case 2:
              m_j = ImproveColumn<2>(n, rj, sj, xi, kxi, xj, kxj);
              break;
            default:
              m_j = ImproveColumn<3>(n, rj, sj, xi, kxi, xj, kxj);
              break;
          }
          moved[j] = m_j ? 1 : 0;
        }
      },
      /*min_chunk=*/1);
  int count = 0;
  for (int v : moved) count += v;
  return count;
}

}  // namespace radiopt
