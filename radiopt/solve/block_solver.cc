#include "radiopt/solve/block_solver.h"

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

BlockSolveResult SolveTransportSystems(const TransportOperator& transport,
                                       const Eigen::MatrixXd& rho,
                                       const std::vector<int>& rho_column,
                                       const Eigen::MatrixXd& rhs, double tolerance_relative,
                                       int max_iterations, Eigen::MatrixXd* x, int threads,
                                       Eigen::MatrixXd* kx) {
  BlockSolveResult result;
  const int n = static_cast<int>(rhs.rows());
  const int m = static_cast<int>(rhs.cols());
  const bool x_given = x->rows() == n && x->cols() == m;
  if (!x_given) *x = Eigen::MatrixXd::Zero(n, m);
  const bool kx_given = x_given && kx != nullptr && kx->rows() == n && kx->cols() == m;
  if (kx != nullptr && !kx_given) kx->setZero(n, m);
  if (m == 0) {
    result.converged = true;
    return result;
  }
  // The iteration works on packed blocks: their first `a` columns are the
  // systems still iterating (column i solves system active[i]), which the
  // traversals read in place; a converged system's X is written back and
  // the last active column takes its place. Work blocks are kept per
  // thread: influence solves repeat with the same shape every optimiser
  // iteration, and fresh multi-megabyte blocks cost more in page faults
  // than the arithmetic. The pool threads below must see the caller's
  // blocks, not their own thread-local ones: bind references first and
  // capture those.
  thread_local Eigen::MatrixXd buffers[8];
  Eigen::MatrixXd &xa = buffers[0], &r = buffers[1], &r0 = buffers[2], &p = buffers[3],
                  &v = buffers[4], &s = buffers[5], &t = buffers[6], &k_out = buffers[7];
  for (Eigen::MatrixXd& b : buffers) b.resize(n, m);
  // Per packed column: its system, its scalars, and r0·r and r·r of its
  // current residual.
  std::vector<int> active(m);
  std::vector<double> rho_old(m, 1.0), alpha(m, 1.0), omega(m, 1.0), r0_r(m), r_r(m);
  const Eigen::VectorXd rhs_norm = rhs.colwise().norm().transpose();
  auto rho_of = [&](int system) { return rho.col(rho_column[system]); };
  auto relative = [&](int system, double norm) {
    return rhs_norm[system] > 0.0 ? norm / rhs_norm[system] : norm;
  };
  auto traverse = [&](const Eigen::MatrixXd& in, int columns) {
    transport.ApplyMulti(in.leftCols(columns), k_out.leftCols(columns));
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

  // Start: r = rhs − (X − ρ K X), K X given or from one traversal.
  if (!kx_given) {
    traverse(*x, m);
    if (kx != nullptr) *kx = k_out;
  }
  const Eigen::MatrixXd& k_start = kx_given ? *kx : k_out;
  int a = 0;
  result.worst_relative_residual = 0.0;
  result.relative_residuals.assign(m, 0.0);
  for (int j = 0; j < m; ++j) {
    if (rhs_norm[j] == 0.0) {
      // Solved exactly by X = 0.
      x->col(j).setZero();
      if (kx != nullptr) kx->col(j).setZero();
      continue;
    }
    const double rr = Residual(rho_of(j), rhs.col(j), x->col(j), k_start.col(j), r.col(a));
    const double res = relative(j, std::sqrt(rr));
    result.relative_residuals[j] = res;
    result.worst_relative_residual = std::max(result.worst_relative_residual, res);
    if (res <= tolerance_relative) continue;
    active[a] = j;
    xa.col(a) = x->col(j);
    r0.col(a) = r.col(a);
    p.col(a).setZero();
    v.col(a).setZero();
    r0_r[a] = r_r[a] = rr;
    ++a;
  }
  if (a == 0) {
    result.converged = true;
    return result;
  }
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
  for_columns(a, update_direction);
  for (int it = 0; it < max_iterations; ++it) {
    ++result.iterations;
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
    });
    // Converged systems leave the block; the last active column moves in.
    result.worst_relative_residual = 0.0;
    for (int i = 0; i < a;) {
      const int j = active[i];
      const double res = relative(j, std::sqrt(r_r[i]));
      result.worst_relative_residual = std::max(result.worst_relative_residual, res);
      if (res > tolerance_relative) {
        ++i;
        continue;
      }
      x->col(j) = xa.col(i);
      const int last = --a;
      if (i == last) continue;
      for (Eigen::MatrixXd* block : {&xa, &r, &r0, &p, &v}) block->col(i) = block->col(last);
      active[i] = active[last];
      rho_old[i] = rho_old[last];
      alpha[i] = alpha[last];
      omega[i] = omega[last];
      r0_r[i] = r0_r[last];
      r_r[i] = r_r[last];
    }
    if (a == 0) break;
    for_columns(a, update_direction);
  }
  for (int i = 0; i < a; ++i) x->col(active[i]) = xa.col(i);
  // The recursive residual drifts: report the true one.
  traverse(*x, m);
  if (kx != nullptr) *kx = k_out;
  result.worst_relative_residual = 0.0;
  for (int j = 0; j < m; ++j) {
    const double rr = Residual(rho_of(j), rhs.col(j), x->col(j), k_out.col(j), r.col(0));
    result.relative_residuals[j] = relative(j, std::sqrt(rr));
    result.worst_relative_residual =
        std::max(result.worst_relative_residual, result.relative_residuals[j]);
  }
  result.converged = result.worst_relative_residual <= tolerance_relative * 10.0;
  return result;
}

}  // namespace radiopt
