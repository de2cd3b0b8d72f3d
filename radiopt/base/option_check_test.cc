#include "radiopt/base/option_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace radiopt {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

std::string Message(const OptionCheck& check) { return std::string(check.ToStatus().message()); }

TEST(OptionCheck, PassingRulesGiveOk) {
  OptionCheck check("LightingModelOptions");
  check.InOpenRange("tolerance_relative", 0.5, 0, 1)
      .InRange("threads", 1024, 1, 1024)
      .AtLeast("max_solver_iterations", 1, 1)
      .Greater("max_time_s", kInf, 0)
      .FiniteAtLeast("offset_m", 0.0, 0)
      .FiniteGreater("area_m2", 1e-300, 0)
      .Require(true, "x", 1, "anything");
  EXPECT_TRUE(check.ok());
  EXPECT_TRUE(check.ToStatus().ok());
}

TEST(OptionCheck, MessageNamesOptionRuleAndValue) {
  OptionCheck check("LightingModelOptions");
  check.InOpenRange("tolerance_relative", 1.5, 0, 1);
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(check.ToStatus().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Message(check), "LightingModelOptions.tolerance_relative must be in (0, 1), got 1.5");
}

TEST(OptionCheck, EachRuleHasItsWording) {
  auto one = [](auto add) {
    OptionCheck check("O");
    add(check);
    return Message(check);
  };
  EXPECT_EQ(one([](OptionCheck& c) { c.AtLeast("n", 0, 1); }), "O.n must be >= 1, got 0");
  EXPECT_EQ(one([](OptionCheck& c) { c.Greater("t", 0, 0); }), "O.t must be > 0, got 0");
  EXPECT_EQ(one([](OptionCheck& c) { c.FiniteAtLeast("d", -0.25, 0); }),
            "O.d must be finite and >= 0, got -0.25");
  EXPECT_EQ(one([](OptionCheck& c) { c.FiniteGreater("a", kInf, 0); }),
            "O.a must be finite and > 0, got inf");
  EXPECT_EQ(one([](OptionCheck& c) { c.InRange("threads", 0, 1, 1024); }),
            "O.threads must be in [1, 1024], got 0");
  EXPECT_EQ(one([](OptionCheck& c) { c.InOpenRange("r", 1, 0, 1); }),
            "O.r must be in (0, 1), got 1");
  EXPECT_EQ(one([](OptionCheck& c) { c.Require(false, "max", 2, "> min = 3"); }),
            "O.max must be > min = 3, got 2");
}

TEST(OptionCheck, NanBreaksEveryRule) {
  const double nan = std::nan("");
  OptionCheck check("O");
  check.AtLeast("a", nan, 0)
      .Greater("b", nan, 0)
      .InRange("c", nan, 0, 1)
      .InOpenRange("d", nan, 0, 1);
  EXPECT_EQ(Message(check),
            "O.a must be >= 0, got nan; O.b must be > 0, got nan; O.c must be in [0, 1], got nan; "
            "O.d must be in (0, 1), got nan");
}

TEST(OptionCheck, InfinityPassesOnlyTheUnboundedRules) {
  OptionCheck check("O");
  check.AtLeast("a", kInf, 0).Greater("b", kInf, 0);
  EXPECT_TRUE(check.ok());
  check.FiniteAtLeast("c", kInf, 0).InRange("d", -kInf, 0, 1);
  EXPECT_EQ(Message(check),
            "O.c must be finite and >= 0, got inf; O.d must be in [0, 1], got -inf");
}

TEST(OptionCheck, NumbersAsTypedAndWithoutOwner) {
  OptionCheck check("");
  check.AtLeast("max_leaves", 1e20, 1e21).Greater("step", 0.1234567, 0.5);
  EXPECT_EQ(Message(check),
            "max_leaves must be >= 1e+21, got 1e+20; step must be > 0.5, got 0.1234567");
}

}  // namespace
}  // namespace radiopt
