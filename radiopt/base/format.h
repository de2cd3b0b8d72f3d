// The one number formatter: how radiopt writes a number for a person, in
// error messages, term names, tables, CSV files and picture captions.
//
//   FormatNumber(0.1)                 "0.1"        (10 significant digits)
//   FormatNumber(0.012345, 3)         "0.0123"
//   FormatNumber(1e-12)               "1e-12"
//   FormatNumber(NaN)                 "nan"        (also "inf", "-inf")
//   FormatFixed(1.5, 3)               "1.500"
//   FormatPercent(0.0055)             "0.55%"
//
// FormatNumber is printf's %.*g (the shortest of fixed and exponent form,
// trailing zeros dropped), the same text std::ostream writes with that
// precision. The default of 10 digits shows a value as a person typed it
// (0.1 stays "0.1", 0.1234567 is not rounded to 0.123457) without the
// round-off tail a 17-digit form shows. Non-finite values are always "nan",
// "inf" or "-inf" (never "-nan"). Pure functions; thread-safe.
#ifndef RADIOPT_BASE_FORMAT_H_
#define RADIOPT_BASE_FORMAT_H_

#include <string>

namespace radiopt {

// `significant_digits` (clamped to 1..17) significant digits, shortest form.
std::string FormatNumber(double value, int significant_digits = 10);

// Fixed point with `decimals` (clamped to 0..20) digits after the point.
std::string FormatFixed(double value, int decimals);

// A fraction as a percentage: FormatNumber(100 * fraction, digits) + "%";
// "nan" for NaN.
std::string FormatPercent(double fraction, int significant_digits = 3);

}  // namespace radiopt

#endif  // RADIOPT_BASE_FORMAT_H_
