// A numeric gradient check for objective terms over the design vector
// (objective/): the test kit for user-written terms, in the spirit of
// ceres::GradientChecker.
//
// For every scalar design entry j (an O(1) value u_j ∈ [0, 1]) the
// analytic ∂f/∂u_j of a ceres::FirstOrderFunction is compared with a
// second-order finite difference of step h = relative_step × max(1, |u_j|):
//   central      (f(u + h) − f(u − h)) / 2h            when [u − h, u + h] ⊂ [0, 1]
//   one-sided    ±(−3 f(u) + 4 f(u ± h) − f(u ± 2h)) / 2h   next to a bound,
// so the function is never evaluated outside its bounds. A spot direction d
// lives on the unit sphere, so it is perturbed along the great circles
//   d(h) = d cos h + t_k sin h,   t_1, t_2 ⊥ d orthonormal,
// and the numeric derivative (f(d(h)) − f(d(−h))) / 2h is compared with the
// projected analytic gradient g_d · t_k (any radial component of g_d is
// irrelevant on the sphere).
//
// Error per entry: |analytic − numeric| / max(|analytic|, |numeric|,
// 1e-4 × G), G the largest |analytic| or |numeric| over all entries: an
// entry of at least 1e-4 G is judged relative to itself, a smaller one
// (typically an exact 0 whose difference is round-off, ~ε|f|/h) against
// 1e-4 G, so it cannot hide an error of more than 1e-4 G × tolerance. With a
// LightingModel the function is re-solved at every perturbed point; tighten
// the model's solve tolerance well below relative_step² (e.g. 1e-12 for
// h = 1e-5), or the solver's residual, divided by 2h, dominates the
// difference.
//
// Example:
//   SumFunction f(model.get(), terms);
//   GradientCheckResult check = CheckGradient(f, x.data(), model->space());
//   EXPECT_LT(check.max_relative_error, 1e-4) << check.Table();
//
// Cost: 2 evaluations per scalar (3 next to a bound) and 4 per direction,
// plus one with gradient. Thread safety: calls f sequentially; f must not
// be used concurrently elsewhere.
#ifndef RADIOPT_OBJECTIVE_GRADIENT_CHECK_H_
#define RADIOPT_OBJECTIVE_GRADIENT_CHECK_H_

#include <ceres/first_order_function.h>

#include <limits>
#include <string>
#include <vector>

#include "radiopt/objective/design_space.h"

namespace radiopt {

struct GradientCheckEntry {
  int entry = -1;           // Design-vector entry (first entry of a direction block).
  int variable = -1;        // DesignSpace variable.
  int tangent = -1;         // -1 for a scalar; 0 or 1: tangent t_1 / t_2 of a direction.
  std::string description;  // "flux of light 'Spot1'", "... tangent 2".
  double analytic = std::numeric_limits<double>::quiet_NaN();
  double numeric = std::numeric_limits<double>::quiet_NaN();
  double absolute_error = std::numeric_limits<double>::quiet_NaN();
  double relative_error = std::numeric_limits<double>::quiet_NaN();
  bool one_sided = false;  // True next to a bound.
};

struct GradientCheckResult {
  // False when f failed (returned false) at x or at a perturbed point;
  // `error` then says where, and the errors stay NaN.
  bool evaluated = false;
  std::string error;
  double cost = std::numeric_limits<double>::quiet_NaN();  // f(x).
  double max_relative_error = std::numeric_limits<double>::quiet_NaN();
  int worst_entry = -1;  // Index into `entries`.
  std::vector<GradientCheckEntry> entries;

  // One line per entry: description, analytic, numeric, errors.
  std::string Table() const;
};

// x has space.size() entries and is feasible (directions of unit length are
// used as given; others are normalised). relative_step in (0, 0.25].
GradientCheckResult CheckGradient(const ceres::FirstOrderFunction& f, const double* x,
                                  const DesignSpace& space, double relative_step = 1e-5);

}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_GRADIENT_CHECK_H_
