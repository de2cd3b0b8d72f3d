// What the goal terms of objective_terms.cc and grid_terms.cc share.
#ifndef RADIOPT_OBJECTIVE_INTERNAL_GOAL_SCALE_H_
#define RADIOPT_OBJECTIVE_INTERNAL_GOAL_SCALE_H_

#include <limits>

namespace radiopt {
namespace objective_internal {

// A goal's value that cannot be computed.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The normaliser of a target: the target itself, or 1 for a target of 0
// (a violation of "<= 0 lux" is then measured in lux).
inline double Normaliser(double target) { return target > 0.0 ? target : 1.0; }

}  // namespace objective_internal
}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_INTERNAL_GOAL_SCALE_H_
