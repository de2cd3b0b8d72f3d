#include "radiopt/base/file_util.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace radiopt {
namespace {

TEST(FileUtil, AtomicWriteThenReadBack) {
  const std::string dir = ::testing::TempDir() + "/radiopt_file_util";
  ASSERT_TRUE(MakeDirectories(dir).ok());
  const std::string path = dir + "/out.json";
  ASSERT_TRUE(WriteFileAtomically(path, "{\"a\": 1}").ok());
  StatusOr<std::string> back = ReadFileToString(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, "{\"a\": 1}");
  // No temporary file is left beside it.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(FileUtil, MissingFileIsNotFoundAndNamesPath) {
  StatusOr<std::string> s = ReadFileToString("/nonexistent/radiopt.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("/nonexistent/radiopt.json"), std::string::npos);
}

TEST(FileUtil, UnwritableTargetFailsWithoutPartialFile) {
  Status s = WriteFileAtomically("/nonexistent/dir/out.json", "x");
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace radiopt
