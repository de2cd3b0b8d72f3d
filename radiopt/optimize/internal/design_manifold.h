// The optimiser's search space (optimize/internal/): the chart each scaled
// scalar entry steps in, the product manifold of charts and spot-direction
// spheres that Ceres steps on, and the gradient in its tangent coordinates
// that scales each barrier stage (optimizer.h). Internal to optimizer.cc and
// its tests.
#ifndef RADIOPT_OPTIMIZE_INTERNAL_DESIGN_MANIFOLD_H_
#define RADIOPT_OPTIMIZE_INTERNAL_DESIGN_MANIFOLD_H_

#include <ceres/manifold.h>
#include <ceres/sphere_manifold.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "radiopt/objective/design_space.h"
#include "radiopt/objective/terms.h"

namespace radiopt {
namespace optimize_internal {

// A global chart t(u) of a scalar entry u ∈ (0, 1), logarithmic towards
// both bounds and C¹ where the halves meet:
//     t = ½ + ½ log(2u)            for u < ½   (mirrored for u > ½).
// BFGS steps in t, so no point a line search tries can leave the bounds
// (u = ½ exp(2t − 1) > 0), near a bound the log barrier is linear in t
// (the barrier no longer makes the problem stiff there), and a variable
// that has run to 1e-8 of its range is Δt ≈ 9 from the middle rather than
// stuck. Because Plus goes through one global chart, Ceres' directional
// derivative along a line (PlusJacobian at the trial point × direction) is
// the exact derivative of the path it searches — a step-dependent clamp
// breaks that and stalls the Wolfe search. The flip side: the chart is flat
// near the bounds, where the strong Wolfe conditions hold trivially, so a
// line search must not be allowed to jump there (see ScaledObjective and
// the step expansion in optimizer.cc). The tail scale ½ (logarithmic everywhere) was
// chosen by measurement on the default scene's energy goals: a tail of 0.1
// with the identity in between ran variables into the flat tails in one
// step at large penalty weights (stability_test.cc).
inline constexpr double kChartTail = 0.5;
// Closest approach to a bound: 1 − u must stay representable (and > 0) for
// the barrier and the chart's slope du/dt to stay non-zero.
inline constexpr double kClosestToBound = 1e-12;

inline double ChartFromUnit(double u) {
  u = std::clamp(u, kClosestToBound, 1.0 - kClosestToBound);
  if (u < kChartTail) return kChartTail + kChartTail * std::log(u / kChartTail);
  if (u > 1.0 - kChartTail) return 1.0 - kChartTail - kChartTail * std::log((1.0 - u) / kChartTail);
  return u;
}
inline double UnitFromChart(double t) {
  static const double t_min = ChartFromUnit(kClosestToBound);
  static const double t_max = ChartFromUnit(1.0 - kClosestToBound);
  t = std::clamp(t, t_min, t_max);
  if (t < kChartTail) return kChartTail * std::exp((t - kChartTail) / kChartTail);
  if (t > 1.0 - kChartTail) return 1.0 - kChartTail * std::exp((1.0 - kChartTail - t) / kChartTail);
  return t;
}
// du/dt at u.
inline double UnitPerChart(double u) {
  u = std::clamp(u, kClosestToBound, 1.0 - kClosestToBound);
  if (u < kChartTail) return u / kChartTail;
  if (u > 1.0 - kChartTail) return (1.0 - u) / kChartTail;
  return 1.0;
}

// Scalars step in the chart above, each spot direction lives on a unit
// sphere: a product manifold composed at run time (Ceres' ProductManifold
// is compile-time).
class DesignManifold : public ceres::Manifold {
 public:
  explicit DesignManifold(const DesignSpace& space) {
    int ambient = 0, tangent = 0;
    for (size_t v = 0; v < space.variables().size(); ++v) {
      const bool sphere = space.variables()[v].kind == VariableKind::kDirection;
      blocks_.push_back({ambient, tangent, sphere});
      ambient += sphere ? 3 : 1;
      tangent += sphere ? 2 : 1;
    }
    ambient_ = ambient;
    tangent_ = tangent;
  }
  int AmbientSize() const override { return ambient_; }
  int TangentSize() const override { return tangent_; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    for (const Block& b : blocks_) {
      if (b.sphere) {
        if (!sphere_.Plus(x + b.ambient, delta + b.tangent, x_plus_delta + b.ambient)) return false;
      } else {
        x_plus_delta[b.ambient] = UnitFromChart(ChartFromUnit(x[b.ambient]) + delta[b.tangent]);
      }
    }
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    // Row-major ambient × tangent, block diagonal.
    std::fill(jacobian, jacobian + ambient_ * tangent_, 0.0);
    for (const Block& b : blocks_) {
      if (b.sphere) {
        double block[6];
        if (!sphere_.PlusJacobian(x + b.ambient, block)) return false;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 2; ++c)
            jacobian[(b.ambient + r) * tangent_ + b.tangent + c] = block[r * 2 + c];
      } else {
        jacobian[b.ambient * tangent_ + b.tangent] = UnitPerChart(x[b.ambient]);
      }
    }
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    for (const Block& b : blocks_) {
      if (b.sphere) {
        if (!sphere_.Minus(y + b.ambient, x + b.ambient, y_minus_x + b.tangent)) return false;
      } else {
        y_minus_x[b.tangent] = ChartFromUnit(y[b.ambient]) - ChartFromUnit(x[b.ambient]);
      }
    }
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    std::fill(jacobian, jacobian + ambient_ * tangent_, 0.0);
    for (const Block& b : blocks_) {
      if (b.sphere) {
        double block[6];
        if (!sphere_.MinusJacobian(x + b.ambient, block)) return false;
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < 3; ++c)
            jacobian[(b.tangent + r) * ambient_ + b.ambient + c] = block[r * 3 + c];
      } else {
        jacobian[b.tangent * ambient_ + b.ambient] = 1.0 / UnitPerChart(x[b.ambient]);
      }
    }
    return true;
  }

 private:
  struct Block {
    int ambient, tangent;
    bool sphere;
  };
  std::vector<Block> blocks_;
  int ambient_ = 0, tangent_ = 0;
  ceres::SphereManifold<3> sphere_;
};

// max_k |(Jᵀ ∇f)_k| at x, the gradient in the manifold's tangent
// coordinates (what Ceres steps in; J = PlusJacobian), or 1 if that is 0 or
// cannot be evaluated. A unit first step along −gradient/this moves no
// chart coordinate by more than 1. The ambient gradient would not do: its
// largest entries belong to variables near a bound, where the chart is flat
// (du/dt ≈ 0), so scaling by them made a stage's first steps ~1e-6 long and
// its first line search fail (README, "Time per BFGS iteration").
inline double TangentGradientMaxNorm(SumFunction* objective, const ceres::Manifold& manifold,
                                     const double* x) {
  const int ambient = manifold.AmbientSize(), tangent = manifold.TangentSize();
  std::vector<double> gradient(ambient, 0.0), jacobian(ambient * tangent, 0.0);
  double cost = 0.0;
  if (!objective->Evaluate(x, &cost, gradient.data()) || !manifold.PlusJacobian(x, jacobian.data()))
    return 1.0;
  double norm = 0.0;
  for (int k = 0; k < tangent; ++k) {
    double g = 0.0;
    for (int j = 0; j < ambient; ++j) g += jacobian[j * tangent + k] * gradient[j];
    norm = std::max(norm, std::abs(g));
  }
  return norm > 0.0 && std::isfinite(norm) ? norm : 1.0;
}

}  // namespace optimize_internal
}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_INTERNAL_DESIGN_MANIFOLD_H_
