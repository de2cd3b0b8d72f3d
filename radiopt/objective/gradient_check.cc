#include "radiopt/objective/gradient_check.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace radiopt {
namespace {

// Scale below which an entry is judged against the whole gradient rather
// than against itself (see the header).
constexpr double kGradientScaleFloor = 1e-4;

bool Cost(const ceres::FirstOrderFunction& f, const Eigen::VectorXd& x, double* cost) {
  return f.Evaluate(x.data(), cost, nullptr) && std::isfinite(*cost);
}

// Two unit vectors completing d to an orthonormal frame; built from the
// coordinate axis least aligned with d so the frame is well conditioned.
void TangentBasis(const Vec3& d, Vec3* t1, Vec3* t2) {
  Eigen::Index axis = 0;
  d.cwiseAbs().minCoeff(&axis);
  Vec3 e = Vec3::Zero();
  e[axis] = 1.0;
  *t1 = (e - e.dot(d) * d).normalized();
  *t2 = d.cross(*t1);
}

}  // namespace

std::string GradientCheckResult::Table() const {
  std::ostringstream os;
  if (!evaluated) {
    os << "gradient check failed: " << error << "\n";
    return os.str();
  }
  char line[512];
  std::snprintf(line, sizeof(line), "f(x) = %.12g, max relative error %.3g (entry %d)\n", cost,
                max_relative_error, worst_entry);
  os << line;
  std::snprintf(line, sizeof(line), "%-44s %16s %16s %11s %11s\n", "entry", "analytic", "numeric",
                "abs error", "rel error");
  os << line;
  for (const GradientCheckEntry& e : entries) {
    std::string label = "[" + std::to_string(e.entry) + "] " + e.description;
    if (e.one_sided) label += " (one-sided)";
    std::snprintf(line, sizeof(line), "%-44s %16.9g %16.9g %11.3g %11.3g\n", label.c_str(),
                  e.analytic, e.numeric, e.absolute_error, e.relative_error);
    os << line;
  }
  return os.str();
}

GradientCheckResult CheckGradient(const ceres::FirstOrderFunction& f, const double* x,
                                  const DesignSpace& space, double relative_step) {
  GradientCheckResult result;
  const int n = space.size();
  if (f.NumParameters() != n) {
    result.error = "the function has " + std::to_string(f.NumParameters()) +
                   " parameters, the design space " + std::to_string(n);
    return result;
  }
  if (!(relative_step > 0.0 && relative_step <= 0.25)) {
    result.error = "relative_step " + std::to_string(relative_step) + " is not in (0, 0.25]";
    return result;
  }
  const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(x, n);
  Eigen::VectorXd gradient(n);
  double f0 = 0.0;
  if (!f.Evaluate(x0.data(), &f0, gradient.data()) || !std::isfinite(f0) || !gradient.allFinite()) {
    result.error = "f failed (or was not finite) at x with gradient";
    return result;
  }
  result.cost = f0;

  for (int v = 0; v < static_cast<int>(space.variables().size()); ++v) {
    const int j = space.offset(v);
    if (space.variables()[v].kind == VariableKind::kDirection) {
      const Vec3 block(x0[j], x0[j + 1], x0[j + 2]);
      if (!(block.norm() > 0.0)) {
        result.error = "direction " + space.Describe(v) + " is zero";
        return result;
      }
      const Vec3 d = block.normalized();
      Vec3 t[2];
      TangentBasis(d, &t[0], &t[1]);
      const Vec3 g(gradient[j], gradient[j + 1], gradient[j + 2]);
      const double h = relative_step;
      for (int k = 0; k < 2; ++k) {
        double fp = 0.0, fm = 0.0;
        Eigen::VectorXd xp = x0, xm = x0;
        xp.segment<3>(j) = d * std::cos(h) + t[k] * std::sin(h);
        xm.segment<3>(j) = d * std::cos(h) - t[k] * std::sin(h);
        if (!Cost(f, xp, &fp) || !Cost(f, xm, &fm)) {
          result.error = "f failed at a perturbed " + space.Describe(v);
          return result;
        }
        GradientCheckEntry e;
        e.entry = j;
        e.variable = v;
        e.tangent = k;
        e.description = space.Describe(v) + " tangent " + std::to_string(k + 1);
        e.analytic = g.dot(t[k]);
        e.numeric = (fp - fm) / (2.0 * h);
        result.entries.push_back(e);
      }
      continue;
    }
    const double u = x0[j];
    const double h = relative_step * std::max(1.0, std::abs(u));
    GradientCheckEntry e;
    e.entry = j;
    e.variable = v;
    e.description = space.Describe(v);
    e.analytic = gradient[j];
    Eigen::VectorXd x1 = x0, x2 = x0;
    bool ok = true;
    if (u - h >= 0.0 && u + h <= 1.0) {
      double fp = 0.0, fm = 0.0;
      x1[j] = u + h;
      x2[j] = u - h;
      ok = Cost(f, x1, &fp) && Cost(f, x2, &fm);
      e.numeric = (fp - fm) / (2.0 * h);
    } else {
      // Second-order one-sided difference into the interior.
      const double s = u - h < 0.0 ? 1.0 : -1.0;
      double f1 = 0.0, f2 = 0.0;
      x1[j] = u + s * h;
      x2[j] = u + 2.0 * s * h;
      ok = Cost(f, x1, &f1) && Cost(f, x2, &f2);
      e.numeric = s * (-3.0 * f0 + 4.0 * f1 - f2) / (2.0 * h);
      e.one_sided = true;
    }
    if (!ok) {
      result.error = "f failed at a perturbed " + space.Describe(v);
      return result;
    }
    result.entries.push_back(e);
  }

  double scale = 0.0;
  for (const GradientCheckEntry& e : result.entries) {
    scale = std::max({scale, std::abs(e.analytic), std::abs(e.numeric)});
  }
  result.max_relative_error = 0.0;
  for (size_t k = 0; k < result.entries.size(); ++k) {
    GradientCheckEntry& e = result.entries[k];
    e.absolute_error = std::abs(e.analytic - e.numeric);
    const double denominator =
        std::max({std::abs(e.analytic), std::abs(e.numeric), kGradientScaleFloor * scale});
    e.relative_error = e.absolute_error > 0.0 ? e.absolute_error / denominator : 0.0;
    if (e.relative_error >= result.max_relative_error) {
      result.max_relative_error = e.relative_error;
      result.worst_entry = static_cast<int>(k);
    }
  }
  result.evaluated = true;
  return result;
}

}  // namespace radiopt
