// The benchmark harness's one number formatter (bench/): how every number in
// its tables, CSV files and plot data is written, so columns agree.
//
//   FormatNumber(0.012345)        "0.0123"   (3 significant digits)
//   FormatNumber(0.012345, 6)     "0.012345"
//   FormatSeconds(1.5)            "1.500"    (millisecond resolution)
//   FormatPercent(0.0055)         "0.55%"
//   FormatNumber(NaN)             "-"        (a value that could not be computed)
//
// Pure functions; thread-safe.
#ifndef RADIOPT_BENCH_FORMAT_H_
#define RADIOPT_BENCH_FORMAT_H_

#include <string>

namespace radiopt {

// `precision` significant digits, shortest form (as std::ostream does).
std::string FormatNumber(double value, int precision = 3);
// Fixed, three decimals: seconds with millisecond resolution.
std::string FormatSeconds(double value_s);
// A fraction as a percentage with three significant digits and "%".
std::string FormatPercent(double fraction);

}  // namespace radiopt

#endif  // RADIOPT_BENCH_FORMAT_H_
