#include "radiopt/bench/format.h"

#include <gtest/gtest.h>

#include <cmath>

namespace radiopt {
namespace {

TEST(Format, NumbersSecondsPercent) {
  EXPECT_EQ(FormatNumber(0.012345), "0.0123");
  EXPECT_EQ(FormatNumber(0.012345, 6), "0.012345");
  EXPECT_EQ(FormatNumber(1e-12), "1e-12");
  EXPECT_EQ(FormatSeconds(1.5), "1.500");
  EXPECT_EQ(FormatSeconds(0.0004), "0.000");
  EXPECT_EQ(FormatPercent(0.0055), "0.55%");
  EXPECT_EQ(FormatPercent(0.12345), "12.3%");
  EXPECT_EQ(FormatNumber(std::nan("")), "-");
  EXPECT_EQ(FormatPercent(std::nan("")), "-");
}

}  // namespace
}  // namespace radiopt
