#include "radiopt/solve/block_solver.h"

#include <cmath>
#include <vector>

namespace radiopt {

BlockSolveResult SolveTransportSystems(const TransportOperator& transport,
                                       const Eigen::VectorXd& rho, const Eigen::MatrixXd& rhs,
                                       double tolerance_relative, int max_iterations,
                                       Eigen::MatrixXd* x) {
  BlockSolveResult result;
  const int n = static_cast<int>(rhs.rows());
  const int m = static_cast<int>(rhs.cols());
  if (x->rows() != n || x->cols() != m) *x = Eigen::MatrixXd::Zero(n, m);
  if (m == 0) {
    result.converged = true;
    return result;
  }
  auto apply = [&](const Eigen::MatrixXd& v, Eigen::MatrixXd* av) {
    transport.ApplyMulti(v, av);
    *av = v - rho.asDiagonal() * (*av);
    ++result.traversals;
  };
  Eigen::VectorXd rhs_norm = rhs.colwise().norm().transpose();
  // Work blocks are kept per thread: influence solves repeat with the same
  // shape every optimiser iteration, and fresh multi-megabyte blocks cost
  // more in page faults than the arithmetic.
  thread_local Eigen::MatrixXd ax, r, r0, p, v, s, t;
  apply(*x, &ax);
  r = rhs - ax;
  r0 = r;
  p.setZero(n, m);
  v.setZero(n, m);
  s.resize(n, m);
  t.resize(n, m);
  std::vector<double> rho_old(m, 1.0), alpha(m, 1.0), omega(m, 1.0);
  std::vector<bool> active(m);
  auto relative = [&](int j) {
    return rhs_norm[j] > 0.0 ? r.col(j).norm() / rhs_norm[j] : r.col(j).norm();
  };
  auto update_active = [&]() {
    bool any = false;
    result.worst_relative_residual = 0.0;
    for (int j = 0; j < m; ++j) {
      const double res = relative(j);
      result.worst_relative_residual = std::max(result.worst_relative_residual, res);
      active[j] = rhs_norm[j] > 0.0 ? res > tolerance_relative : false;
      if (rhs_norm[j] == 0.0) x->col(j).setZero();
      any = any || active[j];
    }
    return any;
  };
  if (!update_active()) {
    result.converged = true;
    return result;
  }
  for (int it = 0; it < max_iterations; ++it) {
    ++result.iterations;
    for (int j = 0; j < m; ++j) {
      if (!active[j]) continue;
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
    }
    apply(p, &v);
    for (int j = 0; j < m; ++j) {
      if (!active[j]) continue;
      const double denominator = r0.col(j).dot(v.col(j));
      alpha[j] = std::abs(denominator) > 1e-300 ? rho_old[j] / denominator : 0.0;
      s.col(j) = r.col(j) - alpha[j] * v.col(j);
    }
    apply(s, &t);
    for (int j = 0; j < m; ++j) {
      if (!active[j]) continue;
      const double tt = t.col(j).squaredNorm();
      omega[j] = tt > 0.0 ? t.col(j).dot(s.col(j)) / tt : 0.0;
      x->col(j) += alpha[j] * p.col(j) + omega[j] * s.col(j);
      r.col(j) = s.col(j) - omega[j] * t.col(j);
      if (omega[j] == 0.0) omega[j] = 1.0;  // Keeps beta finite next time.
    }
    if (!update_active()) break;
  }
  // The recursive residual drifts: report the true one.
  apply(*x, &ax);
  r = rhs - ax;
  result.worst_relative_residual = 0.0;
  for (int j = 0; j < m; ++j) result.worst_relative_residual = std::max(result.worst_relative_residual, relative(j));
  result.converged = result.worst_relative_residual <= tolerance_relative * 10.0;
  return result;
}

}  // namespace radiopt
