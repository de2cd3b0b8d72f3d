#include "radiopt/batch/manifest.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "radiopt/base/error_list.h"
#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/luminaire_choice.h"

namespace radiopt {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::string Resolve(const std::string& folder, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(folder) / p;
  return p.lexically_normal().string();
}

// The existing file a list entry names, resolved, or nullopt (with an error).
std::optional<std::string> ExistingFile(const json& entry, const std::string& where,
                                        const std::string& folder, ErrorList* errors) {
  if (!entry.is_string() || entry.get<std::string>().empty()) {
    errors->Add(where, "must be a file name");
    return std::nullopt;
  }
  const std::string path = Resolve(folder, entry.get<std::string>());
  if (!fs::is_regular_file(path)) {
    errors->Add(where, "no file '" + path + "'");
    return std::nullopt;
  }
  return path;
}

// A list of existing files under `key`.
std::vector<std::string> ReadPathList(const json& doc, const char* key, const std::string& folder,
                                      ErrorList* errors) {
  std::vector<std::string> paths;
  if (!doc.contains(key)) {
    errors->Add(key, "is required (a list of file names)");
    return paths;
  }
  const json& list = doc[key];
  if (!list.is_array() || list.empty()) {
    errors->Add(key, "must be a non-empty list of file names");
    return paths;
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = std::string(key) + "[" + std::to_string(i) + "]";
    if (std::optional<std::string> path = ExistingFile(list[i], where, folder, errors))
      paths.push_back(*path);
  }
  return paths;
}

std::optional<Vec3> ReadPoint(const json& value, const std::string& where, ErrorList* errors) {
  if (!value.is_array() || value.size() != 3) {
    errors->Add(where, "must be [x, y, z] in metres");
    return std::nullopt;
  }
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    if (!value[k].is_number() || !std::isfinite(value[k].get<double>())) {
      errors->Add(where, "must be [x, y, z] of finite numbers");
      return std::nullopt;
    }
    p[k] = value[k].get<double>();
  }
  return p;
}

std::vector<BatchRoom> ReadRooms(const json& doc, ErrorList* errors) {
  std::vector<BatchRoom> rooms;
  if (!doc.contains("rooms")) return rooms;
  const json& list = doc["rooms"];
  if (!list.is_array() || list.empty()) {
    errors->Add("rooms", "must be a non-empty list of {\"name\", \"min\", \"max\"}");
    return rooms;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "rooms[" + std::to_string(i) + "]";
    const json& room = list[i];
    if (!room.is_object()) {
      errors->Add(where, "must be {\"name\", \"min\", \"max\"}");
      continue;
    }
    for (const auto& [key, value] : room.items())
      if (key != "name" && key != "min" && key != "max")
        errors->Add(where + "." + key, "unknown key (expected name, min, max)");
    BatchRoom r;
    if (!room.contains("name") || !room["name"].is_string() ||
        room["name"].get<std::string>().empty()) {
      errors->Add(where + ".name", "is required (a non-empty string)");
    } else {
      r.name = room["name"].get<std::string>();
      if (!names.insert(r.name).second) errors->Add(where + ".name", "'" + r.name + "' repeats");
    }
    std::optional<Vec3> lo, hi;
    if (room.contains("min"))
      lo = ReadPoint(room["min"], where + ".min", errors);
    else
      errors->Add(where + ".min", "is required");
    if (room.contains("max"))
      hi = ReadPoint(room["max"], where + ".max", errors);
    else
      errors->Add(where + ".max", "is required");
    if (lo && hi) {
      if (!((*lo).array() < (*hi).array()).all()) {
        errors->Add(where, "min must be less than max on every axis");
        continue;
      }
      r.box = {*lo, *hi};
      rooms.push_back(r);
    }
  }
  return rooms;
}

// One "photometry" key: a light selector and the product files to try.
struct ProductAxis {
  std::string selector;
  std::vector<std::string> files;  // Absolute.
};

using TableCache = std::map<std::string, std::shared_ptr<const PhotometricTable>>;

// "photometry": {selector: [files]}, every file read once into `tables`.
std::vector<ProductAxis> ReadProducts(const json& doc, const std::string& folder,
                                      TableCache* tables, ErrorList* errors) {
  std::vector<ProductAxis> axes;
  if (!doc.contains("photometry")) return axes;
  const json& products = doc["photometry"];
  if (!products.is_object() || products.empty()) {
    errors->Add("photometry",
                "must be an object of {\"light selector\": [\"product.ies\", \"product.ldt\"]}");
    return axes;
  }
  for (const auto& [selector, files] : products.items()) {
    const std::string where = "photometry." + selector;
    if (selector.empty()) {
      errors->Add("photometry", "a key is empty (expected light names or prefixes ending in '*')");
      continue;
    }
    if (!files.is_array() || files.empty()) {
      errors->Add(where, "must be a non-empty list of .ies / .ldt files");
      continue;
    }
    ProductAxis axis{selector, {}};
    for (size_t i = 0; i < files.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      const std::optional<std::string> existing = ExistingFile(files[i], at, folder, errors);
      if (!existing) continue;
      const std::string& path = *existing;
      if (!tables->count(path)) {
        StatusOr<PhotometricTable> table = ReadPhotometryFile(path);
        if (!table.ok()) {
          errors->Add(at, table.status().message());
          continue;
        }
        if (!(table->flux_lm > 0.0)) {
          errors->Add(at, "'" + path + "' has no light (integrated flux 0 lm)");
          continue;
        }
        tables->emplace(path, std::make_shared<const PhotometricTable>(*std::move(table)));
      }
      axis.files.push_back(path);
    }
    axes.push_back(std::move(axis));
  }
  return axes;
}

// The product axes against one scene: a .gltf (not .glb: its copy is
// rewritten as JSON), every selector naming photometric lights, no light
// named twice, no efficacy in the glTF beside a product that gives power.
void CheckProductsAgainstScene(const Scene& scene, const std::string& scene_path,
                               const std::vector<ProductAxis>& axes, const TableCache& tables,
                               ErrorList* errors) {
  StatusOr<std::string> text = ReadFileToString(scene_path);
  if (text.ok() && text->compare(0, 4, "glTF") == 0)
    errors->Add("photometry", scene_path +
                                  " is a binary glTF (.glb); product choice rewrites .gltf "
                                  "(JSON) scenes only: export it as .gltf");
  std::map<int, std::string> claimed;
  for (const ProductAxis& axis : axes) {
    const std::string where = "photometry." + axis.selector;
    StatusOr<std::vector<int>> lights = MatchLights(scene, axis.selector, scene_path);
    if (!lights.ok()) {
      errors->Add(where, lights.status().message());
      continue;
    }
    for (int light : *lights) {
      const Light& l = scene.lights[light];
      auto [it, fresh] = claimed.emplace(light, axis.selector);
      if (!fresh)
        errors->Add(where, scene_path + ": light '" + l.name + "' is also named by '" + it->second +
                               "' (a light takes one product)");
      const bool efficacy_from_gltf =
          l.luminous_efficacy_lm_per_w && l.photometry && !(l.photometry->input_power_w > 0.0);
      for (const std::string& file : axis.files)
        if (efficacy_from_gltf && tables.at(file)->input_power_w > 0.0)
          errors->Add(where, scene_path + ": light '" + l.name +
                                 "' sets extras.radiopt.luminous_efficacy_lm_per_w, which "
                                 "excludes a product that gives its input power ('" +
                                 file + "')");
    }
  }
}

std::vector<std::pair<std::string, json>> ReadSweep(const json& doc, ErrorList* errors) {
  std::vector<std::pair<std::string, json>> axes;
  if (!doc.contains("sweep")) return axes;
  const json& sweep = doc["sweep"];
  if (!sweep.is_object()) {
    errors->Add("sweep", "must be an object of {\"dotted.goals.key\": [values]}");
    return axes;
  }
  for (const auto& [key, values] : sweep.items()) {
    const std::string where = "sweep." + key;
    if (key.empty() || key.front() == '.' || key.back() == '.' ||
        key.find("..") != std::string::npos) {
      errors->Add(where, "must be a dotted key into goals.json such as \"objective.energy\"");
      continue;
    }
    if (!values.is_array() || values.empty()) {
      errors->Add(where, "must be a non-empty list of values");
      continue;
    }
    axes.emplace_back(key, values);
  }
  return axes;
}

// Adds each line of a reader's (possibly multi-line) message under `where`.
void AddEachLine(ErrorList* errors, const std::string& where, const std::string& message) {
  size_t start = 0;
  while (start <= message.size()) {
    const size_t end = std::min(message.find('\n', start), message.size());
    if (end > start) errors->Add(where, message.substr(start, end - start));
    start = end + 1;
  }
}

bool IsIndex(const std::string& segment) {
  return !segment.empty() && segment.size() < 9 &&
         segment.find_first_not_of("0123456789") == std::string::npos;
}

}  // namespace

Status SetDottedKey(json* goals, const std::string& key, const json& value) {
  json* node = goals;
  std::string walked;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string segment =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const bool last = dot == std::string::npos;
    const std::string here = walked.empty() ? std::string("the top level") : "'" + walked + "'";
    if (segment.empty()) return InvalidArgumentError(key + ": empty step in the dotted key");
    if (node->is_array()) {
      if (!IsIndex(segment) || std::stoul(segment) >= node->size())
        return InvalidArgumentError(key + ": " + here + " is a list of " +
                                    std::to_string(node->size()) + " entries; '" + segment +
                                    "' is not a position in it");
      node = &(*node)[std::stoul(segment)];
    } else if (node->is_object()) {
      if (!node->contains(segment) && !last) (*node)[segment] = json::object();
      node = &(*node)[segment];
    } else {
      return InvalidArgumentError(key + ": " + here + " holds " + node->type_name() +
                                  ", not an object or a list");
    }
    walked += (walked.empty() ? "" : ".") + segment;
    if (last) break;
    start = dot + 1;
  }
  *node = value;
  return OkStatus();
}

StatusOr<std::vector<BatchTask>> ExpandManifest(const std::string& text, const std::string& context,
                                                const std::string& folder, bool check_goals) {
  ErrorList errors(context);
  StatusOr<json> parsed = ParseJson<json>(text, context);
  if (!parsed.ok()) return parsed.status();
  json doc = std::move(parsed).value();
  if (!doc.is_object()) {
    errors.AddFileLevel("must be a JSON object with \"scenes\" and \"goals\"");
    return errors.ToStatus();
  }
  static const std::set<std::string> kKeys = {"description", "scenes", "goals",          "rooms",
                                              "photometry",  "sweep",  "max_iterations", "images"};
  for (const auto& [key, value] : doc.items())
    if (!kKeys.count(key))
      errors.Add(key,
                 "unknown key (expected description, scenes, goals, rooms, photometry, sweep, "
                 "max_iterations, images)");
  const std::vector<std::string> scenes = ReadPathList(doc, "scenes", folder, &errors);
  const std::vector<std::string> goals = ReadPathList(doc, "goals", folder, &errors);
  const std::vector<BatchRoom> rooms = ReadRooms(doc, &errors);
  TableCache tables;
  const std::vector<ProductAxis> products = ReadProducts(doc, folder, &tables, &errors);
  const std::vector<std::pair<std::string, json>> sweep = ReadSweep(doc, &errors);
  int max_iterations = -1;
  if (doc.contains("max_iterations")) {
    const json& m = doc["max_iterations"];
    if (!m.is_number_integer() || m.get<long long>() < 0 || m.get<long long>() > 100000)
      errors.Add("max_iterations", "must be an integer in 0..100000");
    else
      max_iterations = m.get<int>();
  }
  bool images = true;
  if (doc.contains("images")) {
    if (!doc["images"].is_boolean())
      errors.Add("images", "must be true or false");
    else
      images = doc["images"].get<bool>();
  }
  if (!errors.empty()) return errors.ToStatus();

  // Each goals file must take every sweep value (checked once per file and key).
  std::vector<std::string> goals_texts;
  for (size_t g = 0; g < goals.size(); ++g) {
    StatusOr<std::string> goals_text = ReadFileToString(goals[g]);
    if (!goals_text.ok()) {
      errors.Add("goals[" + std::to_string(g) + "]", goals_text.status().message());
      continue;
    }
    goals_texts.push_back(*goals_text);
    StatusOr<json> goals_doc = ParseJson<json>(*goals_text, goals[g]);
    if (!goals_doc.ok()) continue;  // The goals reader says why, below.
    for (const auto& [key, values] : sweep) {
      Status set = SetDottedKey(&*goals_doc, key, values[0]);
      if (!set.ok()) errors.Add("sweep." + key, goals[g] + ": " + set.message());
    }
  }
  if (!errors.empty()) return errors.ToStatus();

  std::vector<BatchTask> tasks;
  const size_t room_count = rooms.empty() ? 1 : rooms.size();
  // The photometry lists, then the sweep lists: the last varies fastest.
  std::vector<size_t> axis_sizes;
  for (const ProductAxis& axis : products) axis_sizes.push_back(axis.files.size());
  for (const auto& axis : sweep) axis_sizes.push_back(axis.second.size());
  size_t combinations = 1;
  for (size_t size : axis_sizes) combinations *= size;
  constexpr size_t kMaxTasks = 100000;
  if (scenes.size() * room_count * goals.size() * combinations > kMaxTasks) {
    errors.AddFileLevel("the product of the lists is more than " + std::to_string(kMaxTasks) +
                        " tasks");
    return errors.ToStatus();
  }
  for (const std::string& scene : scenes) {
    for (size_t r = 0; r < room_count; ++r) {
      for (const std::string& goal : goals) {
        for (size_t c = 0; c < combinations; ++c) {
          BatchTask task;
          task.index = static_cast<int>(tasks.size());
          task.scene_path = scene;
          task.goals_path = goal;
          if (!rooms.empty()) task.room = rooms[r];
          size_t rest = c;
          std::vector<size_t> pick(axis_sizes.size());
          for (size_t a = axis_sizes.size(); a-- > 0;) {  // Last key fastest.
            pick[a] = rest % axis_sizes[a];
            rest /= axis_sizes[a];
          }
          for (size_t a = 0; a < products.size(); ++a)
            task.products.emplace_back(products[a].selector, products[a].files[pick[a]]);
          for (size_t a = 0; a < sweep.size(); ++a)
            task.settings.emplace_back(sweep[a].first, sweep[a].second[pick[products.size() + a]]);
          task.max_iterations = max_iterations;
          task.images = images;
          tasks.push_back(std::move(task));
        }
      }
    }
  }
  if (!check_goals) return tasks;

  // The product axes against each scene, once.
  std::map<std::string, StatusOr<Scene>> scene_cache;
  if (!products.empty()) {
    for (const std::string& scene_path : scenes) {
      auto found = scene_cache.emplace(scene_path, ReadGltfScene(scene_path)).first;
      if (found->second.ok())
        CheckProductsAgainstScene(*found->second, scene_path, products, tables, &errors);
    }
    if (!errors.empty()) return errors.ToStatus();
  }

  // Every task's goals through the goals reader, against its (re-producted,
  // cropped) scene; each scene is read once.
  for (const BatchTask& task : tasks) {
    const std::string where = "task " + std::to_string(task.index);
    auto found = scene_cache.find(task.scene_path);
    if (found == scene_cache.end())
      found = scene_cache.emplace(task.scene_path, ReadGltfScene(task.scene_path)).first;
    if (!found->second.ok()) {
      AddEachLine(&errors, where, found->second.status().message());
      continue;
    }
    StatusOr<Scene> scene = *found->second;
    for (const auto& [selector, file] : task.products) {
      StatusOr<std::vector<int>> lights = MatchLights(*scene, selector, task.scene_path);
      Status replaced = lights.ok()
                            ? ReplaceLightPhotometry(&*scene, *lights, tables.at(file), file)
                            : lights.status();
      if (!replaced.ok()) AddEachLine(&errors, where, replaced.message());
    }
    if (task.room) {
      scene =
          CropScene(*scene, task.room->box, task.scene_path + " room '" + task.room->name + "'");
      if (!scene.ok()) {
        AddEachLine(&errors, where, scene.status().message());
        continue;
      }
    }
    StatusOr<std::string> text = TaskGoalsText(task);
    if (!text.ok()) {
      AddEachLine(&errors, where, text.status().message());
      continue;
    }
    std::string goals_context = task.goals_path;
    for (const auto& [selector, file] : task.products)
      goals_context += " photometry." + selector + "=" + fs::path(file).filename().string();
    for (const auto& [key, value] : task.settings) goals_context += " " + key + "=" + value.dump();
    StatusOr<Goals> parsed = ParseGoals(*text, goals_context, *scene);
    if (!parsed.ok()) AddEachLine(&errors, where, parsed.status().message());
    if (errors.size() >= 20) break;  // The same mistake in every task says nothing more.
  }
  if (!errors.empty()) return errors.ToStatus();
  return tasks;
}

StatusOr<std::vector<BatchTask>> PlanBatch(const std::string& manifest_path) {
  StatusOr<std::string> text = ReadFileToString(manifest_path);
  if (!text.ok()) return text.status();
  const std::string folder = fs::absolute(manifest_path).parent_path().string();
  return ExpandManifest(*text, manifest_path, folder);
}

StatusOr<std::string> TaskGoalsText(const BatchTask& task) {
  StatusOr<std::string> text = ReadFileToString(task.goals_path);
  if (!text.ok()) return text.status();
  if (task.settings.empty()) return *text;  // Byte for byte what the file says.
  StatusOr<json> doc = ParseJson<json>(*text, task.goals_path);
  if (!doc.ok()) return *text;  // Left to the goals reader's message.
  for (const auto& [key, value] : task.settings) {
    Status set = SetDottedKey(&*doc, key, value);
    if (!set.ok()) return Status(set.code(), task.goals_path + ": " + set.message());
  }
  return doc->dump(2) + "\n";
}

json TaskToJson(const BatchTask& task) {
  json j;
  j["index"] = task.index;
  j["scene"] = task.scene_path;
  j["goals"] = task.goals_path;
  if (task.room) {
    const Vec3& lo = task.room->box.min_m;
    const Vec3& hi = task.room->box.max_m;
    j["room"] = {{"name", task.room->name},
                 {"min", {lo.x(), lo.y(), lo.z()}},
                 {"max", {hi.x(), hi.y(), hi.z()}}};
  }
  if (!task.products.empty()) {
    j["products"] = json::object();
    for (const auto& [selector, file] : task.products) j["products"][selector] = file;
  }
  j["settings"] = json::object();
  for (const auto& [key, value] : task.settings) j["settings"][key] = value;
  j["max_iterations"] = task.max_iterations;
  j["images"] = task.images;
  return j;
}

Status WriteTasksJsonl(const std::string& path, const std::vector<BatchTask>& tasks) {
  std::string text;
  for (const BatchTask& task : tasks) text += TaskToJson(task).dump() + "\n";
  return WriteFileAtomically(path, text);
}

StatusOr<std::vector<BatchTask>> ReadTasksJsonl(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok())
    return Status(text.status().code(),
                  text.status().message() + " (run radiopt_batch plan first)");
  std::vector<BatchTask> tasks;
  size_t start = 0;
  int line_number = 0;
  while (start < text->size()) {
    size_t end = text->find('\n', start);
    if (end == std::string::npos) end = text->size();
    const std::string line = text->substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    const StatusOr<json> parsed = ParseJson<json>(line, "");
    if (!parsed.ok())
      return InvalidArgumentError(where + "not a task line (" + parsed.status().message() + ")");
    const json& j = *parsed;
    try {
      BatchTask task;
      task.index = j.at("index").get<int>();
      task.scene_path = j.at("scene").get<std::string>();
      task.goals_path = j.at("goals").get<std::string>();
      if (j.contains("room")) {
        const json& room = j["room"];
        BatchRoom r;
        r.name = room.at("name").get<std::string>();
        for (int k = 0; k < 3; ++k) {
          r.box.min_m[k] = room.at("min").at(k).get<double>();
          r.box.max_m[k] = room.at("max").at(k).get<double>();
        }
        task.room = r;
      }
      if (j.contains("products"))
        for (const auto& [selector, file] : j["products"].items())
          task.products.emplace_back(selector, file.get<std::string>());
      for (const auto& [key, value] : j.at("settings").items())
        task.settings.emplace_back(key, value);
      task.max_iterations = j.at("max_iterations").get<int>();
      task.images = j.at("images").get<bool>();
      if (task.index != static_cast<int>(tasks.size()))
        return InvalidArgumentError(where + "index " + std::to_string(task.index) + " where " +
                                    std::to_string(tasks.size()) + " was expected");
      tasks.push_back(std::move(task));
    } catch (const json::exception& e) {
      return InvalidArgumentError(where + "not a task line (" + e.what() + ")");
    }
  }
  if (tasks.empty()) return InvalidArgumentError(path + ": no tasks");
  return tasks;
}

}  // namespace radiopt
