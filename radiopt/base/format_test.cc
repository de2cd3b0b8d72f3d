#include "radiopt/base/format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace radiopt {
namespace {

TEST(FormatNumber, ShowsTypedValuesAsTyped) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(500), "500");
  EXPECT_EQ(FormatNumber(-2.5), "-2.5");
  EXPECT_EQ(FormatNumber(0.1234567), "0.1234567");
  EXPECT_EQ(FormatNumber(1024), "1024");
  EXPECT_EQ(FormatNumber(0), "0");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.3333333333");
}

TEST(FormatNumber, SignificantDigitsAndExponentForm) {
  EXPECT_EQ(FormatNumber(0.012345, 3), "0.0123");
  EXPECT_EQ(FormatNumber(0.012345, 6), "0.012345");
  EXPECT_EQ(FormatNumber(1e-12), "1e-12");
  EXPECT_EQ(FormatNumber(1e300), "1e+300");
  EXPECT_EQ(FormatNumber(123456, 3), "1.23e+05");
  EXPECT_EQ(FormatNumber(2.0, 0), "2");                     // Clamped to 1 digit.
  EXPECT_EQ(FormatNumber(0.1, 40), "0.10000000000000001");  // Clamped to 17.
}

TEST(FormatNumber, NonFiniteHasOneSpelling) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(-std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(inf), "inf");
  EXPECT_EQ(FormatNumber(-inf), "-inf");
  EXPECT_EQ(FormatFixed(-std::nan(""), 2), "nan");
  EXPECT_EQ(FormatPercent(std::nan("")), "nan");
}

TEST(FormatFixed, Decimals) {
  EXPECT_EQ(FormatFixed(1.5, 3), "1.500");
  EXPECT_EQ(FormatFixed(0.0004, 3), "0.000");
  EXPECT_EQ(FormatFixed(789.5, 0), "790");
  EXPECT_EQ(FormatFixed(12.3456, 2), "12.35");
  EXPECT_EQ(FormatFixed(1e300, 20).size(), 301u + 1u + 20u);  // No truncation.
}

TEST(FormatPercent, ThreeSignificantDigits) {
  EXPECT_EQ(FormatPercent(0.0055), "0.55%");
  EXPECT_EQ(FormatPercent(0.12345), "12.3%");
  EXPECT_EQ(FormatPercent(0.12345, 5), "12.345%");
}

}  // namespace
}  // namespace radiopt
