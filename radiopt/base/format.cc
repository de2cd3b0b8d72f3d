#include "radiopt/base/format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace radiopt {
namespace {

// glibc prints a NaN with its sign bit as "-nan"; one spelling for all.
const char* NonFinite(double value) {
  if (std::isnan(value)) return "nan";
  return value > 0 ? "inf" : "-inf";
}

}  // namespace

std::string FormatNumber(double value, int significant_digits) {
  if (!std::isfinite(value)) return NonFinite(value);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", std::clamp(significant_digits, 1, 17), value);
  return buffer;
}

std::string FormatFixed(double value, int decimals) {
  if (!std::isfinite(value)) return NonFinite(value);
  // %.20f of 1e300 needs about 322 characters.
  char buffer[400];
  std::snprintf(buffer, sizeof buffer, "%.*f", std::clamp(decimals, 0, 20), value);
  return buffer;
}

std::string FormatPercent(double fraction, int significant_digits) {
  if (std::isnan(fraction)) return "nan";
  return FormatNumber(100.0 * fraction, significant_digits) + "%";
}

}  // namespace radiopt
