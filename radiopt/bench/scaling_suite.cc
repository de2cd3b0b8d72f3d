// The scaling suite: procedural furnished buildings (MakeFurnishedBuilding)
// from ~1 k to >= 1 M input triangles, solved with the cluster hierarchy
// (RefinementOptions::clustering) and, beside it, without, each in a child
// with its own peak memory and time limit; power-law fits of time and links
// against input triangles, the speed and memory targets (bench/targets.json
// "scaling"), accuracy rows against a finer threshold on the small sizes,
// and a log-log plot (bench/plots/scaling.gp). bench/README.md "Scaling"
// describes every key.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/bench/metrics.h"

namespace radiopt {
namespace bench_internal {
namespace {

using nlohmann::json;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct ScalingScene {
  ScalingSize size;
  Scene scene;
};

// One child's solve of one size with one algorithm.
struct ScalingRow {
  const ScalingSize* size = nullptr;
  std::string role = "row";  // "row" or "reference" (the finer threshold).
  bool clustering = true;
  double bf_threshold = 0.0;
  double load_1min = -1.0;
  bool timed_out = false;
  bool skipped = false;  // Not run: a smaller size of the series hit a limit.
  std::string message;   // Why not ok.
  ChildResult child;
  SolveMeasurement result;
  std::optional<double> error;
  double cpu_s = kNan;  // The child's CPU time of the solve.

  bool ok() const { return !skipped && child.ok && result.ok; }
  // Peak RSS above the harness's baseline per link (light links included):
  // everything the solve holds, elements and visibility structures too.
  double BytesPerLink() const {
    const double links = static_cast<double>(result.summary.links + result.summary.light_links);
    const double mib = child.memory.peak_rss_mib - child.memory.baseline_rss_mib;
    return ok() && links > 0 ? mib * 1048576.0 / links : kNan;
  }
};

json NullIfNan(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json RowJson(const ScalingRow& r) {
  const ScalingSize& s = *r.size;
  json row = ChildJson(r.child);
  if (r.child.ok) {
    json measured = MeasurementJson(r.result);
    measured.erase("surfaces");
    row.update(measured);
  }
  row["ok"] = r.ok();
  if (!r.ok()) row["message"] = r.message;
  row["role"] = r.role;
  row["size"] = s.spec;
  row["storeys"] = s.building.storeys;
  row["rooms_x"] = s.building.rooms_x;
  row["rooms_z"] = s.building.rooms_z;
  row["rooms"] = s.building.storeys * s.building.rooms_x * s.building.rooms_z;
  row["triangles"] = s.triangles;
  row["clustering"] = r.clustering;
  row["bf_threshold"] = r.bf_threshold;
  row["timed_out"] = r.timed_out;
  row["skipped"] = r.skipped;
  row["load_1min"] = r.load_1min;
  row["bytes_per_link"] = NullIfNan(r.BytesPerLink());
  row["cpu_s"] = NullIfNan(r.cpu_s);
  if (r.error) row["error"] = NullIfNan(*r.error);
  return row;
}

json FitJson(const PowerLawFit& fit) {
  return {{"exponent", NullIfNan(fit.exponent)},
          {"coefficient", NullIfNan(fit.coefficient)},
          {"points", fit.points}};
}

std::string FitLabel(const PowerLawFit& fit) {
  return fit.ok ? "n^" + FormatNumber(fit.exponent, 3) : std::string("no fit");
}

class ScalingSuite : public Suite {
 public:
  std::string name() const override { return "scaling"; }
  Status Load(const BenchContext& context) override;
  Status Run(const BenchContext& context, json* doc) override;

 private:
  ScalingRow Measure(const BenchContext& context, const ScalingScene& s, bool clustering,
                     double threshold) const;
  void PrintRow(const BenchContext& context, const ScalingRow& r) const;

  std::vector<ScalingScene> scenes_;
};

Status ScalingSuite::Load(const BenchContext& context) {
  for (const ScalingSize& size : context.plan->scaling_sizes) {
    ScalingScene s;
    s.size = size;
    RADIOPT_ASSIGN_OR_RETURN(s.scene, MakeFurnishedBuilding(size.building));
    scenes_.push_back(std::move(s));
  }
  return OkStatus();
}

ScalingRow ScalingSuite::Measure(const BenchContext& context, const ScalingScene& s,
                                 bool clustering, double threshold) const {
  const BenchOptions& o = context.plan->options;
  ScalingRow row;
  row.size = &s.size;
  row.clustering = clustering;
  row.bf_threshold = threshold;
  row.load_1min = LoadAverage1();
  RadiosityOptions options = context.plan->radiosity;
  options.refinement.bf_threshold_relative = threshold;
  options.refinement.clustering = clustering;
  if (clustering)
    options.refinement.cluster_source_error_factor = o.scaling_cluster_source_error_factor;
  row.child = RunInChild(
      [&] {
        // CPU time of the solve: on a loaded machine the phases' wall times
        // grow with the load, the CPU time much less.
        const double cpu_start_s = ProcessCpuSeconds();
        json measured = MeasurementJson(SolveAndMeasure(s.scene, options, /*repeat=*/1));
        measured["cpu_s"] = ProcessCpuSeconds() - cpu_start_s;
        return measured.dump();
      },
      o.scaling_max_run_seconds, o.scaling_max_memory_mib);
  if (!row.child.ok) {
    row.timed_out = row.child.message.rfind("timed out", 0) == 0;
    row.message = row.timed_out ? "timed out after --scaling_max_run_seconds=" +
                                      std::to_string(o.scaling_max_run_seconds)
                                : row.child.message;
    return row;
  }
  const StatusOr<json> parsed = ParseJson<json>(row.child.output, "");
  if (!parsed.ok() || !parsed->is_object()) {
    row.child.ok = false;
    row.message = "child exited with status 0 and no result";
    return row;
  }
  row.result = MeasurementFromJson(*parsed);
  row.cpu_s = parsed->value("cpu_s", kNan);
  if (!row.result.ok) row.message = row.result.message;
  return row;
}

void PrintHeader(std::ostream& log) {
  log << std::left << std::setw(10) << "size" << std::right << std::setw(9) << "tris"
      << std::setw(6) << "clus" << std::setw(9) << "clusters" << std::setw(9) << "leaves"
      << std::setw(11) << "links" << std::setw(10) << "cl.links" << std::setw(8) << "setup"
      << std::setw(8) << "lights" << std::setw(9) << "refine" << std::setw(8) << "solve"
      << std::setw(9) << "total" << std::setw(9) << "CPU s" << std::setw(9) << "RSS MiB"
      << std::setw(8) << "B/link" << std::setw(6) << "load" << std::setw(10) << "error"
      << "\n";
}

void ScalingSuite::PrintRow(const BenchContext& context, const ScalingRow& r) const {
  std::ostream& log = *context.log;
  log << std::left << std::setw(10) << r.size->spec + (r.role == "reference" ? " ref" : "")
      << std::right << std::setw(9) << r.size->triangles << std::setw(6)
      << (r.clustering ? "on" : "off");
  if (!r.ok()) {
    log << "  "
        << (r.timed_out ? "TIME LIMIT: "
            : r.skipped ? "SKIPPED: "
                        : "FAILED: ")
        << r.message << "\n";
    return;
  }
  const RadiositySummary& b = r.result.summary;
  log << std::setw(9) << b.clusters << std::setw(9) << b.leaves << std::setw(11) << b.links
      << std::setw(10) << b.cluster_links << std::setw(8) << FormatFixed(b.setup_time_s, 2)
      << std::setw(8) << FormatFixed(b.light_time_s, 2) << std::setw(9)
      << FormatFixed(b.refine_time_s, 2) << std::setw(8) << FormatFixed(b.solve_time_s, 2)
      << std::setw(9) << FormatFixed(b.total_time_s, 2) << std::setw(9) << FormatFixed(r.cpu_s, 2)
      << std::setw(9) << FormatNumber(r.child.memory.peak_rss_mib, 4) << std::setw(8)
      << FormatNumber(r.BytesPerLink(), 3) << std::setw(6) << FormatNumber(r.load_1min, 2)
      << std::setw(10) << (r.error ? FormatPercent(*r.error) : std::string("-"))
      << (b.link_budget_reached ? "  (link budget reached)" : "") << "\n";
  const LinkCensus& n = r.result.census;
  log << "          links element-element " << n.element_element << " (input pairs "
      << r.result.input_pair_links << "), element<-cluster " << n.element_cluster
      << ", cluster<-element " << n.cluster_element << ", cluster-cluster " << n.cluster_cluster
      << "\n";
}

Status ScalingSuite::Run(const BenchContext& context, json* doc) {
  const BenchOptions& o = context.plan->options;
  std::ostream& log = *context.log;
  log << "\nscaling: BF " << FormatNumber(o.scaling_threshold) << ", cluster source error factor "
      << FormatNumber(o.scaling_cluster_source_error_factor) << ", threads " << o.threads
      << ", limit " << o.scaling_max_run_seconds << " s"
      << (o.scaling_max_memory_mib > 0
              ? ", memory cap " + std::to_string(o.scaling_max_memory_mib) + " MiB"
              : std::string())
      << "\n";
  PrintHeader(log);
  std::vector<ScalingRow> rows, references;
  // A series stops at the first size that hits a limit: the larger ones
  // would too, and each costs the full limit to find out.
  bool clustered_stopped = false, unclustered_stopped = false;
  for (const ScalingScene& s : scenes_) {
    std::optional<std::vector<SurfaceMeans>> converged;
    if (s.size.triangles <= o.scaling_accuracy_max_triangles) {
      ScalingRow reference =
          Measure(context, s, /*clustering=*/true, o.scaling_threshold / o.reference_factor);
      reference.role = "reference";
      if (reference.ok()) converged = reference.result.surfaces;
      PrintRow(context, reference);
      references.push_back(std::move(reference));
    }
    for (const bool clustering : {true, false}) {
      if (!clustering && !o.scaling_unclustered) continue;
      bool& stopped = clustering ? clustered_stopped : unclustered_stopped;
      ScalingRow row;
      if (stopped) {
        row.size = &s.size;
        row.clustering = clustering;
        row.bf_threshold = o.scaling_threshold;
        row.skipped = true;
        row.message = "a smaller size of this series did not finish";
      } else {
        row = Measure(context, s, clustering, o.scaling_threshold);
        if (!row.ok()) stopped = true;
        if (row.ok() && converged) row.error = SelfConvergedError(row.result.surfaces, *converged);
      }
      PrintRow(context, row);
      rows.push_back(std::move(row));
    }
  }

  // Fits per series over the rows that finished.
  struct Series {
    std::string name;
    bool clustering;
    bool links;  // Else total time.
  };
  const std::vector<Series> series = {{"time_clustered", true, false},
                                      {"links_clustered", true, true},
                                      {"time_unclustered", false, false},
                                      {"links_unclustered", false, true}};
  json fits = json::object();
  std::map<std::string, PowerLawFit> fit_of;
  for (const Series& f : series) {
    std::vector<double> x, y;
    for (const ScalingRow& r : rows) {
      if (!r.ok() || r.clustering != f.clustering) continue;
      x.push_back(static_cast<double>(r.size->triangles));
      y.push_back(f.links ? static_cast<double>(r.result.summary.links)
                          : r.result.summary.total_time_s);
    }
    fit_of[f.name] = FitPowerLaw(x, y);
    fits[f.name] = FitJson(fit_of[f.name]);
  }
  log << "fitted exponents against input triangles (least squares on log-log):";
  for (const Series& f : series)
    log << " " << f.name << " " << FormatNumber(fit_of[f.name].exponent, 3) << " ("
        << fit_of[f.name].points << " points);";
  log << "\n";

  std::vector<ScalingPoint> clustered;
  for (const ScalingRow& r : rows) {
    if (!r.clustering) continue;
    clustered.push_back({r.size->triangles, r.ok(), r.ok() ? r.result.summary.total_time_s : kNan,
                         r.ok() ? r.child.memory.peak_rss_mib : kNan});
  }
  const PowerLawFit& links_fit = fit_of["links_clustered"];
  json targets = json::array();
  for (const ScalingVerdict& v :
       JudgeScaling(context.targets.scaling, clustered, links_fit.ok ? links_fit.exponent : kNan)) {
    log << "target " << v.name << ": " << v.verdict << " (" << v.detail << ")\n";
    targets.push_back({{"name", v.name},
                       {"verdict", v.verdict},
                       {"holds", v.verdict == "holds"},
                       {"row_triangles", v.row_triangles},
                       {"detail", v.detail}});
  }

  json rows_json = json::array(), references_json = json::array();
  for (const ScalingRow& r : rows) rows_json.push_back(RowJson(r));
  for (const ScalingRow& r : references) references_json.push_back(RowJson(r));
  (*doc)["scaling"] = {
      {"bf_threshold", o.scaling_threshold},
      {"reference_factor", o.reference_factor},
      {"cluster_source_error_factor", o.scaling_cluster_source_error_factor},
      {"error_reference",
       "the same size with clustering at bf_threshold / reference_factor; relative L1 of "
       "surfaces' mean radiosity Y (SelfConvergedError)"},
      {"max_run_seconds", o.scaling_max_run_seconds},
      {"max_memory_mib", o.scaling_max_memory_mib},
      {"time", "RadiositySummary::total_time_s"},
      {"bytes_per_link", "(peak_rss_mib - baseline_rss_mib) * 2^20 / (links + light_links)"},
      {"rows", rows_json},
      {"references", references_json},
      {"fits", fits},
      {"targets", targets}};

  // scaling.csv and the log-log plot of time and links.
  const char* const columns[] = {"size",      "triangles",     "clustering",     "ok",
                                 "timed_out", "skipped",       "clusters",       "leaves",
                                 "links",     "cluster_links", "light_links",    "setup_s",
                                 "lights_s",  "refine_s",      "solve_s",        "total_s",
                                 "cpu_s",     "peak_rss_mib",  "bytes_per_link", "error",
                                 "load_1min", "message"};
  // Where the links go (TransportOperator::Census), after the rest.
  const char* const census_columns[] = {"element_element_links", "input_pair_links",
                                        "element_cluster_links", "cluster_element_links",
                                        "cluster_cluster_links"};
  std::vector<const char*> all_columns(std::begin(columns), std::end(columns));
  all_columns.insert(all_columns.end(), std::begin(census_columns), std::end(census_columns));
  std::ostringstream csv, dat;
  for (size_t c = 0; c < all_columns.size(); ++c) csv << (c ? "," : "") << all_columns[c];
  csv << "\n";
  for (const json& r : rows_json) {
    for (size_t c = 0; c < all_columns.size(); ++c)
      csv << (c ? "," : "") << CsvCell(r, all_columns[c]);
    csv << "\n";
  }
  RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(o.out + "/scaling.csv", csv.str()));
  dat << "# triangles clustered_total_s clustered_links unclustered_total_s unclustered_links\n";
  for (const ScalingScene& s : scenes_) {
    double values[4] = {kNan, kNan, kNan, kNan};
    for (const ScalingRow& r : rows) {
      if (r.size != &s.size || !r.ok()) continue;
      const int base = r.clustering ? 0 : 2;
      values[base] = r.result.summary.total_time_s;
      values[base + 1] = static_cast<double>(r.result.summary.links);
    }
    dat << s.size.triangles;
    for (double v : values) dat << " " << (std::isfinite(v) ? FormatNumber(v, 6) : "NaN");
    dat << "\n";
  }
  const std::string dat_path = o.out + "/scaling.dat";
  RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(dat_path, dat.str()));
  std::ostringstream variables;
  variables << "data = " << GnuplotString(dat_path) << "\n"
            << "png = " << GnuplotString(o.out + "/scaling.png") << "\n"
            << "time_fit_on = " << GnuplotString(FitLabel(fit_of["time_clustered"])) << "\n"
            << "time_fit_off = " << GnuplotString(FitLabel(fit_of["time_unclustered"])) << "\n"
            << "links_fit_on = " << GnuplotString(FitLabel(fit_of["links_clustered"])) << "\n"
            << "links_fit_off = " << GnuplotString(FitLabel(fit_of["links_unclustered"])) << "\n"
            << "threads = " << o.threads << "\n";
  Plot(context, "scaling", "scaling.gp", variables.str());
  return OkStatus();
}

}  // namespace

std::unique_ptr<Suite> MakeScalingSuite() { return std::make_unique<ScalingSuite>(); }

}  // namespace bench_internal
}  // namespace radiopt
