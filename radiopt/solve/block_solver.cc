#include "radiopt/solve/block_solver.h"

#include <cmath>
#include <vector>

#include "radiopt/base/parallel.h"

namespace radiopt {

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
  // Work blocks are kept per thread: influence solves repeat with the same
  // shape every optimiser iteration, and fresh multi-megabyte blocks cost
  // more in page faults than the arithmetic.
  // The pool threads below must see the caller's blocks, not their own
  // thread-local ones: bind references first and capture those.
  thread_local Eigen::MatrixXd buffers[9];
  Eigen::MatrixXd &ax = buffers[0], &r = buffers[1], &r0 = buffers[2], &p = buffers[3],
                  &v = buffers[4], &s = buffers[5], &t = buffers[6], &packed = buffers[7],
                  &packed_k = buffers[8];
  std::vector<bool> active(m, true);
  // av = (I - diag ρ_j K) v for the active columns (all when `all`); the
  // inactive columns of av are left alone. Converged columns are packed out
  // so that the traversal only carries the columns still iterating.
  auto apply = [&](const Eigen::MatrixXd& vin, Eigen::MatrixXd* av, bool all) {
    std::vector<int> columns;
    for (int j = 0; j < m; ++j)
      if (all || active[j]) columns.push_back(j);
    const int a = static_cast<int>(columns.size());
    if (a == 0) return;
    av->resize(n, m);
    if (a == m) {
      transport.ApplyMulti(vin, &packed_k);
    } else {
      packed.resize(n, a);
      for (int i = 0; i < a; ++i) packed.col(i) = vin.col(columns[i]);
      transport.ApplyMulti(packed, &packed_k);
    }
    ParallelFor(
        a, threads,
        [&](int begin, int end) {
          for (int i = begin; i < end; ++i) {
            const int j = columns[i];
            av->col(j) = vin.col(j) - rho.col(rho_column[j]).cwiseProduct(packed_k.col(i));
          }
        },
        /*min_chunk=*/1);
    ++result.traversals;
  };
  // r = rhs - (I - diag ρ_j K) X, given K X (the same arithmetic as apply).
  auto residual_from_kx = [&](const Eigen::MatrixXd& k_of_x) {
    r.resize(n, m);
    ParallelFor(
        m, threads,
        [&](int begin, int end) {
          for (int j = begin; j < end; ++j)
            r.col(j) =
                rhs.col(j) - (x->col(j) - rho.col(rho_column[j]).cwiseProduct(k_of_x.col(j)));
        },
        /*min_chunk=*/1);
  };
  // Column loops run on `threads`; each column's work depends on it alone.
  auto for_active = [&](auto&& body) {
    ParallelFor(
        m, threads,
        [&](int begin, int end) {
          for (int j = begin; j < end; ++j)
            if (active[j]) body(j);
        },
        /*min_chunk=*/1);
  };
  Eigen::VectorXd rhs_norm = rhs.colwise().norm().transpose();
  if (kx_given) {
    residual_from_kx(*kx);
  } else {
    apply(*x, &ax, true);
    r = rhs - ax;
    if (kx != nullptr) *kx = packed_k;
  }
  r0 = r;
  p.setZero(n, m);
  v.setZero(n, m);
  s.resize(n, m);
  t.resize(n, m);
  std::vector<double> rho_old(m, 1.0), alpha(m, 1.0), omega(m, 1.0);
  auto relative = [&](int j) {
    return rhs_norm[j] > 0.0 ? r.col(j).norm() / rhs_norm[j] : r.col(j).norm();
  };
  auto update_active = [&]() {
    bool any = false;
    result.worst_relative_residual = 0.0;
    for (int j = 0; j < m; ++j) {
      if (!active[j]) continue;
      const double res = relative(j);
      result.worst_relative_residual = std::max(result.worst_relative_residual, res);
      active[j] = rhs_norm[j] > 0.0 ? res > tolerance_relative : false;
      if (rhs_norm[j] == 0.0) {
        x->col(j).setZero();
        if (kx != nullptr) kx->col(j).setZero();
      }
      any = any || active[j];
    }
    return any;
  };
  if (!update_active()) {
    result.converged = true;
    return result;
  }
  {
    for (int it = 0; it < max_iterations; ++it) {
      ++result.iterations;
      for_active([&](int j) {
        double rho_new = r0.col(j).dot(r.col(j));
        if (std::abs(rho_new) < 1e-300) {
          // Breakdown: restart this column's shadow residual.
          r0.col(j) = r.col(j);
          p.col(j).setZero();
          v.col(j).setZero();
          rho_old[j] = alpha[j] = omega[j] = 1.0;
          rho_new = r0.col(j).dot(r.col(j));
        }
        const double beta = (rho_new / rho_old[j]) * (alpha[j] / omega[j]);
        p.col(j) = r.col(j) + beta * (p.col(j) - omega[j] * v.col(j));
        rho_old[j] = rho_new;
      });
      apply(p, &v, false);
      for_active([&](int j) {
        const double denominator = r0.col(j).dot(v.col(j));
        alpha[j] = std::abs(denominator) > 1e-300 ? rho_old[j] / denominator : 0.0;
        s.col(j) = r.col(j) - alpha[j] * v.col(j);
      });
      apply(s, &t, false);
      for_active([&](int j) {
        const double tt = t.col(j).squaredNorm();
        omega[j] = tt > 0.0 ? t.col(j).dot(s.col(j)) / tt : 0.0;
        x->col(j) += alpha[j] * p.col(j) + omega[j] * s.col(j);
        r.col(j) = s.col(j) - omega[j] * t.col(j);
        if (omega[j] == 0.0) omega[j] = 1.0;  // Keeps beta finite next time.
      });
      if (!update_active()) break;
    }
  }
  // The recursive residual drifts: report the true one.
  apply(*x, &ax, true);
  r = rhs - ax;
  if (kx != nullptr) *kx = packed_k;
  result.worst_relative_residual = 0.0;
  for (int j = 0; j < m; ++j)
    result.worst_relative_residual = std::max(result.worst_relative_residual, relative(j));
  result.converged = result.worst_relative_residual <= tolerance_relative * 10.0;
  return result;
}

}  // namespace radiopt
