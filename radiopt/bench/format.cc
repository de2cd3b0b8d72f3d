#include "radiopt/bench/format.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace radiopt {

std::string FormatNumber(double value, int precision) {
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

std::string FormatSeconds(double value_s) {
  if (std::isnan(value_s)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value_s;
  return out.str();
}

std::string FormatPercent(double fraction) {
  if (std::isnan(fraction)) return "-";
  return FormatNumber(100.0 * fraction) + "%";
}

}  // namespace radiopt
