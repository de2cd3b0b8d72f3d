#include "radiopt/base/error_list.h"

#include <gtest/gtest.h>

namespace radiopt {
namespace {

TEST(EscapeControlCharacters, EscapesControlsAndKeepsEverythingElse) {
  EXPECT_EQ(EscapeControlCharacters("plain name"), "plain name");
  EXPECT_EQ(EscapeControlCharacters("a\nb\tc"), "a\\nb\\tc");
  EXPECT_EQ(EscapeControlCharacters(std::string("x\0y\x1f\x7f", 5)), "x\\x00y\\x1f\\x7f");
  EXPECT_EQ(EscapeControlCharacters("Fl\xc3\xbcr"), "Fl\xc3\xbcr");  // UTF-8 untouched.
  EXPECT_EQ(EscapeControlCharacters("\r"), "\\x0d");
}

TEST(ErrorList, EmptyIsOk) {
  ErrorList errors("room.gltf");
  EXPECT_TRUE(errors.empty());
  EXPECT_TRUE(errors.ToStatus().ok());
}

TEST(ErrorList, EveryLineStartsWithTheContextEvenWhenUserTextHasNewlines) {
  ErrorList errors("goals.json");
  errors.Add("variables[0].positio\n", "unknown key 'positio\n'");
  errors.AddFileLevel("not valid\nJSON");
  errors.Add("a", "b");
  const Status status = errors.ToStatus();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "goals.json: variables[0].positio\\n: unknown key 'positio\\n'\n"
            "goals.json: not valid\\nJSON\n"
            "goals.json: a: b");
  EXPECT_EQ(errors.size(), 3u);
}

TEST(ErrorList, CodeAndEmptyContextAndMergedLines) {
  ErrorList inner("scene.gltf");
  inner.Add("node 1", "first");
  inner.Add("node 2", "second");
  ErrorList outer("scene.gltf");
  outer.AddLinesOf(inner.ToStatus());
  outer.AddLinesOf(OkStatus());
  EXPECT_EQ(outer.ToStatus(StatusCode::kNotFound),
            Status(StatusCode::kNotFound, "scene.gltf: node 1: first\nscene.gltf: node 2: second"));

  ErrorList bare("");
  bare.Add("variables[3]", "bounds are empty");
  EXPECT_EQ(bare.ToStatus().message(), "variables[3]: bounds are empty");
}

}  // namespace
}  // namespace radiopt
