#include "radiopt/bench/internal/bench_util.h"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace bench_internal {

using nlohmann::json;

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) {
    if (!item.empty()) parts.push_back(item);
  }
  return parts;
}

bool ParseDouble(const std::string& s, double* value) {
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(s.c_str(), &end);
  return errno == 0 && end != s.c_str() && *end == '\0' && std::isfinite(*value);
}

std::string Stem(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') + 1);
  return base.substr(0, base.find('.'));
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double ValueOrNan(const StatusOr<double>& value) { return value.ok() ? *value : std::nan(""); }

double Number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                               : std::numeric_limits<double>::quiet_NaN();
}

std::string CsvCell(const json& row, const std::string& key) {
  if (!row.contains(key) || row[key].is_null()) return "";
  const json& v = row[key];
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (char c : s) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_float()) return FormatNumber(v.get<double>(), 6);
  return v.dump();
}

json ChildJson(const ChildResult& child) {
  if (!child.ok) return {{"ok", false}, {"message", child.message}};
  return {{"peak_rss_mib", child.memory.peak_rss_mib},
          {"baseline_rss_mib", child.memory.baseline_rss_mib},
          {"peak_rss_is_per_run", child.memory.peak_rss_is_per_run}};
}

json ChildOutputJson(const ChildResult& child) {
  json result = ChildJson(child);
  if (!child.ok) return result;
  const StatusOr<json> parsed = ParseJson<json>(child.output, "");
  if (!parsed.ok() || !parsed->is_object())
    return {{"ok", false}, {"message", "child exited with status 0 and no result"}};
  result.update(*parsed);
  return result;
}

std::string GnuplotString(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

void Plot(const BenchContext& context, const std::string& name, const std::string& script,
          const std::string& variables) {
  const std::string gp = context.plan->options.out + "/" + name + ".gp";
  const std::string text = "# Written by radiopt_bench: the data and labels of " + name +
                           ".png,\n# drawn by the script loaded below.\n" + variables + "load " +
                           GnuplotString(context.plan->options.bench_dir + "/plots/" + script) +
                           "\n";
  if (!WriteFileAtomically(gp, text).ok()) {
    std::cerr << "radiopt_bench: could not write " << gp << "\n";
    return;
  }
  if (!context.have_gnuplot) return;
  const std::string command = "gnuplot '" + gp + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0)
    std::cerr << "radiopt_bench: gnuplot failed on " << gp << "\n";
}

StatusOr<Scene> ReadSceneFlag(const std::string& path) {
  StatusOr<Scene> scene = ReadGltfScene(path);
  if (!scene.ok())
    return Status(scene.status().code(), "--optimizer_scene: " + scene.status().message());
  return scene;
}

}  // namespace bench_internal
}  // namespace radiopt
