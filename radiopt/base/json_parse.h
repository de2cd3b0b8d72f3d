// The one parse convention of radiopt's JSON readers (goals.json, grids.json,
// points.json, batch manifests and task lists, bench targets, the
// solution.json the reference tool compares with, the studio's goals):
//
//   StatusOr<nlohmann::json> root = ParseJson(text, "goals.json");
//   // InvalidArgument "goals.json: not valid JSON: [json.exception.parse_error.101] parse
//   //                  error at line 3, column 1: syntax error ..."
//   StatusOr<nlohmann::json> doc = ReadJsonFile("out/solution.json");  // NotFound, or as above.
//
// Every nlohmann::json::exception is caught, not only parse_error: a number
// beyond double range ("1e400") is an out_of_range, which once escaped a
// reader and terminated the tool. After parsing, a reader reports a problem
// of a key as "FILE: WHERE: WHAT" with WHERE the JSON path
// ("grids.json: grids[0].spacing_m: must be a number > 0"), all problems of
// one file at once (base/error_list.h). nlohmann's own text is kept, with
// control characters escaped, so the message says where the JSON broke.
//
// Works with nlohmann::json and nlohmann::ordered_json (the readers that
// write their input back keep its key order). Thread-safe.
#ifndef RADIOPT_BASE_JSON_PARSE_H_
#define RADIOPT_BASE_JSON_PARSE_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "radiopt/base/error_list.h"
#include "radiopt/base/file_util.h"
#include "radiopt/base/status.h"

namespace radiopt {

// `text` parsed, or InvalidArgument "context: not valid JSON: <nlohmann's
// message>" (one line, starting with `context` unless it is empty).
template <typename Json = nlohmann::json>
StatusOr<Json> ParseJson(std::string_view text, const std::string& context) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ErrorList errors(context);
    errors.AddFileLevel(std::string("not valid JSON: ") + e.what());
    return errors.ToStatus();
  }
}

// The file at `path` read (NotFound and the other errors of
// ReadFileToString) and parsed with ParseJson(text, path).
template <typename Json = nlohmann::json>
StatusOr<Json> ReadJsonFile(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseJson<Json>(*text, path);
}

// For files that hold one list ({"grids": [...]}, {"points": [...]}):
// ParseJson, then the top level must be an object whose only key is `key`,
// an array, which is returned. Otherwise InvalidArgument with one line per
// problem: "context: top level must be an object", "context: unknown key
// 'x' (expected 'KEY')", "context: 'KEY' must be an array".
template <typename Json = nlohmann::json>
StatusOr<Json> ParseJsonList(std::string_view text, const std::string& context,
                             const std::string& key) {
  StatusOr<Json> parsed = ParseJson<Json>(text, context);
  if (!parsed.ok()) return parsed.status();
  Json& root = *parsed;
  ErrorList errors(context);
  if (!root.is_object()) {
    errors.AddFileLevel("top level must be an object");
    return errors.ToStatus();
  }
  for (auto it = root.begin(); it != root.end(); ++it)
    if (it.key() != key)
      errors.AddFileLevel("unknown key '" + it.key() + "' (expected '" + key + "')");
  if (!root.contains(key) || !root[key].is_array())
    errors.AddFileLevel("'" + key + "' must be an array");
  if (!errors.empty()) return errors.ToStatus();
  return std::move(root[key]);
}

}  // namespace radiopt

#endif  // RADIOPT_BASE_JSON_PARSE_H_
