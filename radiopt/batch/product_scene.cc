#include "radiopt/batch/product_scene.h"

#include <cctype>
#include <filesystem>
#include <set>

#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/luminaire_choice.h"

namespace radiopt {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// The tilt file an IES file names ("TILT=<name>"), or "" for TILT=NONE,
// TILT=INCLUDE, an .ldt or an unreadable file (the reader says why later).
std::string TiltFileOf(const std::string& photometry_path) {
  std::string ext = fs::path(photometry_path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".ies") return "";
  StatusOr<std::string> text = ReadFileToString(photometry_path);
  if (!text.ok()) return "";
  const size_t at = text->find("TILT=");
  if (at == std::string::npos) return "";
  size_t end = text->find_first_of("\r\n", at);
  if (end == std::string::npos) end = text->size();
  std::string value = text->substr(at + 5, end - at - 5);
  while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.pop_back();
  if (value == "NONE" || value == "INCLUDE" || value.empty()) return "";
  return value;
}

// Copies `from` to `to` (its folders made), atomically.
Status CopyFile(const std::string& from, const std::string& to, const std::string& context) {
  StatusOr<std::string> bytes = ReadFileToString(from);
  if (!bytes.ok()) return Status(bytes.status().code(), context + ": " + bytes.status().message());
  RADIOPT_RETURN_IF_ERROR(MakeDirectories(fs::path(to).parent_path().string()));
  return WriteFileAtomically(to, *bytes);
}

// Copies a photometry file and the tilt file it names, if any.
Status CopyPhotometry(const std::string& from, const std::string& to, const std::string& context) {
  RADIOPT_RETURN_IF_ERROR(CopyFile(from, to, context));
  const std::string tilt = TiltFileOf(from);
  if (tilt.empty()) return OkStatus();
  const fs::path tilt_from = fs::path(from).parent_path() / tilt;
  if (!fs::is_regular_file(tilt_from)) return OkStatus();  // The reader names it.
  return CopyFile(tilt_from.string(), (fs::path(to).parent_path() / tilt).string(), context);
}

}  // namespace

StatusOr<std::string> WriteProductScene(const BatchTask& task, const std::string& folder) {
  const std::string& scene_path = task.scene_path;
  StatusOr<std::string> text = ReadFileToString(scene_path);
  if (!text.ok()) return text.status();
  if (text->compare(0, 4, "glTF") == 0)
    return InvalidArgumentError(scene_path +
                                ": a binary glTF (.glb); product choice rewrites .gltf scenes");
  StatusOr<json> parsed = ParseJson<json>(*text, scene_path);
  if (!parsed.ok()) return parsed.status();
  json gltf = *std::move(parsed);
  if (!gltf.is_object()) return InvalidArgumentError(scene_path + ": not a glTF JSON document");
  StatusOr<Scene> scene = ReadGltfScene(scene_path);
  if (!scene.ok()) return scene.status();
  const fs::path source_dir = fs::path(scene_path).parent_path();

  // The chosen products.
  std::set<int> rewritten_nodes;
  for (size_t k = 0; k < task.products.size(); ++k) {
    const auto& [selector, file] = task.products[k];
    const std::string context = scene_path + ": photometry." + selector;
    StatusOr<std::vector<int>> lights = MatchLights(*scene, selector, scene_path);
    if (!lights.ok()) return lights.status();
    const std::string uri =
        "products/" + std::to_string(k) + "/" + fs::path(file).filename().string();
    RADIOPT_RETURN_IF_ERROR(CopyPhotometry(file, folder + "/" + uri, context));
    for (int light : *lights) {
      const int node = scene->lights[light].gltf_node;
      if (node < 0 || node >= static_cast<int>(gltf["nodes"].size()))
        return InvalidArgumentError(context + ": light '" + scene->lights[light].name +
                                    "' has no glTF node");
      gltf["nodes"][node]["extras"]["radiopt"]["photometry"] = uri;
      rewritten_nodes.insert(node);
    }
  }

  // Everything else the glTF refers to, at the same relative path.
  std::set<std::string> copied;
  auto copy_beside = [&](const std::string& uri, bool photometry) -> Status {
    if (uri.empty() || uri.rfind("data:", 0) == 0 || !copied.insert(uri).second) return OkStatus();
    const fs::path relative = fs::path(uri).lexically_normal();
    if (relative.is_absolute() || relative.string().rfind("..", 0) == 0)
      return OkStatus();  // The reader refused it already; nothing to copy.
    const std::string from = (source_dir / relative).string(),
                      to = folder + "/" + relative.string();
    return photometry ? CopyPhotometry(from, to, scene_path) : CopyFile(from, to, scene_path);
  };
  for (const char* list : {"buffers", "images"})
    if (gltf.contains(list) && gltf[list].is_array())
      for (const json& item : gltf[list])
        if (item.is_object() && item.contains("uri") && item["uri"].is_string())
          RADIOPT_RETURN_IF_ERROR(copy_beside(item["uri"].get<std::string>(), false));
  if (gltf.contains("nodes") && gltf["nodes"].is_array()) {
    for (size_t n = 0; n < gltf["nodes"].size(); ++n) {
      const json& node = gltf["nodes"][n];
      if (rewritten_nodes.count(static_cast<int>(n)) || !node.contains("extras")) continue;
      const json radiopt = node["extras"].value("radiopt", json());
      if (radiopt.is_object() && radiopt.contains("photometry") &&
          radiopt["photometry"].is_string())
        RADIOPT_RETURN_IF_ERROR(copy_beside(radiopt["photometry"].get<std::string>(), true));
    }
  }
  const std::string out = folder + "/scene.gltf";
  RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(out, gltf.dump(1) + "\n"));
  return out;
}

}  // namespace radiopt
