// Batch manifests (batch/): many optimisations described once, expanded into
// a fixed, numbered task list that a laptop, a Slurm job array or a
// Kubernetes indexed job works through.
//
// batch.json (every path relative to the manifest's folder; unknown keys are
// errors):
//
//   {"description": "free text",
//    "scenes": ["room.gltf"],                                 REQUIRED, >= 1
//    "goals": ["goals.json"],                                 REQUIRED, >= 1
//    "rooms": [{"name": "A", "min": [0, 0, -4], "max": [4, 3, 0]}],   crop boxes, m
//    "photometry": {"Downlight*": ["a.ldt", "b.ies"]},        products per luminaire group
//    "sweep": {"objective.energy": [1e-5, 1e-4, 1e-3],        dotted goals.json keys
//              "objective.clear": [0, 1]},
//    "max_iterations": 50,                                    radiopt_optimize's flag
//    "images": true}                                          radiopt_optimize's flag
//
// The task set is the product scenes × rooms × goals × each photometry list
// × each sweep list, in that order with the last key varying fastest;
// without "rooms" every task uses the whole scene.
// A photometry key is a light selector (luminaire_choice.h: names, or
// prefixes ending in '*', comma-separated) naming photometric lights of
// every scene; its list holds the products (.ies / .ldt files) to try for
// them, one task each: the task's scene is a copy of the glTF in which those
// lights use that file (product_scene.h). Each file is read and checked at
// plan time; two keys may not name the same light. A task's index (0 .. N-1) is its place in that
// product, so the same manifest always gives the same numbering.
// A sweep key is a path into goals.json, dot-separated: an object member
// (created if missing, so "objective.clear" adds a weight the file did not
// set) or an array position ("constraints.0.min"). The value is put into the
// goals JSON document before the goals reader sees it, so the reader stays
// the one validator of goals; PlanBatch runs it on every task.
//
// Example:
//   StatusOr<std::vector<BatchTask>> tasks = PlanBatch("batch/batch.json");
//   Status s = WriteTasksJsonl("out/batch/tasks.jsonl", *tasks);
//
// Thread safety: free functions on values; no shared state.
#ifndef RADIOPT_BATCH_MANIFEST_H_
#define RADIOPT_BATCH_MANIFEST_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/scene/crop.h"

namespace radiopt {

struct BatchRoom {
  std::string name;
  AxisAlignedBox box;
};

// One optimisation: everything radiopt_batch run needs, with absolute paths.
struct BatchTask {
  int index = -1;
  std::string scene_path;
  std::string goals_path;
  std::optional<BatchRoom> room;
  // Products in manifest order: {"Downlight*", "/abs/path/b.ies"}, ...
  std::vector<std::pair<std::string, std::string>> products;
  // Sweep values in manifest order: {"objective.energy", 1e-4}, ...
  std::vector<std::pair<std::string, nlohmann::ordered_json>> settings;
  int max_iterations = -1;  // -1 = goals.json's own.
  bool images = true;
};

// Reads and expands batch.json as above, and checks every task's goals
// against its (cropped) scene with the goals reader. InvalidArgument with one
// line per problem naming the file and the key ("batch.json: sweep.objective.energy[1]: ..."),
// NotFound when the manifest is missing.
StatusOr<std::vector<BatchTask>> PlanBatch(const std::string& manifest_path);

// The same from manifest text; `folder` resolves relative paths, `context`
// starts messages. With check_goals false the goals are not read (tests).
StatusOr<std::vector<BatchTask>> ExpandManifest(const std::string& text, const std::string& context,
                                                const std::string& folder, bool check_goals = true);

// Sets `value` at the dotted `key` of `goals` (a goals.json document), as
// above. InvalidArgument naming the key when a step is not an object or
// array, or an array position is out of range.
Status SetDottedKey(nlohmann::ordered_json* goals, const std::string& key,
                    const nlohmann::ordered_json& value);

// The task's goals.json text: the file with the task's settings applied.
StatusOr<std::string> TaskGoalsText(const BatchTask& task);

// tasks.jsonl: one JSON object per line, {"index", "scene", "goals",
// "room": {"name", "min", "max"} (if any), "products": {selector: file}
// (if any), "settings": {key: value},
// "max_iterations", "images"}, in index order.
nlohmann::ordered_json TaskToJson(const BatchTask& task);
Status WriteTasksJsonl(const std::string& path, const std::vector<BatchTask>& tasks);
// InvalidArgument naming the line for a malformed line or an index out of
// order; NotFound for a missing file (run plan first).
StatusOr<std::vector<BatchTask>> ReadTasksJsonl(const std::string& path);

}  // namespace radiopt

#endif  // RADIOPT_BATCH_MANIFEST_H_
