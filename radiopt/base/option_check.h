// OptionCheck: the one way an options struct checks its fields, in the manner
// of Ceres' OPTION_GE / OPTION_LT (solver.cc). Every message names the option,
// the rule and the value given, so a caller can fix it without reading code:
//
//   Status RadiosityOptions::Validate() const {
//     OptionCheck check("RadiosityOptions");
//     check.InOpenRange("tolerance_relative", tolerance_relative, 0, 1);
//     check.AtLeast("max_solver_iterations", max_solver_iterations, 1);
//     return check.ToStatus();
//   }
//
//   -> InvalidArgument
//      "RadiosityOptions.tolerance_relative must be in (0, 1), got 1.5"
//
// Every broken rule is reported, joined by "; ", so one run shows them all.
// NaN breaks every rule (each test is written as !(value OP bound)); an
// infinite value passes AtLeast/Greater unless the Finite... form is used.
// Numbers are written with FormatNumber (base/format.h); whole numbers below
// 1e15 in full ("1024", "-1").
//
// Thread safety: a value; use one OptionCheck per Validate() call.
#ifndef RADIOPT_BASE_OPTION_CHECK_H_
#define RADIOPT_BASE_OPTION_CHECK_H_

#include <string>
#include <string_view>

#include "radiopt/base/status.h"

namespace radiopt {

class OptionCheck {
 public:
  // `owner` names the struct ("RadiosityOptions"); messages say
  // "owner.option". An empty owner writes the option's name alone.
  explicit OptionCheck(std::string owner) : owner_(std::move(owner)) {}

  // value >= bound ("must be >= 1").
  OptionCheck& AtLeast(std::string_view option, double value, double bound);
  // value > bound ("must be > 0").
  OptionCheck& Greater(std::string_view option, double value, double bound);
  // value finite and >= bound ("must be finite and >= 0").
  OptionCheck& FiniteAtLeast(std::string_view option, double value, double bound);
  // value finite and > bound ("must be finite and > 0").
  OptionCheck& FiniteGreater(std::string_view option, double value, double bound);
  // lo <= value <= hi ("must be in [1, 1024]").
  OptionCheck& InRange(std::string_view option, double value, double lo, double hi);
  // lo < value < hi ("must be in (0, 1)").
  OptionCheck& InOpenRange(std::string_view option, double value, double lo, double hi);
  // Any other rule: when `holds` is false, adds "owner.option must be
  // <rule>, got value" (rule e.g. "finite and >= display_adaptation / 100").
  OptionCheck& Require(bool holds, std::string_view option, double value, std::string_view rule);

  bool ok() const { return message_.empty(); }
  // OK, or InvalidArgument with every broken rule.
  Status ToStatus() const;

 private:
  void Fail(std::string_view option, double value, std::string_view rule);

  std::string owner_;
  std::string message_;
};

}  // namespace radiopt

#endif  // RADIOPT_BASE_OPTION_CHECK_H_
