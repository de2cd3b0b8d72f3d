#include "radiopt/base/json_parse.h"

#include <gtest/gtest.h>

#include <string>

namespace radiopt {
namespace {

TEST(ParseJson, ValidTextParses) {
  StatusOr<nlohmann::json> doc = ParseJson(R"({"a": [1, 2.5], "b": "x"})", "f.json");
  ASSERT_TRUE(doc.ok()) << doc.status();
  EXPECT_EQ((*doc)["a"][1].get<double>(), 2.5);
  EXPECT_EQ((*doc)["b"].get<std::string>(), "x");
}

TEST(ParseJson, SyntaxErrorNamesTheFileAndWhere) {
  StatusOr<nlohmann::json> doc = ParseJson("{\"a\": 1,\n", "goals.json");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(doc.status().code(), StatusCode::kInvalidArgument);
  const std::string message(doc.status().message());
  EXPECT_EQ(message.rfind("goals.json: not valid JSON: [json.exception.parse_error.101]", 0), 0u)
      << message;
  EXPECT_NE(message.find("line 2"), std::string::npos) << message;
}

TEST(ParseJson, NumberBeyondDoubleIsAnErrorNotAnException) {
  StatusOr<nlohmann::json> doc = ParseJson(R"({"weight": 1e400})", "goals.json");
  ASSERT_FALSE(doc.ok());
  EXPECT_NE(doc.status().message().find(
                "goals.json: not valid JSON: [json.exception.out_of_range.406] number overflow"),
            std::string::npos)
      << doc.status();
}

TEST(ParseJson, EmptyTextAndEmptyContext) {
  StatusOr<nlohmann::json> doc = ParseJson("", "");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(std::string(doc.status().message()).rfind("not valid JSON: ", 0), 0u) << doc.status();
}

TEST(ParseJson, MessageIsOneLine) {
  // A raw newline inside a string is invalid JSON; the message stays one line.
  StatusOr<nlohmann::json> doc = ParseJson("{\"a\n\": 1}", "f.json");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(std::string(doc.status().message()).find('\n'), std::string::npos) << doc.status();
}

TEST(ParseJson, OrderedJsonKeepsKeyOrder) {
  StatusOr<nlohmann::ordered_json> doc =
      ParseJson<nlohmann::ordered_json>(R"({"z": 1, "a": 2})", "f");
  ASSERT_TRUE(doc.ok()) << doc.status();
  EXPECT_EQ(doc->begin().key(), "z");
  EXPECT_EQ(doc->dump(), R"({"z":1,"a":2})");
}

TEST(ReadJsonFile, MissingFileIsNotFoundAndBadFileNamesThePath) {
  const std::string dir = ::testing::TempDir();
  StatusOr<nlohmann::json> missing = ReadJsonFile(dir + "/radiopt_no_such_file.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);

  const std::string path = dir + "/radiopt_json_parse_test.json";
  ASSERT_TRUE(WriteFileAtomically(path, "[1, 2").ok());
  StatusOr<nlohmann::json> bad = ReadJsonFile(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(std::string(bad.status().message()).rfind(path + ": not valid JSON: ", 0), 0u)
      << bad.status();

  ASSERT_TRUE(WriteFileAtomically(path, "[1, 2]").ok());
  StatusOr<nlohmann::json> good = ReadJsonFile(path);
  ASSERT_TRUE(good.ok()) << good.status();
  EXPECT_EQ(good->size(), 2u);
}

TEST(ParseJsonList, ReturnsTheListOrSaysWhatIsWrong) {
  StatusOr<nlohmann::json> list = ParseJsonList(R"({"points": [1, 2, 3]})", "p.json", "points");
  ASSERT_TRUE(list.ok()) << list.status();
  EXPECT_EQ(list->size(), 3u);

  StatusOr<nlohmann::json> not_object = ParseJsonList("[1]", "p.json", "points");
  EXPECT_EQ(not_object.status().message(), "p.json: top level must be an object");

  StatusOr<nlohmann::json> both =
      ParseJsonList(R"({"point": [], "points": 4})", "p.json", "points");
  EXPECT_EQ(both.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(both.status().message(),
            "p.json: unknown key 'point' (expected 'points')\n"
            "p.json: 'points' must be an array");

  StatusOr<nlohmann::json> missing = ParseJsonList("{}", "p.json", "points");
  EXPECT_EQ(missing.status().message(), "p.json: 'points' must be an array");

  StatusOr<nlohmann::json> bad = ParseJsonList("{", "p.json", "points");
  EXPECT_EQ(std::string(bad.status().message()).rfind("p.json: not valid JSON: ", 0), 0u);
}

}  // namespace
}  // namespace radiopt
