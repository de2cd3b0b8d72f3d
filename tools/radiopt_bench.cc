// radiopt_bench: the scene-level benchmark harness of the radiosity engine.
// For each scene of the chosen suites and each BF refinement threshold it
// runs SolveRadiosity, records time per phase, hierarchy size, peak memory
// and the error against a reference, and writes OUT/bench.json,
// OUT/bench.csv (one row per run) and, when gnuplot is installed,
// OUT/<scene>.png (error against total time, log-log). See bench/README.md.
//
//   radiopt_bench                                   # all suites
//   radiopt_bench --suite=splash2 --repeat=1 --out=/tmp/bench
//
// Each configuration runs in a forked child process, so its peak resident
// memory (VmHWM, reset at the child's start) belongs to that run alone and
// a crash or a timeout fails one row, not the harness.
//
// References (the "error" column; every error is a relative L1 norm of
// area-weighted means, Σ A |x − x_ref| / Σ A |x_ref|):
//   analytic  the closed forms in testdata/manifest.json "analytic" blocks;
//   default, splash2
//             "self-converged": radiopt's own answer at a threshold
//             --reference_factor (10) times below the finest in the sweep;
//             per-surface mean radiosity Y;
//   splash2   also the peer's answer (SPLASH-2 radiosity, BF 1.5e-4) per
//             polygon, RGB channels summed as in the peer README's error
//             column (and Y, for reference);
//   large     none (a finer reference would take longer than the run).
//
// Exit codes: 0 done (also when some runs failed: their rows say so);
// 1 a scene or an output file could not be read or written; 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/procedural_scene.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"

DEFINE_string(suite, "analytic,default,splash2,large",
              "Comma-separated suites: analytic, default, splash2, large.");
DEFINE_string(out, "bench/results", "Output folder (created if missing).");
DEFINE_string(thresholds, "3e-3,1e-3,3e-4,1e-4,3e-5",
              "Comma-separated BF thresholds (fractions of the radiated flux), each in (0, 1).");
DEFINE_double(reference_factor, 10.0,
              "Self-converged references run at the finest threshold divided by this; > 1.");
DEFINE_string(large_floors, "1x1:1,2x2:1,4x3:1,4x3:2",
              "Procedural floors of the large suite, each ROOMSXxROOMSZ:SUBDIVISION.");
DEFINE_double(large_threshold, 1e-4, "BF threshold of the large suite; in (0, 1).");
DEFINE_double(large_min_element_area, 1e-3,
              "Smallest element area to split in the large suite, m^2; > 0.");
DEFINE_double(large_light_threshold, 2e-5,
              "Light-link oracle threshold of the large suite (fraction of emitted flux); in (0, 1).");
DEFINE_int32(large_repeat, 1,
             "Solves per configuration of the large suite (each takes seconds to minutes); "
             "1..100.");
DEFINE_int32(threads, 1, "Worker threads per solve; 1..1024.");
DEFINE_int32(repeat, 3, "Solves per configuration; the minimum time is reported; 1..100.");
DEFINE_int32(max_run_seconds, 600,
             "A configuration (all its repeats) still running after this is killed; 1..86400.");
DEFINE_string(testdata_dir, RADIOPT_TESTDATA_DIR, "radiopt's testdata folder.");
DEFINE_string(peers_dir, RADIOPT_TESTDATA_DIR "/../../shared/peers",
              "Folder with splash2/room_reference_bf1.5e-4.json; missing files skip the "
              "peer comparison.");
DEFINE_bool(plots, true, "Write a PNG per scene with gnuplot when it is installed.");

namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------
// Flags.

struct Config {
  std::vector<std::string> suites;
  std::vector<double> thresholds;
  struct Floor {
    int rooms_x, rooms_z, subdivision;
  };
  std::vector<Floor> floors;
  radiopt::RadiosityOptions options;
};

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

bool ValidateFlags(Config* config, std::string* error) {
  auto fail = [&](const std::string& message) {
    *error = message;
    return false;
  };
  static const std::vector<std::string> kSuites = {"analytic", "default", "splash2", "large"};
  config->suites = Split(FLAGS_suite, ',');
  if (config->suites.empty()) return fail("--suite must list at least one suite");
  for (const std::string& s : config->suites) {
    if (std::find(kSuites.begin(), kSuites.end(), s) == kSuites.end())
      return fail("--suite: unknown suite '" + s + "'; use analytic, default, splash2, large");
  }
  if (FLAGS_out.empty()) return fail("--out must name a folder");
  for (const std::string& t : Split(FLAGS_thresholds, ',')) {
    double value = 0.0;
    if (!ParseDouble(t, &value) || !(value > 0 && value < 1))
      return fail("--thresholds: '" + t + "' must be a number in (0, 1)");
    config->thresholds.push_back(value);
  }
  if (config->thresholds.empty()) return fail("--thresholds must list at least one threshold");
  std::sort(config->thresholds.rbegin(), config->thresholds.rend());
  if (!(FLAGS_reference_factor > 1) || !std::isfinite(FLAGS_reference_factor))
    return fail("--reference_factor=" + std::to_string(FLAGS_reference_factor) + " must be > 1");
  if (!(FLAGS_large_min_element_area > 0))
    return fail("--large_min_element_area=" + std::to_string(FLAGS_large_min_element_area) +
                " must be > 0");
  if (!(FLAGS_large_light_threshold > 0 && FLAGS_large_light_threshold < 1))
    return fail("--large_light_threshold=" + std::to_string(FLAGS_large_light_threshold) +
                " must be in (0, 1)");
  if (!(FLAGS_large_threshold > 0 && FLAGS_large_threshold < 1))
    return fail("--large_threshold=" + std::to_string(FLAGS_large_threshold) +
                " must be in (0, 1)");
  for (const std::string& f : Split(FLAGS_large_floors, ',')) {
    Config::Floor floor{};
    char tail = 0;
    if (std::sscanf(f.c_str(), "%dx%d:%d%c", &floor.rooms_x, &floor.rooms_z, &floor.subdivision,
                    &tail) != 3)
      return fail("--large_floors: '" + f + "' must read ROOMSXxROOMSZ:SUBDIVISION, e.g. 4x3:1");
    radiopt::ProceduralFloorOptions o;
    o.rooms_x = floor.rooms_x;
    o.rooms_z = floor.rooms_z;
    o.subdivision = floor.subdivision;
    radiopt::Status valid = o.Validate();
    if (!valid.ok()) return fail("--large_floors: '" + f + "': " + valid.message());
    config->floors.push_back(floor);
  }
  if (FLAGS_threads < 1 || FLAGS_threads > 1024)
    return fail("--threads=" + std::to_string(FLAGS_threads) + " must be in 1..1024");
  if (FLAGS_repeat < 1 || FLAGS_repeat > 100)
    return fail("--repeat=" + std::to_string(FLAGS_repeat) + " must be in 1..100");
  if (FLAGS_large_repeat < 1 || FLAGS_large_repeat > 100)
    return fail("--large_repeat=" + std::to_string(FLAGS_large_repeat) + " must be in 1..100");
  if (FLAGS_max_run_seconds < 1 || FLAGS_max_run_seconds > 86400)
    return fail("--max_run_seconds=" + std::to_string(FLAGS_max_run_seconds) +
                " must be in 1..86400");
  config->options.threads = FLAGS_threads;
  return true;
}

// ---------------------------------------------------------------------------
// Machine state.

// Peak and current resident set from /proc/self/status, in MiB (-1 if absent).
double ProcStatusMiB(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::atof(line.c_str() + key.size() + 1) / 1024.0;
  }
  return -1.0;
}

double LoadAverage1() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

// ---------------------------------------------------------------------------
// One configuration in a child process.

struct SurfaceResult {
  std::string name;
  double area_m2 = 0.0;
  double radiosity_rgb[3] = {0, 0, 0};  // Area-weighted mean, lm/m² per channel.
  double radiosity_y = 0.0;
  double illuminance_y = 0.0;  // Area-weighted mean, lux.
};

// Solves `repeat` times and returns the fastest run's numbers as JSON. Runs
// in the child: its VmHWM was reset when it started.
json SolveAndMeasure(const radiopt::Scene& scene, const radiopt::RadiosityOptions& options,
                     int repeat) {
  json result;
  radiopt::RadiositySummary best;
  best.total_time_s = std::numeric_limits<double>::infinity();
  double best_wall_s = std::numeric_limits<double>::infinity();
  std::optional<radiopt::RadiositySolution> kept;
  for (int r = 0; r < repeat; ++r) {
    kept.reset();  // Free the last hierarchy first, so the peak is one solve's.
    radiopt::RadiositySummary summary;
    const auto start = std::chrono::steady_clock::now();
    radiopt::StatusOr<radiopt::RadiositySolution> solution =
        radiopt::SolveRadiosity(scene, options, &summary);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!solution.ok()) {
      result["ok"] = false;
      result["message"] = solution.status().message();
      return result;
    }
    if (summary.total_time_s < best.total_time_s) best = summary;
    best_wall_s = std::min(best_wall_s, wall_s);
    kept.emplace(std::move(solution).value());
  }
  result["ok"] = true;
  result["outcome"] = radiopt::ToString(best.outcome);
  result["channels"] = best.channels;
  result["refinement_passes"] = best.refinement_passes;
  result["elements"] = best.elements;
  result["leaves"] = best.leaves;
  result["links"] = best.links;
  result["light_links"] = best.light_links;
  result["visibility_tests"] = best.visibility_tests;
  result["solver_iterations"] = best.solver_iterations;
  result["sweeps"] = best.sweeps;
  result["relative_residual"] = best.relative_residual;
  result["rows_normalized"] = best.rows_normalized;
  result["setup_s"] = best.setup_time_s;
  result["lights_s"] = best.light_time_s;
  result["refine_s"] = best.refine_time_s;
  result["solve_s"] = best.solve_time_s;
  result["total_s"] = best.total_time_s;
  result["wall_s"] = best_wall_s;

  // Per-surface RGB means from the leaves: SurfaceStatistics has Y only, and
  // the peer comparison needs every channel.
  const radiopt::RadiositySolution& solution = *kept;
  const std::vector<radiopt::SurfaceStatistics> stats = radiopt::ComputeSurfaceStatistics(solution);
  std::vector<SurfaceResult> surfaces(scene.surfaces.size());
  const std::vector<int>& leaves = solution.transport().leaves();
  for (size_t slot = 0; slot < leaves.size(); ++slot) {
    const radiopt::Element& e = solution.forest()[leaves[slot]];
    SurfaceResult& s = surfaces[e.surface];
    s.area_m2 += e.area_m2;
    for (int c = 0; c < 3; ++c)
      s.radiosity_rgb[c] += e.area_m2 * solution.leaf_radiosity()(slot, c);
  }
  json per_surface = json::array();
  for (size_t i = 0; i < surfaces.size(); ++i) {
    SurfaceResult& s = surfaces[i];
    for (int c = 0; c < 3; ++c) s.radiosity_rgb[c] /= std::max(s.area_m2, 1e-300);
    per_surface.push_back(
        {{"name", scene.surfaces[i].name},
         {"area_m2", s.area_m2},
         {"radiosity_rgb", {s.radiosity_rgb[0], s.radiosity_rgb[1], s.radiosity_rgb[2]}},
         {"radiosity_y", stats[i].mean_radiosity_lm_per_m2},
         {"illuminance_y", stats[i].mean_illuminance_lux}});
  }
  result["surfaces"] = std::move(per_surface);
  return result;
}

// Runs SolveAndMeasure in a forked child and returns what it reported, with
// "peak_rss_mib" added; {"ok": false, "message": ...} when the child failed.
json RunInChild(const radiopt::Scene& scene, const radiopt::RadiosityOptions& options, int repeat,
                int max_seconds) {
  std::cout.flush();
  std::cerr.flush();
  int fds[2];
  if (pipe(fds) != 0) return {{"ok", false}, {"message", "pipe() failed"}};
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return {{"ok", false}, {"message", "fork() failed"}};
  }
  if (pid == 0) {
    close(fds[0]);
    alarm(static_cast<unsigned>(max_seconds));
    // "5" resets VmHWM to the current RSS (Linux >= 4.0), so the peak is this
    // run's, on top of the scene the parent had already loaded.
    bool reset = false;
    {
      std::ofstream clear("/proc/self/clear_refs");
      clear << "5";
      clear.flush();
      reset = clear.good();
    }
    const double baseline_mib = ProcStatusMiB("VmRSS");
    json result = SolveAndMeasure(scene, options, repeat);
    result["peak_rss_mib"] = ProcStatusMiB("VmHWM");
    result["baseline_rss_mib"] = baseline_mib;
    result["peak_rss_is_per_run"] = reset;
    const std::string text = result.dump();
    size_t written = 0;
    while (written < text.size()) {
      const ssize_t n = write(fds[1], text.data() + written, text.size() - written);
      if (n <= 0) break;
      written += static_cast<size_t>(n);
    }
    close(fds[1]);
    _exit(written == text.size() ? 0 : 3);
  }
  close(fds[1]);
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      text.append(buffer, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return {{"ok", false},
            {"message", sig == SIGALRM
                            ? "timed out after --max_run_seconds=" + std::to_string(max_seconds)
                            : "child killed by signal " + std::to_string(sig)}};
  }
  json result = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (result.is_discarded() || !result.is_object()) {
    return {{"ok", false},
            {"message",
             "child exited with status " + std::to_string(WEXITSTATUS(status)) + " and no result"}};
  }
  return result;
}

// ---------------------------------------------------------------------------
// Errors against references. Every error is Σ w |x − x_ref| / Σ w |x_ref|.

struct ErrorTerm {
  double weight, value, reference;
};

double RelativeL1(const std::vector<ErrorTerm>& terms) {
  double num = 0.0, den = 0.0;
  for (const ErrorTerm& t : terms) {
    num += t.weight * std::abs(t.value - t.reference);
    den += t.weight * std::abs(t.reference);
  }
  return den > 0.0 ? num / den : std::numeric_limits<double>::quiet_NaN();
}

// A reference that turns a run's per-surface results into one error.
struct Reference {
  std::string kind;  // "analytic: ...", "self-converged at 3e-6", ...
  std::function<double(const json& run)> error;
};

double SurfaceValue(const json& run, const std::string& name, const char* key) {
  for (const json& s : run["surfaces"]) {
    if (s["name"] == name) return s[key].get<double>();
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// Self-converged: per-surface mean radiosity Y, area-weighted.
Reference SelfReference(const json& reference_run, double threshold) {
  std::ostringstream kind;
  kind << "self-converged (radiosity Y per surface, BF " << threshold << ")";
  std::map<std::string, double> ref;
  for (const json& s : reference_run["surfaces"]) ref[s["name"]] = s["radiosity_y"].get<double>();
  return {
      kind.str(), [ref](const json& run) {
        std::vector<ErrorTerm> terms;
        for (const json& s : run["surfaces"]) {
          auto it = ref.find(s["name"].get<std::string>());
          if (it == ref.end()) continue;
          terms.push_back({s["area_m2"].get<double>(), s["radiosity_y"].get<double>(), it->second});
        }
        return RelativeL1(terms);
      }};
}

// The closed forms of testdata/manifest.json, by scene file.
std::optional<Reference> AnalyticReference(const std::string& file, const json& analytic) {
  auto number = [&](const char* key) { return analytic.value(key, std::nan("")); };
  if (file == "analytic/furnace_box.gltf") {
    const double b = number("radiosity_lm_per_m2");
    return Reference{
        "analytic: radiosity " + std::to_string(b) + " lm/m2 on every surface (Y)",
        [b](const json& run) {
          std::vector<ErrorTerm> terms;
          for (const json& s : run["surfaces"])
            terms.push_back({s["area_m2"].get<double>(), s["radiosity_y"].get<double>(), b});
          return RelativeL1(terms);
        }};
  }
  if (file == "analytic/lamp_box.gltf") {
    const double h = number("area_weighted_mean_illuminance_lux");
    return Reference{"analytic: area-weighted mean illuminance " + std::to_string(h) + " lx",
                     [h](const json& run) {
                       double area = 0.0, sum = 0.0;
                       for (const json& s : run["surfaces"]) {
                         area += s["area_m2"].get<double>();
                         sum += s["area_m2"].get<double>() * s["illuminance_y"].get<double>();
                       }
                       return RelativeL1({{1.0, sum / area, h}});
                     }};
  }
  if (file == "analytic/parallel_squares.gltf" || file == "analytic/perpendicular_squares.gltf") {
    const double h = number("receiver_mean_illuminance_lux");
    return Reference{
        "analytic: Receiver mean illuminance " + std::to_string(h) + " lx", [h](const json& run) {
          return RelativeL1({{1.0, SurfaceValue(run, "Receiver", "illuminance_y"), h}});
        }};
  }
  if (file == "analytic/spot_over_floor.glb" || file == "analytic/point_over_floor.gltf") {
    // Floor flux = mean illuminance × area; the spot's closed form is an
    // interval [min, max], the error its distance from it.
    double lo = number("floor_flux_lm"), hi = lo;
    if (std::isnan(lo)) {
      lo = number("floor_flux_lm_min");
      hi = number("floor_flux_lm_max");
    }
    std::ostringstream kind;
    kind << std::setprecision(9) << "analytic: Floor received flux " << lo;
    if (hi != lo) kind << ".." << hi;
    kind << " lm";
    return Reference{kind.str(), [lo, hi](const json& run) {
                       const double flux = SurfaceValue(run, "Floor", "illuminance_y") *
                                           SurfaceValue(run, "Floor", "area_m2");
                       return std::abs(flux - std::clamp(flux, lo, hi)) / hi;
                     }};
  }
  return std::nullopt;
}

// The peer's per-polygon answer for the SPLASH-2 room.
struct PeerReference {
  struct Polygon {
    double area;
    double rgb[3];
  };
  std::map<std::string, Polygon> polygons;
  std::string source;
  json table;  // The README's speed/accuracy table, parsed.
};

std::optional<PeerReference> ReadPeerReference(const std::string& dir, std::string* message) {
  const std::string path = dir + "/splash2/room_reference_bf1.5e-4.json";
  radiopt::StatusOr<std::string> text = radiopt::ReadFileToString(path);
  if (!text.ok()) {
    *message = "peer comparison skipped: " + text.status().message();
    return std::nullopt;
  }
  json doc = json::parse(*text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("per_polygon") || !doc["per_polygon"].is_array()) {
    *message = "peer comparison skipped: " + path + " has no per_polygon array";
    return std::nullopt;
  }
  PeerReference peer;
  peer.source = path;
  for (const json& p : doc["per_polygon"]) {
    if (!p.contains("name") || !p.contains("area") || !p.contains("mean_B") ||
        p["mean_B"].size() != 3) {
      *message = "peer comparison skipped: " + path +
                 ": a per_polygon entry lacks name, area or mean_B[3]";
      return std::nullopt;
    }
    PeerReference::Polygon polygon;
    polygon.area = p["area"].get<double>();
    for (int c = 0; c < 3; ++c) polygon.rgb[c] = p["mean_B"][c].get<double>();
    peer.polygons[p["name"].get<std::string>()] = polygon;
  }
  // The README table: "| 0.015 (default) | 0.61 | 12 925 | 169 k | 4.4 % | ... |".
  radiopt::StatusOr<std::string> readme = radiopt::ReadFileToString(dir + "/splash2/README.md");
  peer.table = json::array();
  if (readme.ok()) {
    std::stringstream in(*readme);
    std::string line;
    while (std::getline(in, line)) {
      std::vector<std::string> cells = Split(line, '|');
      if (cells.size() < 5) continue;
      for (std::string& cell : cells) {
        cell.erase(0, cell.find_first_not_of(' '));
        cell.erase(cell.find_last_not_of(' ') + 1);
      }
      double eps = 0.0;
      const std::string first = cells[0].substr(0, cells[0].find(' '));
      if (!ParseDouble(first, &eps)) continue;
      peer.table.push_back({{"bf_epsilon", eps},
                            {"time_s", cells[1]},
                            {"leaves", cells[2]},
                            {"links", cells[3]},
                            {"error_vs_reference", cells[4]}});
    }
  }
  *message = "peer reference: " + path + " (" + std::to_string(peer.polygons.size()) + " polygons)";
  return peer;
}

// Area-weighted relative L1 over the polygons the peer reports; `channel`
// 0..2, or 3 for the three summed (the peer README's definition), or 4 for Y.
double PeerError(const PeerReference& peer, const json& run, int channel) {
  static const double kY[3] = {0.2126, 0.7152, 0.0722};
  std::vector<ErrorTerm> terms;
  for (const json& s : run["surfaces"]) {
    auto it = peer.polygons.find(s["name"].get<std::string>());
    if (it == peer.polygons.end()) continue;
    const PeerReference::Polygon& p = it->second;
    double ours[3];
    for (int c = 0; c < 3; ++c) ours[c] = s["radiosity_rgb"][c].get<double>();
    if (channel < 3) {
      terms.push_back({p.area, ours[channel], p.rgb[channel]});
    } else if (channel == 3) {
      for (int c = 0; c < 3; ++c) terms.push_back({p.area, ours[c], p.rgb[c]});
    } else {
      double y = 0.0, y_ref = 0.0;
      for (int c = 0; c < 3; ++c) {
        y += kY[c] * ours[c];
        y_ref += kY[c] * p.rgb[c];
      }
      terms.push_back({p.area, y, y_ref});
    }
  }
  return RelativeL1(terms);
}

// ---------------------------------------------------------------------------
// Scenes and the sweep.

struct BenchScene {
  std::string suite;
  std::string name;  // File stem or "floor_4x3_k1".
  std::string source;
  radiopt::Scene scene;
  std::vector<double> thresholds;
  std::optional<Reference> analytic;
  bool self_reference = false;
  bool peer = false;
};

std::string Stem(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') + 1);
  return base.substr(0, base.find('.'));
}

radiopt::Status LoadScenes(const Config& config, std::vector<BenchScene>* scenes) {
  const std::string testdata = FLAGS_testdata_dir;
  json manifest;
  auto want = [&](const char* suite) {
    return std::find(config.suites.begin(), config.suites.end(), suite) != config.suites.end();
  };
  auto add_file = [&](const std::string& suite, const std::string& file) -> radiopt::Status {
    BenchScene s;
    s.suite = suite;
    s.name = Stem(file);
    s.source = testdata + "/" + file;
    RADIOPT_ASSIGN_OR_RETURN(s.scene, radiopt::ReadGltfScene(s.source));
    s.thresholds = config.thresholds;
    scenes->push_back(std::move(s));
    return radiopt::OkStatus();
  };
  if (want("analytic")) {
    RADIOPT_ASSIGN_OR_RETURN(std::string text,
                             radiopt::ReadFileToString(testdata + "/manifest.json"));
    manifest = json::parse(text, nullptr, false);
    if (manifest.is_discarded() || !manifest.contains("scenes"))
      return radiopt::InvalidArgumentError(testdata + "/manifest.json: not a manifest");
    for (const json& entry : manifest["scenes"]) {
      if (!entry.contains("analytic") || entry["analytic"].is_null()) continue;
      const std::string file = entry["file"];
      std::optional<Reference> reference = AnalyticReference(file, entry["analytic"]);
      if (!reference) {
        std::cerr << "radiopt_bench: " << file << ": no error defined for its analytic block; "
                  << "skipped\n";
        continue;
      }
      RADIOPT_RETURN_IF_ERROR(add_file("analytic", file));
      scenes->back().analytic = reference;
    }
  }
  if (want("default")) {
    RADIOPT_RETURN_IF_ERROR(add_file("default", "default/conference_room.gltf"));
    scenes->back().self_reference = true;
  }
  if (want("splash2")) {
    RADIOPT_RETURN_IF_ERROR(add_file("splash2", "peers/splash2_room.gltf"));
    scenes->back().self_reference = true;
    scenes->back().peer = true;
  }
  if (want("large")) {
    for (const Config::Floor& f : config.floors) {
      radiopt::ProceduralFloorOptions o;
      o.rooms_x = f.rooms_x;
      o.rooms_z = f.rooms_z;
      o.subdivision = f.subdivision;
      BenchScene s;
      s.suite = "large";
      s.name = "floor_" + std::to_string(f.rooms_x) + "x" + std::to_string(f.rooms_z) + "_k" +
               std::to_string(f.subdivision);
      s.source = "MakeFurnishedFloor(rooms " + std::to_string(f.rooms_x) + "x" +
                 std::to_string(f.rooms_z) + ", subdivision " + std::to_string(f.subdivision) + ")";
      RADIOPT_ASSIGN_OR_RETURN(s.scene, radiopt::MakeFurnishedFloor(o));
      s.thresholds = {FLAGS_large_threshold};
      scenes->push_back(std::move(s));
    }
  }
  return radiopt::OkStatus();
}

std::string Format(double value, int precision = 3) {
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

// Seconds with millisecond resolution, so columns line up.
std::string Seconds(double value) {
  if (std::isnan(value)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value;
  return out.str();
}

std::string Percent(double fraction) {
  if (std::isnan(fraction)) return "-";
  std::ostringstream out;
  out << std::setprecision(3) << 100.0 * fraction << "%";
  return out.str();
}

double Number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                               : std::numeric_limits<double>::quiet_NaN();
}

const char* kCsvColumns[] = {"suite",
                             "scene",
                             "role",
                             "bf_threshold",
                             "threads",
                             "repeat",
                             "ok",
                             "outcome",
                             "channels",
                             "triangles",
                             "elements",
                             "leaves",
                             "links",
                             "light_links",
                             "links_per_leaf",
                             "sweeps",
                             "solver_iterations",
                             "relative_residual",
                             "setup_s",
                             "lights_s",
                             "refine_s",
                             "solve_s",
                             "total_s",
                             "wall_s",
                             "peak_rss_mib",
                             "load_1min",
                             "error",
                             "error_reference",
                             "peer_error_rgb",
                             "peer_error_y",
                             "message"};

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
  if (v.is_number_float()) return Format(v.get<double>(), 6);
  return v.dump();
}

// Writes OUT/<scene>.dat and OUT/<scene>.gp and runs gnuplot on them; a
// missing gnuplot is not an error. With `peer_table` (the SPLASH-2 README's
// rows) the plot also shows radiopt against the peer's reference and the
// peer's own time/error points.
void Plot(const std::string& out, const std::string& scene, const std::vector<json>& rows,
          const json* peer_table, bool have_gnuplot) {
  std::ostringstream data;
  for (const json& r : rows) {
    const double t = Number(r, "total_s"), e = Number(r, "error");
    if (!std::isfinite(t) || !std::isfinite(e)) continue;
    const double peer_error = Number(r, "peer_error_rgb");
    data << t << " " << std::max(e, 1e-7) << " " << r["bf_threshold"].get<double>() << " "
         << (std::isfinite(peer_error) ? Format(peer_error, 6) : "NaN") << "\n";
  }
  if (data.str().empty()) return;
  std::ostringstream peer_data;
  if (peer_table) {
    for (const json& row : *peer_table) {
      double t = 0.0, e = 0.0;
      const std::string time = row["time_s"].get<std::string>();
      const std::string error = row["error_vs_reference"].get<std::string>();
      if (ParseDouble(time, &t) && ParseDouble(error.substr(0, error.find(' ')), &e)) {
        peer_data << t << " " << e / 100.0 << " " << row["bf_epsilon"].get<double>() << "\n";
      }
    }
  }
  const std::string dat = out + "/" + scene + ".dat", gp = out + "/" + scene + ".gp";
  const std::string peer_dat = out + "/" + scene + "_peer.dat";
  std::ostringstream script;
  script << "set terminal png size 800,600 noenhanced\n"
         << "set output '" << out << "/" << scene << ".png'\n"
         << "set datafile missing 'NaN'\n"
         << "set logscale xy\nset grid\nset key top right\n"
         << "set title 'radiopt_bench: " << scene << " (labels: BF threshold)'\n"
         << "set xlabel 'total time (s), " << FLAGS_threads << " thread(s)'\n"
         << "set ylabel 'relative L1 error'\n"
         << "plot '" << dat << "' using 1:2 with linespoints title 'radiopt vs "
         << (peer_table ? "own converged" : "reference") << "', "
         << "'' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle";
  if (peer_table) {
    script << ", '" << dat << "' using 1:4 with linespoints title 'radiopt vs SPLASH-2 reference'";
    if (!peer_data.str().empty()) {
      script << ", '" << peer_dat << "' using 1:2 with linespoints title "
             << "'SPLASH-2 vs its reference (its README)', '' using 1:2:(sprintf('%g', $3)) "
             << "with labels offset 1,-1 notitle";
    }
  }
  script << "\n";
  if (!radiopt::WriteFileAtomically(dat, data.str()).ok() ||
      !radiopt::WriteFileAtomically(gp, script.str()).ok() ||
      (peer_table && !radiopt::WriteFileAtomically(peer_dat, peer_data.str()).ok())) {
    std::cerr << "radiopt_bench: could not write " << gp << "\n";
    return;
  }
  if (!have_gnuplot) return;
  const std::string command = "gnuplot '" + gp + "' 2>/dev/null";
  if (std::system(command.c_str()) != 0)
    std::cerr << "radiopt_bench: gnuplot failed on " << gp << "\n";
}

void PrintHeader() {
  std::cout << std::left << std::setw(22) << "scene" << std::right << std::setw(8) << "BF"
            << std::setw(9) << "leaves" << std::setw(10) << "links" << std::setw(8) << "L/leaf"
            << std::setw(7) << "sweeps" << std::setw(8) << "setup" << std::setw(8) << "lights"
            << std::setw(8) << "refine" << std::setw(8) << "solve" << std::setw(9) << "total"
            << std::setw(9) << "RSS MiB" << std::setw(6) << "load" << std::setw(11) << "error"
            << std::setw(9) << "vs peer"
            << "\n";
}

void PrintRow(const json& r) {
  const std::string marker = r.value("role", std::string()) == "reference" ? " (ref)" : "";
  std::cout << std::left << std::setw(22) << r["scene"].get<std::string>() + marker << std::right
            << std::setw(8) << Format(r["bf_threshold"].get<double>(), 2);
  if (!r["ok"].get<bool>()) {
    std::cout << "  FAILED: " << r.value("message", std::string()) << "\n";
    return;
  }
  std::cout << std::setw(9) << r["leaves"].get<int64_t>() << std::setw(10)
            << r["links"].get<int64_t>() << std::setw(8) << Format(Number(r, "links_per_leaf"))
            << std::setw(7) << r["sweeps"].get<int>() << std::setw(8)
            << Seconds(Number(r, "setup_s")) << std::setw(8) << Seconds(Number(r, "lights_s"))
            << std::setw(8) << Seconds(Number(r, "refine_s")) << std::setw(8)
            << Seconds(Number(r, "solve_s")) << std::setw(9) << Seconds(Number(r, "total_s"))
            << std::setw(9) << Format(Number(r, "peak_rss_mib"), 4) << std::setw(6)
            << Format(Number(r, "load_1min"), 2) << std::setw(11) << Percent(Number(r, "error"))
            << std::setw(9) << Percent(Number(r, "peer_error_rgb")) << "\n";
}

// Fills the bookkeeping columns of a child's result.
json MakeRow(const BenchScene& s, double threshold, const json& result, double load) {
  json row = result;
  row.erase("surfaces");
  row["suite"] = s.suite;
  row["scene"] = s.name;
  row["bf_threshold"] = threshold;
  row["threads"] = FLAGS_threads;
  row["repeat"] = FLAGS_repeat;
  row["triangles"] = s.scene.TriangleCount();
  row["load_1min"] = load;
  if (row["ok"].get<bool>()) {
    row["links_per_leaf"] = Number(row, "links") / std::max(1.0, Number(row, "leaves"));
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage(
      "radiopt_bench [--suite=analytic,default,splash2,large] [--out=DIR] "
      "[--thresholds=3e-3,1e-3,...] [--threads=N] [--repeat=3]");
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_bench: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  Config config;
  std::string flag_error;
  if (!ValidateFlags(&config, &flag_error)) {
    std::cerr << "radiopt_bench: " << flag_error << "\n";
    return 2;
  }

  std::vector<BenchScene> scenes;
  radiopt::Status loaded = LoadScenes(config, &scenes);
  if (!loaded.ok()) {
    std::cerr << "radiopt_bench: " << loaded << "\n";
    return 1;
  }
  std::optional<PeerReference> peer;
  std::string peer_message;
  if (std::any_of(scenes.begin(), scenes.end(), [](const BenchScene& s) { return s.peer; })) {
    peer = ReadPeerReference(FLAGS_peers_dir, &peer_message);
    std::cout << peer_message << "\n";
  }
  radiopt::Status made = radiopt::MakeDirectories(FLAGS_out);
  if (!made.ok()) {
    std::cerr << "radiopt_bench: " << made << "\n";
    return 1;
  }
  const bool have_gnuplot = FLAGS_plots && std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  if (FLAGS_plots && !have_gnuplot) std::cout << "gnuplot not found: no plots\n";

  json runs = json::array();
  json scene_summaries = json::array();
  const double start_load = LoadAverage1();
  const auto start = std::chrono::steady_clock::now();
  std::cout << "threads " << FLAGS_threads << ", repeat " << FLAGS_repeat << ", load "
            << Format(start_load, 2) << " on " << sysconf(_SC_NPROCESSORS_ONLN) << " cores\n";
  PrintHeader();
  for (const BenchScene& s : scenes) {
    json summary = {{"suite", s.suite},
                    {"scene", s.name},
                    {"source", s.source},
                    {"surfaces", s.scene.surfaces.size()},
                    {"triangles", s.scene.TriangleCount()},
                    {"lights", s.scene.lights.size()}};
    std::optional<Reference> reference = s.analytic;
    json reference_result;
    if (s.self_reference) {
      const double threshold = s.thresholds.back() / FLAGS_reference_factor;
      radiopt::RadiosityOptions options = config.options;
      options.refinement.bf_threshold_relative = threshold;
      const double load = LoadAverage1();
      reference_result = RunInChild(s.scene, options, /*repeat=*/1, FLAGS_max_run_seconds);
      json row = MakeRow(s, threshold, reference_result, load);
      row["role"] = "reference";
      row["repeat"] = 1;
      if (reference_result["ok"].get<bool>()) {
        reference = SelfReference(reference_result, threshold);
        summary["reference_surfaces"] = reference_result["surfaces"];
        if (peer && s.peer) {
          row["peer_error_rgb"] = PeerError(*peer, reference_result, 3);
          row["peer_error_y"] = PeerError(*peer, reference_result, 4);
          summary["converged_vs_peer_rgb"] = row["peer_error_rgb"];
          summary["converged_vs_peer_y"] = row["peer_error_y"];
          json channels = json::array();
          for (int c = 0; c < 3; ++c) channels.push_back(PeerError(*peer, reference_result, c));
          summary["converged_vs_peer_per_channel"] = channels;
        }
      }
      summary["reference_run"] = row;
      runs.push_back(row);
      PrintRow(row);
    }
    summary["error_reference"] = reference ? reference->kind : "none";
    std::vector<json> rows;
    for (double threshold : s.thresholds) {
      radiopt::RadiosityOptions options = config.options;
      options.refinement.bf_threshold_relative = threshold;
      if (s.suite == "large") {
        options.refinement.min_element_area_m2 = FLAGS_large_min_element_area;
        options.refinement.light_threshold_relative = FLAGS_large_light_threshold;
      }
      const double load = LoadAverage1();
      const int repeat = s.suite == "large" ? FLAGS_large_repeat : FLAGS_repeat;
      const json result = RunInChild(s.scene, options, repeat, FLAGS_max_run_seconds);
      json row = MakeRow(s, threshold, result, load);
      row["repeat"] = repeat;
      row["role"] = "sweep";
      if (result["ok"].get<bool>()) {
        if (reference) {
          row["error"] = reference->error(result);
          row["error_reference"] = reference->kind;
        }
        if (peer && s.peer) {
          row["peer_error_rgb"] = PeerError(*peer, result, 3);
          row["peer_error_y"] = PeerError(*peer, result, 4);
        }
      }
      PrintRow(row);
      rows.push_back(row);
      runs.push_back(row);
    }
    // Time to 1 %: the fastest run of the sweep within 1 % of the reference.
    double best_time = std::numeric_limits<double>::quiet_NaN(), best_threshold = best_time;
    for (const json& r : rows) {
      const double e = Number(r, "error"), t = Number(r, "total_s");
      if (e <= 0.01 && !(t >= best_time)) {
        best_time = t;
        best_threshold = r["bf_threshold"].get<double>();
      }
    }
    summary["time_to_1pct_s"] = std::isnan(best_time) ? json(nullptr) : json(best_time);
    summary["threshold_to_1pct"] =
        std::isnan(best_threshold) ? json(nullptr) : json(best_threshold);
    scene_summaries.push_back(summary);
    if (reference) {
      Plot(FLAGS_out, s.name, rows, peer && s.peer ? &peer->table : nullptr, have_gnuplot);
    }
  }

  std::cout << "\nscene                   reference / time to within 1 %\n";
  for (const json& s : scene_summaries) {
    std::cout << std::left << std::setw(24) << s["scene"].get<std::string>() << std::right;
    if (s["time_to_1pct_s"].is_null()) {
      std::cout << (s["error_reference"] == "none" ? "no reference" : "no run within 1 %");
    } else {
      std::cout << Format(s["time_to_1pct_s"].get<double>()) << " s at BF "
                << Format(s["threshold_to_1pct"].get<double>(), 2);
    }
    if (s.contains("converged_vs_peer_rgb")) {
      std::cout << "; converged answer vs SPLASH-2 reference: "
                << Percent(s["converged_vs_peer_rgb"].get<double>()) << " (RGB), "
                << Percent(s["converged_vs_peer_y"].get<double>()) << " (Y)";
    }
    std::cout << "\n";
  }
  if (peer && !peer->table.empty()) {
    std::cout << "SPLASH-2 peer (its README, one thread):";
    for (const json& row : peer->table) {
      std::cout << " BF " << Format(row["bf_epsilon"].get<double>()) << ": "
                << row["time_s"].get<std::string>() << " s, "
                << row["error_vs_reference"].get<std::string>() << ";";
    }
    std::cout << "\n";
  }

  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  json doc = {
      {"tool", "radiopt_bench"},
      {"flags",
       {{"suite", FLAGS_suite},
        {"thresholds", config.thresholds},
        {"reference_factor", FLAGS_reference_factor},
        {"large_floors", FLAGS_large_floors},
        {"large_threshold", FLAGS_large_threshold},
        {"large_min_element_area", FLAGS_large_min_element_area},
        {"large_light_threshold", FLAGS_large_light_threshold},
        {"threads", FLAGS_threads},
        {"repeat", FLAGS_repeat},
        {"large_repeat", FLAGS_large_repeat}}},
      {"machine",
       {{"cores_online", sysconf(_SC_NPROCESSORS_ONLN)},
        {"load_1min_start", start_load},
        {"load_1min_end", LoadAverage1()}}},
      {"elapsed_s", elapsed_s},
      {"error_definition",
       "relative L1 of area-weighted means: sum_s A_s |x_s - x_ref,s| / sum_s A_s |x_ref,s|"},
      {"scenes", scene_summaries},
      {"runs", runs}};
  if (peer) {
    doc["peer"] = {{"reference", peer->source}, {"readme_table", peer->table}};
  } else if (!peer_message.empty()) {
    doc["peer"] = {{"skipped", peer_message}};
  }
  std::ostringstream csv;
  for (size_t c = 0; c < std::size(kCsvColumns); ++c) csv << (c ? "," : "") << kCsvColumns[c];
  csv << "\n";
  for (const json& r : runs) {
    for (size_t c = 0; c < std::size(kCsvColumns); ++c)
      csv << (c ? "," : "") << CsvCell(r, kCsvColumns[c]);
    csv << "\n";
  }
  radiopt::Status written =
      radiopt::WriteFileAtomically(FLAGS_out + "/bench.json", doc.dump(1) + "\n");
  if (written.ok()) written = radiopt::WriteFileAtomically(FLAGS_out + "/bench.csv", csv.str());
  if (!written.ok()) {
    std::cerr << "radiopt_bench: " << written << "\n";
    return 1;
  }
  std::cout << "wrote " << FLAGS_out << "/bench.json and bench.csv (" << Format(elapsed_s)
            << " s)\n";
  return 0;
}
