#include "radiopt/base/option_check.h"

#include <cmath>

#include "radiopt/base/format.h"

namespace radiopt {
namespace {

// Whole numbers (counts, pixel sizes) in full; everything else as typed.
std::string Value(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) return FormatFixed(v, 0);
  return FormatNumber(v);
}

}  // namespace

OptionCheck& OptionCheck::AtLeast(std::string_view option, double value, double bound) {
  return Require(value >= bound, option, value, ">= " + Value(bound));
}

OptionCheck& OptionCheck::Greater(std::string_view option, double value, double bound) {
  return Require(value > bound, option, value, "> " + Value(bound));
}

OptionCheck& OptionCheck::FiniteAtLeast(std::string_view option, double value, double bound) {
  return Require(std::isfinite(value) && value >= bound, option, value,
                 "finite and >= " + Value(bound));
}

OptionCheck& OptionCheck::FiniteGreater(std::string_view option, double value, double bound) {
  return Require(std::isfinite(value) && value > bound, option, value,
                 "finite and > " + Value(bound));
}

OptionCheck& OptionCheck::InRange(std::string_view option, double value, double lo, double hi) {
  return Require(value >= lo && value <= hi, option, value,
                 "in [" + Value(lo) + ", " + Value(hi) + "]");
}

OptionCheck& OptionCheck::InOpenRange(std::string_view option, double value, double lo, double hi) {
  return Require(value > lo && value < hi, option, value,
                 "in (" + Value(lo) + ", " + Value(hi) + ")");
}

OptionCheck& OptionCheck::Require(bool holds, std::string_view option, double value,
                                  std::string_view rule) {
  if (!holds) Fail(option, value, rule);
  return *this;
}

void OptionCheck::Fail(std::string_view option, double value, std::string_view rule) {
  if (!message_.empty()) message_ += "; ";
  if (!owner_.empty()) message_ += owner_ + ".";
  message_ += std::string(option) + " must be " + std::string(rule) + ", got " + Value(value);
}

Status OptionCheck::ToStatus() const {
  return message_.empty() ? OkStatus() : InvalidArgumentError(message_);
}

}  // namespace radiopt
