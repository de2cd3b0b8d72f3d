// What the sanitizer tree (README "Hardening") still checks now that Eigen's
// headers are exempt from UBSan (cmake/sanitizer_ignorelist.txt): a memory
// error inside Eigen's code is AddressSanitizer's, and undefined behaviour in
// radiopt's own code is UBSan's. Outside a sanitizer build the tests skip.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <climits>
#include <vector>

namespace radiopt {
namespace {

#if defined(__has_feature)
#if __has_feature(address_sanitizer) && __has_feature(undefined_behavior_sanitizer)
#define RADIOPT_TEST_SANITIZED 1
#endif
#endif

// One coefficient past the end of a heap buffer, read by Eigen's own
// vectorised sum (packet loads from the Eigen headers).
double SumOnePastTheEnd(int extra) {
  std::vector<double> buffer(3, 1.0);
  const Eigen::Map<const Eigen::VectorXd> view(buffer.data(), 3 + extra);
  return view.sum();
}

int AddOne(volatile int x) { return x + 1; }

TEST(SanitizerCoverage, AddressSanitizerSeesAReadPastTheEndInsideEigen) {
#ifndef RADIOPT_TEST_SANITIZED
  GTEST_SKIP() << "not a sanitizer build";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EQ(SumOnePastTheEnd(0), 3.0);
  EXPECT_DEATH(SumOnePastTheEnd(1), "AddressSanitizer: heap-buffer-overflow");
#endif
}

TEST(SanitizerCoverage, UndefinedBehaviourInRadioptsCodeIsStillCaught) {
#ifndef RADIOPT_TEST_SANITIZED
  GTEST_SKIP() << "not a sanitizer build";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EQ(AddOne(41), 42);
  EXPECT_DEATH(AddOne(INT_MAX), "signed integer overflow");
#endif
}

}  // namespace
}  // namespace radiopt
