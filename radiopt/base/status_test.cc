#include "radiopt/base/status.h"

#include <gtest/gtest.h>

#include <memory>

#include "radiopt/base/types.h"

namespace radiopt {
namespace {

StatusOr<int> ParsePositive(int x) {
  if (x <= 0) return InvalidArgumentError("x must be positive, got " + std::to_string(x));
  return x;
}

Status AddPositive(int x, int* sum) {
  RADIOPT_ASSIGN_OR_RETURN(int value, ParsePositive(x));
  *sum += value;
  return OkStatus();
}

TEST(Status, DefaultIsOkAndCarriesNoMessage) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.ToString(), "OK");
  EXPECT_EQ(Status(StatusCode::kOk, "ignored").message(), "");
}

TEST(Status, ErrorNamesCodeAndMessage) {
  Status s = NotFoundError("room.gltf: no such file");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.ToString(), "NOT_FOUND: room.gltf: no such file");
}

TEST(StatusOr, HoldsValueOrError) {
  StatusOr<int> good = ParsePositive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  StatusOr<int> bad = ParsePositive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("-1"), std::string::npos);
}

TEST(StatusOr, MovesOutMoveOnlyValues) {
  StatusOr<std::unique_ptr<int>> p = std::make_unique<int>(7);
  ASSERT_TRUE(p.ok());
  std::unique_ptr<int> owned = std::move(p).value();
  EXPECT_EQ(*owned, 7);
}

TEST(StatusMacros, AssignOrReturnPropagatesFirstError) {
  int sum = 0;
  EXPECT_TRUE(AddPositive(2, &sum).ok());
  Status s = AddPositive(0, &sum);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(sum, 2);
}

TEST(Luminance, WhiteIsOneAndWeightsAreRec709) {
  EXPECT_NEAR(Luminance(Rgb(1, 1, 1)), 1.0, 1e-12);
  EXPECT_NEAR(Luminance(Rgb(0, 1, 0)), 0.7152, 1e-12);
}

}  // namespace
}  // namespace radiopt
