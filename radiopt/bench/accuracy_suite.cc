// The accuracy suites (analytic, default, splash2, large): for each scene
// and each swept setting, SolveRadiosity in a child per configuration, its
// hierarchy size, times, peak memory and error against a reference
// (metrics.h). One table and one loop over all their scenes.
#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/bench/metrics.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/procedural_scene.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace bench_internal {
namespace {

using nlohmann::json;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A reference that turns a run's surfaces into one error.
struct Reference {
  std::string kind;  // "analytic: ...", "self-converged (...)".
  std::function<double(const std::vector<SurfaceMeans>&)> error;
};

// The closed forms of testdata/manifest.json, by scene file.
std::optional<Reference> AnalyticReference(const std::string& file, const json& analytic) {
  auto number = [&](const char* key) { return analytic.value(key, std::nan("")); };
  if (file == "analytic/furnace_box.gltf") {
    const double b = number("radiosity_lm_per_m2");
    return Reference{
        "analytic: radiosity " + std::to_string(b) + " lm/m2 on every surface (Y)",
        [b](const std::vector<SurfaceMeans>& run) { return UniformRadiosityError(run, b); }};
  }
  if (file == "analytic/lamp_box.gltf") {
    const double h = number("area_weighted_mean_illuminance_lux");
    return Reference{
        "analytic: area-weighted mean illuminance " + std::to_string(h) + " lx",
        [h](const std::vector<SurfaceMeans>& run) { return MeanIlluminanceError(run, h); }};
  }
  if (file == "analytic/parallel_squares.gltf" || file == "analytic/perpendicular_squares.gltf") {
    const double h = number("receiver_mean_illuminance_lux");
    return Reference{"analytic: Receiver mean illuminance " + std::to_string(h) + " lx",
                     [h](const std::vector<SurfaceMeans>& run) {
                       return SurfaceIlluminanceError(run, "Receiver", h);
                     }};
  }
  if (file == "analytic/spot_over_floor.glb" || file == "analytic/point_over_floor.gltf") {
    // The spot's closed form is an interval [min, max], the point's one value.
    double lo = number("floor_flux_lm"), hi = lo;
    if (std::isnan(lo)) {
      lo = number("floor_flux_lm_min");
      hi = number("floor_flux_lm_max");
    }
    std::ostringstream kind;
    kind << std::setprecision(9) << "analytic: Floor received flux " << lo;
    if (hi != lo) kind << ".." << hi;
    kind << " lm";
    return Reference{kind.str(), [lo, hi](const std::vector<SurfaceMeans>& run) {
                       return ReceivedFluxError(run, "Floor", lo, hi);
                     }};
  }
  return std::nullopt;
}

// The SPLASH-2 peer's README table row: "| 0.015 (default) | 0.61 | 12 925 | 169 k | 4.4 % |".
struct PeerTableRow {
  double bf_epsilon = 0.0;
  std::string time_s, leaves, links, error_vs_reference;
};

struct PeerReference {
  std::map<std::string, PeerPolygon> polygons;
  std::string source;
  std::vector<PeerTableRow> table;
};

json PeerTableJson(const std::vector<PeerTableRow>& table) {
  json out = json::array();
  for (const PeerTableRow& r : table) {
    out.push_back({{"bf_epsilon", r.bf_epsilon},
                   {"time_s", r.time_s},
                   {"leaves", r.leaves},
                   {"links", r.links},
                   {"error_vs_reference", r.error_vs_reference}});
  }
  return out;
}

std::optional<PeerReference> ReadPeerReference(const std::string& dir, std::string* message) {
  const std::string path = dir + "/splash2/room_reference_bf1.5e-4.json";
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) {
    *message = "peer comparison skipped: " + text.status().message();
    return std::nullopt;
  }
  StatusOr<json> parsed = ParseJson<json>(*text, path);
  json doc = parsed.ok() ? std::move(parsed).value() : json();
  if (!doc.contains("per_polygon") || !doc["per_polygon"].is_array()) {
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
    PeerPolygon polygon;
    polygon.area_m2 = p["area"].get<double>();
    for (int c = 0; c < 3; ++c) polygon.radiosity_rgb[c] = p["mean_B"][c].get<double>();
    peer.polygons[p["name"].get<std::string>()] = polygon;
  }
  StatusOr<std::string> readme = ReadFileToString(dir + "/splash2/README.md");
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
      if (!ParseDouble(cells[0].substr(0, cells[0].find(' ')), &eps)) continue;
      peer.table.push_back({eps, cells[1], cells[2], cells[3], cells[4]});
    }
  }
  *message = "peer reference: " + path + " (" + std::to_string(peer.polygons.size()) + " polygons)";
  return peer;
}

// Writes one swept setting into `options`.
void ApplySetting(const std::string& parameter, double value, RadiosityOptions* options) {
  if (parameter == "bf_threshold") {
    options->refinement.bf_threshold_relative = value;
  } else if (parameter == "min_element_area") {
    options->refinement.min_element_area_m2 = value;
  } else if (parameter == "visibility_samples") {
    options->refinement.visibility.samples = static_cast<int>(value);
  } else {  // MakeBenchPlan admits only these four.
    options->tolerance_relative = value;
  }
}

// "bf 1e-04", "area 3e-03", "vis 16", "tol 1e-05": the setting column.
std::string SettingLabel(const std::string& parameter, double value) {
  char buffer[64];
  if (parameter == "visibility_samples") {
    std::snprintf(buffer, sizeof buffer, "vis %d", static_cast<int>(value));
  } else {
    const char* prefix = parameter == "bf_threshold"       ? "bf"
                         : parameter == "min_element_area" ? "area"
                                                           : "tol";
    std::snprintf(buffer, sizeof buffer, "%s %.0e", prefix, value);
  }
  return buffer;
}

struct BenchScene {
  std::string suite;
  std::string name;  // File stem or "floor_4x3_k1".
  std::string source;
  Scene scene;
  std::vector<double> thresholds;
  std::optional<Reference> analytic;
  bool self_reference = false;
  bool peer = false;
};

// One row of bench.json's runs and bench.csv: a child's measurement and
// the settings it ran with.
struct AccuracyRow {
  std::string suite, scene, role, sweep;
  double sweep_value = 0.0;
  RadiosityOptions options;
  int threads = 1, repeat = 1, triangles = 0;
  double load_1min = -1.0;
  ChildResult child;        // ok false: the child died (message says why).
  SolveMeasurement result;  // The child's answer.
  std::optional<double> error, peer_error_rgb, peer_error_y;
  std::optional<std::string> error_reference;

  bool ok() const { return child.ok && result.ok; }
  double total_s() const { return ok() ? result.summary.total_time_s : kNan; }
};

json RowJson(const AccuracyRow& r) {
  json row = ChildJson(r.child);
  if (r.child.ok) {
    json measured = MeasurementJson(r.result);
    measured.erase("surfaces");
    row.update(measured);
  }
  row["suite"] = r.suite;
  row["scene"] = r.scene;
  row["role"] = r.role;
  row["sweep"] = r.sweep;
  row["sweep_value"] = r.sweep_value;
  row["bf_threshold"] = r.options.refinement.bf_threshold_relative;
  row["min_element_area_m2"] = r.options.refinement.min_element_area_m2;
  row["visibility_samples"] = r.options.refinement.visibility.samples;
  row["solver_tolerance"] = r.options.tolerance_relative;
  row["threads"] = r.threads;
  row["repeat"] = r.repeat;
  row["triangles"] = r.triangles;
  row["load_1min"] = r.load_1min;
  if (r.ok()) {
    row["links_per_leaf"] = static_cast<double>(r.result.summary.links) /
                            std::max(1.0, static_cast<double>(r.result.summary.leaves));
  }
  if (r.error) row["error"] = *r.error;
  if (r.error_reference) row["error_reference"] = *r.error_reference;
  if (r.peer_error_rgb) row["peer_error_rgb"] = *r.peer_error_rgb;
  if (r.peer_error_y) row["peer_error_y"] = *r.peer_error_y;
  return row;
}

const char* const kCsvColumns[] = {"suite",
                                   "scene",
                                   "role",
                                   "sweep",
                                   "sweep_value",
                                   "bf_threshold",
                                   "min_element_area_m2",
                                   "visibility_samples",
                                   "solver_tolerance",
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

// A sweep's summary in bench.json's scenes[].sweeps[].
struct SweepSummary {
  std::string parameter;
  std::vector<double> values;
  std::optional<AccuracyRow> reference_run;
  std::string error_reference = "none";
  double time_to_1pct_s = kNan, value_to_1pct = kNan;
};

json NullIfNan(double v) { return std::isnan(v) ? json(nullptr) : json(v); }

class AccuracySuite : public Suite {
 public:
  std::string name() const override { return "accuracy"; }
  Status Load(const BenchContext& context) override;
  Status Run(const BenchContext& context, json* doc) override;

 private:
  AccuracyRow Measure(const BenchContext& context, const BenchScene& s,
                      const std::string& parameter, double value, const RadiosityOptions& options,
                      int repeat) const;
  void PrintRow(const BenchContext& context, const AccuracyRow& r) const;
  void PlotErrorAgainstTime(const BenchContext& context, const BenchScene& s,
                            const std::vector<AccuracyRow>& rows) const;
  void PlotSettings(const BenchContext& context, const BenchScene& s,
                    const std::map<std::string, std::vector<AccuracyRow>>& rows_by_sweep) const;

  std::vector<BenchScene> scenes_;
  std::optional<PeerReference> peer_;
  std::string peer_message_;
};

Status AccuracySuite::Load(const BenchContext& context) {
  const BenchPlan& plan = *context.plan;
  const std::string testdata = plan.options.testdata_dir;
  auto add_file = [&](const std::string& suite, const std::string& file) -> Status {
    BenchScene s;
    s.suite = suite;
    s.name = Stem(file);
    s.source = testdata + "/" + file;
    RADIOPT_ASSIGN_OR_RETURN(s.scene, ReadGltfScene(s.source));
    s.thresholds = plan.thresholds;
    scenes_.push_back(std::move(s));
    return OkStatus();
  };
  if (plan.Wants("analytic")) {
    RADIOPT_ASSIGN_OR_RETURN(const json manifest, ReadJsonFile<json>(testdata + "/manifest.json"));
    if (!manifest.contains("scenes"))
      return InvalidArgumentError(testdata + "/manifest.json: not a manifest");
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
      scenes_.back().analytic = reference;
    }
  }
  if (plan.Wants("default")) {
    RADIOPT_RETURN_IF_ERROR(add_file("default", "default/conference_room.gltf"));
    scenes_.back().self_reference = true;
  }
  if (plan.Wants("splash2")) {
    RADIOPT_RETURN_IF_ERROR(add_file("splash2", "peers/splash2_room.gltf"));
    scenes_.back().self_reference = true;
    scenes_.back().peer = true;
  }
  if (plan.Wants("large")) {
    for (const FloorPlan& f : plan.floors) {
      ProceduralFloorOptions o;
      o.rooms_x = f.rooms_x;
      o.rooms_z = f.rooms_z;
      o.subdivision = f.subdivision;
      BenchScene s;
      s.suite = "large";
      s.name = "floor_" + std::to_string(f.rooms_x) + "x" + std::to_string(f.rooms_z) + "_k" +
               std::to_string(f.subdivision);
      s.source = "MakeFurnishedFloor(rooms " + std::to_string(f.rooms_x) + "x" +
                 std::to_string(f.rooms_z) + ", subdivision " + std::to_string(f.subdivision) + ")";
      RADIOPT_ASSIGN_OR_RETURN(s.scene, MakeFurnishedFloor(o));
      s.thresholds = {plan.options.large_threshold};
      scenes_.push_back(std::move(s));
    }
  }
  return OkStatus();
}

AccuracyRow AccuracySuite::Measure(const BenchContext& context, const BenchScene& s,
                                   const std::string& parameter, double value,
                                   const RadiosityOptions& options, int repeat) const {
  AccuracyRow row;
  row.suite = s.suite;
  row.scene = s.name;
  row.sweep = parameter;
  row.sweep_value = value;
  row.options = options;
  row.threads = context.plan->options.threads;
  row.repeat = repeat;
  row.triangles = s.scene.TriangleCount();
  row.load_1min = LoadAverage1();
  row.child =
      RunInChild([&] { return MeasurementJson(SolveAndMeasure(s.scene, options, repeat)).dump(); },
                 context.plan->options.max_run_seconds);
  if (row.child.ok) {
    const StatusOr<json> parsed_or = ParseJson<json>(row.child.output, "");
    const json parsed = parsed_or.ok() ? *parsed_or : json();
    if (!parsed.is_object()) {
      row.child.ok = false;
      row.child.message = "child exited with status 0 and no result";
    } else {
      row.result = MeasurementFromJson(parsed);
    }
  }
  return row;
}

void PrintHeader(std::ostream& log) {
  log << std::left << std::setw(22) << "scene" << std::right << std::setw(11) << "setting"
      << std::setw(9) << "leaves" << std::setw(10) << "links" << std::setw(8) << "L/leaf"
      << std::setw(7) << "sweeps" << std::setw(8) << "setup" << std::setw(8) << "lights"
      << std::setw(8) << "refine" << std::setw(8) << "solve" << std::setw(9) << "total"
      << std::setw(9) << "RSS MiB" << std::setw(6) << "load" << std::setw(11) << "error"
      << std::setw(9) << "vs peer"
      << "\n";
}

void AccuracySuite::PrintRow(const BenchContext& context, const AccuracyRow& r) const {
  std::ostream& log = *context.log;
  const std::string marker = r.role == "reference" ? " (ref)" : "";
  log << std::left << std::setw(22) << r.scene + marker << std::right << std::setw(11)
      << SettingLabel(r.sweep, r.sweep_value);
  if (!r.ok()) {
    log << "  FAILED: " << (r.child.ok ? r.result.message : r.child.message) << "\n";
    return;
  }
  const RadiositySummary& b = r.result.summary;
  log << std::setw(9) << b.leaves << std::setw(10) << b.links << std::setw(8)
      << FormatNumber(static_cast<double>(b.links) / std::max(1.0, static_cast<double>(b.leaves)),
                      3)
      << std::setw(7) << b.sweeps << std::setw(8) << FormatFixed(b.setup_time_s, 3) << std::setw(8)
      << FormatFixed(b.light_time_s, 3) << std::setw(8) << FormatFixed(b.refine_time_s, 3)
      << std::setw(8) << FormatFixed(b.solve_time_s, 3) << std::setw(9)
      << FormatFixed(b.total_time_s, 3) << std::setw(9)
      << FormatNumber(r.child.memory.peak_rss_mib, 4) << std::setw(6)
      << FormatNumber(r.load_1min, 2) << std::setw(11) << FormatPercent(r.error.value_or(kNan))
      << std::setw(9) << FormatPercent(r.peer_error_rgb.value_or(kNan)) << "\n";
}

// OUT/<scene>.dat (+ _peer.dat) and <scene>.png through plots/error_vs_time.gp.
void AccuracySuite::PlotErrorAgainstTime(const BenchContext& context, const BenchScene& s,
                                         const std::vector<AccuracyRow>& rows) const {
  const std::string& out = context.plan->options.out;
  const bool peer = peer_ && s.peer;
  std::ostringstream data;
  for (const AccuracyRow& r : rows) {
    const double t = r.total_s(), e = r.error.value_or(kNan);
    if (!std::isfinite(t) || !std::isfinite(e)) continue;
    const double peer_error = r.peer_error_rgb.value_or(kNan);
    data << t << " " << std::max(e, 1e-7) << " " << r.options.refinement.bf_threshold_relative
         << " " << (std::isfinite(peer_error) ? FormatNumber(peer_error, 6) : "NaN") << "\n";
  }
  if (data.str().empty()) return;
  std::ostringstream peer_data;
  if (peer) {
    for (const PeerTableRow& row : peer_->table) {
      double t = 0.0, e = 0.0;
      if (ParseDouble(row.time_s, &t) &&
          ParseDouble(row.error_vs_reference.substr(0, row.error_vs_reference.find(' ')), &e)) {
        peer_data << t << " " << e / 100.0 << " " << row.bf_epsilon << "\n";
      }
    }
  }
  const std::string dat = out + "/" + s.name + ".dat";
  const std::string peer_dat = out + "/" + s.name + "_peer.dat";
  if (!WriteFileAtomically(dat, data.str()).ok() ||
      (peer && !WriteFileAtomically(peer_dat, peer_data.str()).ok())) {
    std::cerr << "radiopt_bench: could not write " << dat << "\n";
    return;
  }
  std::ostringstream variables;
  variables << "data = " << GnuplotString(dat) << "\n"
            << "peer_data = " << GnuplotString(peer && !peer_data.str().empty() ? peer_dat : "")
            << "\npeer = " << (peer ? 1 : 0) << "\n"
            << "png = " << GnuplotString(out + "/" + s.name + ".png") << "\n"
            << "scene = " << GnuplotString(s.name) << "\n"
            << "threads = " << context.plan->options.threads << "\n";
  Plot(context, s.name, "error_vs_time.gp", variables.str());
}

// OUT/<scene>_<setting>.dat per swept setting and <scene>_settings.png
// through plots/settings.gp.
void AccuracySuite::PlotSettings(
    const BenchContext& context, const BenchScene& s,
    const std::map<std::string, std::vector<AccuracyRow>>& rows_by_sweep) const {
  const std::string& out = context.plan->options.out;
  std::string panels;
  for (const char* parameter : kSweepParameters) {
    const auto it = rows_by_sweep.find(parameter);
    if (it == rows_by_sweep.end()) continue;
    std::ostringstream data;
    for (const AccuracyRow& r : it->second) {
      const double t = r.total_s(), e = r.error.value_or(kNan);
      if (!std::isfinite(t) || !std::isfinite(e)) continue;
      // Log axes: an exact 0 (e.g. a tolerance that changes nothing) sits
      // on the floor of the plot.
      data << t << " " << std::max(e, 1e-12) << " " << r.sweep_value << "\n";
    }
    if (data.str().empty()) continue;
    const std::string dat = out + "/" + s.name + "_" + parameter + ".dat";
    if (!WriteFileAtomically(dat, data.str()).ok()) {
      std::cerr << "radiopt_bench: could not write " << dat << "\n";
      return;
    }
    panels += (panels.empty() ? "" : " ") + std::string(parameter);
  }
  if (panels.empty()) return;
  const std::vector<AccuracyRow>& first = rows_by_sweep.begin()->second;
  const bool analytic = !first.empty() && first.front().error_reference &&
                        first.front().error_reference->rfind("analytic", 0) == 0;
  std::ostringstream variables;
  variables << "prefix = " << GnuplotString(out + "/" + s.name) << "\n"
            << "panels = " << GnuplotString(panels) << "\n"
            << "png = " << GnuplotString(out + "/" + s.name + "_settings.png") << "\n"
            << "scene = " << GnuplotString(s.name) << "\n"
            << "threads = " << context.plan->options.threads << "\n"
            << "analytic = " << (analytic ? 1 : 0) << "\n";
  Plot(context, s.name + "_settings", "settings.gp", variables.str());
}

Status AccuracySuite::Run(const BenchContext& context, json* doc) {
  const BenchPlan& plan = *context.plan;
  const BenchOptions& o = plan.options;
  std::ostream& log = *context.log;
  if (std::any_of(scenes_.begin(), scenes_.end(), [](const BenchScene& s) { return s.peer; })) {
    peer_ = ReadPeerReference(o.peers_dir, &peer_message_);
    log << peer_message_ << "\n";
  }
  if (!scenes_.empty()) PrintHeader(log);
  json runs = json::array(), scene_summaries = json::array();
  for (const BenchScene& s : scenes_) {
    json summary = {{"suite", s.suite},
                    {"scene", s.name},
                    {"source", s.source},
                    {"surfaces", s.scene.surfaces.size()},
                    {"triangles", s.scene.TriangleCount()},
                    {"lights", s.scene.lights.size()},
                    {"error_reference", "none"},
                    {"time_to_1pct_s", nullptr},
                    {"threshold_to_1pct", nullptr}};
    RadiosityOptions base = plan.radiosity;
    std::vector<SweepPlan> sweeps = plan.sweeps;
    if (s.suite == "large") {
      // One BF threshold with the large suite's own settings, no reference.
      base.refinement.min_element_area_m2 = o.large_min_element_area;
      base.refinement.light_threshold_relative = o.large_light_threshold;
      sweeps = {{"bf_threshold", s.thresholds, 0.0}};
    }
    const int repeat = s.suite == "large" ? o.large_repeat : o.repeat;
    const bool peer = peer_ && s.peer;
    json sweep_summaries = json::array();
    std::map<std::string, std::vector<AccuracyRow>> rows_by_sweep;
    for (const SweepPlan& sweep : sweeps) {
      const bool bf = sweep.parameter == "bf_threshold";
      SweepSummary sweep_summary;
      sweep_summary.parameter = sweep.parameter;
      sweep_summary.values = sweep.values;
      std::optional<Reference> reference = s.analytic;
      if (s.self_reference) {
        // The swept setting made finer than any in the sweep, the others as
        // the rows, so each sweep's error is that setting's alone.
        RadiosityOptions options = base;
        ApplySetting(sweep.parameter, sweep.reference_value, &options);
        AccuracyRow row = Measure(context, s, sweep.parameter, sweep.reference_value, options, 1);
        row.role = "reference";
        if (row.ok()) {
          const std::vector<SurfaceMeans> converged = row.result.surfaces;
          reference = Reference{"self-converged (radiosity Y per surface, " +
                                    SettingLabel(sweep.parameter, sweep.reference_value) +
                                    ", other settings as the row)",
                                [converged](const std::vector<SurfaceMeans>& run) {
                                  return SelfConvergedError(run, converged);
                                }};
          if (peer) {
            row.peer_error_rgb = PeerError(peer_->polygons, converged, PeerChannel::kRgbSummed);
            row.peer_error_y = PeerError(peer_->polygons, converged, PeerChannel::kY);
          }
          if (bf) {
            summary["reference_surfaces"] = SurfacesJson(converged);
            if (peer) {
              summary["converged_vs_peer_rgb"] = *row.peer_error_rgb;
              summary["converged_vs_peer_y"] = *row.peer_error_y;
              json channels = json::array();
              for (PeerChannel c : {PeerChannel::kRed, PeerChannel::kGreen, PeerChannel::kBlue})
                channels.push_back(PeerError(peer_->polygons, converged, c));
              summary["converged_vs_peer_per_channel"] = channels;
            }
          }
        }
        if (bf) summary["reference_run"] = RowJson(row);
        runs.push_back(RowJson(row));
        PrintRow(context, row);
        sweep_summary.reference_run = std::move(row);
      }
      if (reference) sweep_summary.error_reference = reference->kind;
      if (bf) summary["error_reference"] = sweep_summary.error_reference;
      std::vector<AccuracyRow> rows;
      for (double value : sweep.values) {
        RadiosityOptions options = base;
        ApplySetting(sweep.parameter, value, &options);
        AccuracyRow row = Measure(context, s, sweep.parameter, value, options, repeat);
        row.role = "sweep";
        if (row.ok()) {
          if (reference) {
            row.error = reference->error(row.result.surfaces);
            row.error_reference = reference->kind;
          }
          if (peer) {
            row.peer_error_rgb =
                PeerError(peer_->polygons, row.result.surfaces, PeerChannel::kRgbSummed);
            row.peer_error_y = PeerError(peer_->polygons, row.result.surfaces, PeerChannel::kY);
          }
        }
        PrintRow(context, row);
        runs.push_back(RowJson(row));
        rows.push_back(std::move(row));
      }
      // The fastest run of the sweep within the accuracy target of its reference.
      std::vector<TimedError> timed;
      for (const AccuracyRow& r : rows)
        timed.push_back({r.total_s(), r.error.value_or(kNan), r.sweep_value});
      const int fastest = FastestWithin(timed, context.targets.max_relative_error);
      if (fastest >= 0) {
        sweep_summary.time_to_1pct_s = timed[fastest].total_s;
        sweep_summary.value_to_1pct = timed[fastest].setting;
      }
      if (bf) {
        summary["time_to_1pct_s"] = NullIfNan(sweep_summary.time_to_1pct_s);
        summary["threshold_to_1pct"] = NullIfNan(sweep_summary.value_to_1pct);
        if (reference) PlotErrorAgainstTime(context, s, rows);
      }
      json sweep_json = {{"parameter", sweep_summary.parameter},
                         {"values", sweep_summary.values},
                         {"error_reference", sweep_summary.error_reference},
                         {"time_to_1pct_s", NullIfNan(sweep_summary.time_to_1pct_s)},
                         {"value_to_1pct", NullIfNan(sweep_summary.value_to_1pct)}};
      if (sweep_summary.reference_run)
        sweep_json["reference_run"] = RowJson(*sweep_summary.reference_run);
      sweep_summaries.push_back(sweep_json);
      if (reference) rows_by_sweep[sweep.parameter] = std::move(rows);
    }
    summary["sweeps"] = sweep_summaries;
    scene_summaries.push_back(summary);
    if (s.suite != "large" && !rows_by_sweep.empty()) PlotSettings(context, s, rows_by_sweep);
  }

  if (!scene_summaries.empty())
    log << "\nscene                   fastest run within "
        << FormatNumber(100.0 * context.targets.max_relative_error, 3)
        << " % of its reference, per sweep\n";
  for (const json& s : scene_summaries) {
    log << std::left << std::setw(24) << s["scene"].get<std::string>() << std::right;
    bool first = true;
    for (const json& w : s["sweeps"]) {
      log << (first ? "" : "; ") << w["parameter"].get<std::string>() << ": ";
      first = false;
      if (w["time_to_1pct_s"].is_null()) {
        log << (w["error_reference"] == "none"
                    ? std::string("no reference")
                    : "none within " + FormatNumber(100.0 * context.targets.max_relative_error, 3) +
                          " %");
      } else {
        log << FormatNumber(w["time_to_1pct_s"].get<double>(), 3) << " s at "
            << SettingLabel(w["parameter"].get<std::string>(), w["value_to_1pct"].get<double>());
      }
    }
    if (s.contains("converged_vs_peer_rgb")) {
      log << "; converged answer vs SPLASH-2 reference: "
          << FormatPercent(s["converged_vs_peer_rgb"].get<double>()) << " (RGB), "
          << FormatPercent(s["converged_vs_peer_y"].get<double>()) << " (Y)";
    }
    log << "\n";
  }
  if (peer_ && !peer_->table.empty()) {
    log << "SPLASH-2 peer (its README, one thread):";
    for (const PeerTableRow& row : peer_->table)
      log << " BF " << FormatNumber(row.bf_epsilon, 3) << ": " << row.time_s << " s, "
          << row.error_vs_reference << ";";
    log << "\n";
  }

  (*doc)["scenes"] = scene_summaries;
  (*doc)["runs"] = runs;
  if (peer_) {
    (*doc)["peer"] = {{"reference", peer_->source}, {"readme_table", PeerTableJson(peer_->table)}};
  } else if (!peer_message_.empty()) {
    (*doc)["peer"] = {{"skipped", peer_message_}};
  }
  if (runs.empty()) return OkStatus();
  std::ostringstream csv;
  for (size_t c = 0; c < std::size(kCsvColumns); ++c) csv << (c ? "," : "") << kCsvColumns[c];
  csv << "\n";
  for (const json& r : runs) {
    for (size_t c = 0; c < std::size(kCsvColumns); ++c)
      csv << (c ? "," : "") << CsvCell(r, kCsvColumns[c]);
    csv << "\n";
  }
  return WriteFileAtomically(o.out + "/bench.csv", csv.str());
}

}  // namespace

std::unique_ptr<Suite> MakeAccuracySuite() { return std::make_unique<AccuracySuite>(); }

}  // namespace bench_internal
}  // namespace radiopt
