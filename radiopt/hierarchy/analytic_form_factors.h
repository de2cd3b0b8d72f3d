// Closed-form form factors for verification (hierarchy/).
//
// From J. R. Howell, "A Catalog of Radiation Heat Transfer Configuration
// Factors" (cases B-3, C-11, C-14): the analytic answers radiopt's tests and
// benchmarks measure the form-factor kernel, the solvers and the optimiser
// against. Lengths in any consistent unit; results are dimensionless.
//
//   double f = ParallelRectanglesFormFactor(1, 1, 1);  // 0.19982
//
// Thread safety: pure functions.
#ifndef RADIOPT_HIERARCHY_ANALYTIC_FORM_FACTORS_H_
#define RADIOPT_HIERARCHY_ANALYTIC_FORM_FACTORS_H_

#include <cmath>

#include "radiopt/base/types.h"

namespace radiopt {

// B-3: from a differential area to a parallel a × b rectangle at distance c,
// the normal through one of the rectangle's corners.
inline double PointToParallelRectangleFormFactor(double a, double b, double c) {
  const double x = a / c, y = b / c;
  const double sx = std::sqrt(1.0 + x * x), sy = std::sqrt(1.0 + y * y);
  return 1.0 / (2.0 * kPi) * (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy));
}

// C-11: between parallel, directly opposed a × b rectangles at distance c.
inline double ParallelRectanglesFormFactor(double a, double b, double c) {
  const double x = a / c, y = b / c;
  const double x2 = x * x, y2 = y * y;
  return 2.0 / (kPi * x * y) *
         (0.5 * std::log((1.0 + x2) * (1.0 + y2) / (1.0 + x2 + y2)) +
          x * std::sqrt(1.0 + y2) * std::atan(x / std::sqrt(1.0 + y2)) +
          y * std::sqrt(1.0 + x2) * std::atan(y / std::sqrt(1.0 + x2)) - x * std::atan(x) -
          y * std::atan(y));
}

// C-14: from a w × l rectangle to an h × l rectangle perpendicular to it,
// sharing the edge of length l.
inline double PerpendicularRectanglesFormFactor(double w, double h, double l) {
  const double W = w / l, H = h / l;
  const double W2 = W * W, H2 = H * H, R = std::sqrt(W2 + H2);
  const double log_term = std::log((1.0 + W2) * (1.0 + H2) / (1.0 + W2 + H2)) +
                          W2 * std::log(W2 * (1.0 + W2 + H2) / ((1.0 + W2) * (W2 + H2))) +
                          H2 * std::log(H2 * (1.0 + H2 + W2) / ((1.0 + H2) * (H2 + W2)));
  return (W * std::atan(1.0 / W) + H * std::atan(1.0 / H) - R * std::atan(1.0 / R) +
          0.25 * log_term) /
         (kPi * W);
}

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_ANALYTIC_FORM_FACTORS_H_
