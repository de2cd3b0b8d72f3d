// The truth suite: radiopt at its default settings against the unbiased
// reference light tracer (reference/light_tracer.h) on the default room, the
// SPLASH-2 room (as the reader gives it: the board that lies inside its back
// wall is clipped out of the wall, scene/coplanar_overlap.h, so that both
// tools see one unambiguous geometry),
// the final designs of the optimiser experiments (optimised here, then
// solved afresh) and the EN 12464-1 office's calculation grids. Per scene:
// the area-weighted L1 error and its signed part, the reference's own
// standard error, every surface with >= 1 % of the area, absorbed/emitted
// of both, the grid points' RMS and largest error (the office's grids and
// the designs' goal grids), each against the targets in bench/targets.json
// ("truth"); and for the designs every goal as the optimiser's model, the
// fresh solve and the reference judge it.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/reference/light_tracer.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/grids.h"
#include "radiopt/solve/grids_file.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {
namespace bench_internal {
namespace {

using nlohmann::json;

// A surface takes part in the per-surface verdict with this share of the
// scene's area (the issue of small parts: their noise and their weight).
constexpr double kMinAreaShare = 0.01;

struct TruthCase {
  std::string name;
  std::string source;  // File, or "optimised <goals>".
  Scene scene;
  std::vector<ReferencePoint> points;  // Grid points, then edge points (office).
  std::vector<Grid> grids;
  std::vector<CalculationPoint> edge_points;
  std::string note;
  // An optimised design: its problem, final design vector and the goals as
  // the optimiser's model judged them there.
  std::shared_ptr<const DesignProblem> problem;
  Eigen::VectorXd x;
  std::vector<GoalOutcome> model_goals;
};

// The grids' points, in order, as points for the reference to trace.
std::vector<ReferencePoint> ReferencePointsOf(const std::vector<Grid>& grids) {
  std::vector<ReferencePoint> points;
  for (const Grid& grid : grids)
    for (const CalculationPoint& p : grid.points)
      points.push_back(ReferencePoint{p.name, p.position_m, p.normal});
  return points;
}

// Points 0.125 m from the edges of the axis-aligned room [lo, hi] (walls,
// ceiling and floor, and the wall corners), where a calculation point sees
// the neighbouring surface at close range: the points an EN 12464-1 grid's
// border leaves out and designers still read (the issue's +7 … +12 % against
// Radiance on the top of an office's walls).
std::vector<CalculationPoint> EdgePoints(const Vec3& lo, const Vec3& hi) {
  constexpr double kInset = 0.125;
  std::vector<CalculationPoint> points;
  auto add = [&](const std::string& name, const Vec3& p, const Vec3& n) {
    points.push_back({"Edge " + name, p, n});
  };
  const Vec3 mid = 0.5 * (lo + hi);
  for (double y : {lo.y() + kInset, hi.y() - kInset}) {
    const std::string level = y > mid.y() ? "top" : "bottom";
    for (double z : {lo.z() + kInset, mid.z()}) {
      add("x0 " + level + " z=" + FormatNumber(z, 3), {lo.x(), y, z}, {1, 0, 0});
      add("x1 " + level + " z=" + FormatNumber(z, 3), {hi.x(), y, z}, {-1, 0, 0});
    }
    for (double x : {lo.x() + kInset, mid.x()}) {
      add("z0 " + level + " x=" + FormatNumber(x, 3), {x, y, lo.z()}, {0, 0, 1});
      add("z1 " + level + " x=" + FormatNumber(x, 3), {x, y, hi.z()}, {0, 0, -1});
    }
  }
  for (double z : {lo.z() + kInset, mid.z()}) {
    add("ceiling x0 z=" + FormatNumber(z, 3), {lo.x() + kInset, hi.y(), z}, {0, -1, 0});
    add("floor x0 z=" + FormatNumber(z, 3), {lo.x() + kInset, lo.y(), z}, {0, 1, 0});
  }
  for (double x : {lo.x() + kInset, mid.x()}) {
    add("ceiling z0 x=" + FormatNumber(x, 3), {x, hi.y(), lo.z() + kInset}, {0, -1, 0});
    add("floor z0 x=" + FormatNumber(x, 3), {x, lo.y(), lo.z() + kInset}, {0, 1, 0});
  }
  return points;
}

// The reader's notes on coplanar overlaps it clipped (or could not).
std::string CoplanarNotes(const Scene& scene) {
  std::string notes;
  for (const std::string& w : scene.warnings)
    if (w.rfind("coplanar overlap: ", 0) == 0) notes += (notes.empty() ? "" : "; ") + w;
  return notes;
}

class TruthSuite final : public Suite {
 public:
  std::string name() const override { return "truth"; }

  Status Load(const BenchContext& context) override {
    const BenchPlan& plan = *context.plan;
    const std::string dir = plan.options.testdata_dir;
    auto add_file = [&](const std::string& name, const std::string& relative) -> Status {
      TruthCase c;
      c.name = name;
      c.source = dir + "/" + relative;
      RADIOPT_ASSIGN_OR_RETURN(c.scene, ReadGltfScene(c.source));
      c.note = CoplanarNotes(c.scene);
      cases_.push_back(std::move(c));
      return OkStatus();
    };
    RADIOPT_RETURN_IF_ERROR(add_file("default room", "default/conference_room.gltf"));
    RADIOPT_RETURN_IF_ERROR(add_file("SPLASH-2 room", "peers/splash2_room.gltf"));
    RADIOPT_ASSIGN_OR_RETURN(optimizer_scene_, ReadSceneFlag(plan.options.optimizer_scene));
    for (const std::string& path : plan.truth_goals) {
      StatusOr<Goals> goals = ReadGoalsFile(path, optimizer_scene_);
      if (!goals.ok()) return goals.status();
      goals_.push_back({path, std::move(goals).value()});
    }
    RADIOPT_RETURN_IF_ERROR(add_file("EN 12464-1 office", "office/en12464_office.gltf"));
    RADIOPT_ASSIGN_OR_RETURN(const std::vector<GridDefinition> definitions,
                             ReadGridsFile(dir + "/office/en12464_office_grids.json"));
    TruthCase& office = cases_.back();
    RADIOPT_ASSIGN_OR_RETURN(office.grids, LayOutGrids(office.scene, definitions));
    office.points = ReferencePointsOf(office.grids);
    // The office is the box [0, 4.8] × [0, 2.8] × [0, 3.6] m
    // (testdata/generate_testdata.py).
    office.edge_points = EdgePoints(Vec3(0, 0, 0), Vec3(4.8, 2.8, 3.6));
    for (const CalculationPoint& p : office.edge_points)
      office.points.push_back(ReferencePoint{p.name, p.position_m, p.normal});
    return OkStatus();
  }

  Status Run(const BenchContext& context, json* doc) override {
    std::ostream& log = *context.log;
    const BenchPlan& plan = *context.plan;
    // The optimised designs, inserted after the two rooms.
    std::vector<TruthCase> designs;
    for (const auto& [path, goals] : goals_) {
      TruthCase c;
      c.name = "optimised " + Stem(path);
      c.source = path;
      const Status optimised = Optimise(goals, plan, &c);
      if (!optimised.ok()) {
        log << "truth: " << c.name << ": " << optimised.message() << "\n";
        (*doc)["truth"]["failed"].push_back({{"case", c.name}, {"message", optimised.message()}});
        continue;
      }
      designs.push_back(std::move(c));
    }
    cases_.insert(cases_.begin() + 2, std::make_move_iterator(designs.begin()),
                  std::make_move_iterator(designs.end()));

    const TruthTargets& targets = context.targets.truth;
    log << "\ntruth: radiopt (default settings) against the reference light tracer ("
        << plan.options.truth_photons << " photons"
        << ", " << plan.options.truth_paths_per_point << " paths per point)\n";
    log << std::left << std::setw(34) << "scene" << std::right << std::setw(9) << "L1 %"
        << std::setw(10) << "signed %" << std::setw(9) << "ref σ %" << std::setw(11) << "worst surf"
        << std::setw(12) << "abs/em r" << std::setw(12) << "abs/em t" << std::setw(9) << "solve s"
        << std::setw(9) << "trace s"
        << "\n";
    json rows = json::array();
    for (const TruthCase& c : cases_) {
      json row = Measure(c, plan, targets);
      log << std::left << std::setw(34) << c.name << std::right;
      if (!row.value("ok", false)) {
        log << "  failed: " << row.value("message", std::string()) << "\n";
        rows.push_back(std::move(row));
        continue;
      }
      log << std::setw(9) << FormatNumber(100 * row["l1_relative"].get<double>(), 3)
          << std::setw(10) << FormatNumber(100 * row["signed_relative"].get<double>(), 3)
          << std::setw(9)
          << FormatNumber(100 * row["reference_standard_error_relative"].get<double>(), 2)
          << std::setw(11) << FormatNumber(100 * row["worst_surface_relative"].get<double>(), 3)
          << std::setw(12) << FormatNumber(row["engine_absorbed_fraction"].get<double>(), 4)
          << std::setw(12) << FormatNumber(row["reference_absorbed_fraction"].get<double>(), 4)
          << std::setw(9) << FormatNumber(row["solve_s"].get<double>(), 3) << std::setw(9)
          << FormatNumber(row["reference_s"].get<double>(), 3) << "\n";
      for (const json& s : row["surfaces"])
        log << "    " << std::left << std::setw(30) << s["name"].get<std::string>() << std::right
            << std::setw(8) << FormatNumber(100 * s["area_share"].get<double>(), 2) << " % area"
            << std::setw(10) << FormatNumber(s["reference_lux"].get<double>(), 4) << " lx"
            << std::setw(10) << FormatNumber(100 * s["relative_error"].get<double>(), 3) << " %\n";
      if (row.contains("points"))
        log << "    points: " << row["points"]["compared"] << ", RMS "
            << FormatNumber(100 * row["points"]["rms_relative"].get<double>(), 3) << " %, max "
            << FormatNumber(100 * row["points"]["max_abs_relative"].get<double>(), 3) << " % at "
            << row["points"]["max_point"].get<std::string>() << " (reference σ "
            << FormatNumber(
                   100 * row["points"]["reference_standard_error_rms_relative"].get<double>(), 2)
            << " % RMS), " << FormatNumber(row["points"]["time_s"].get<double>(), 3) << " s\n";
      if (row.contains("edge_points_summary"))
        log << "    edge points: RMS "
            << FormatNumber(100 * row["edge_points_summary"]["rms_relative"].get<double>(), 3)
            << " %, max "
            << FormatNumber(100 * row["edge_points_summary"]["max_abs_relative"].get<double>(), 3)
            << " %\n";
      if (row.contains("edge_points"))
        for (const json& p : row["edge_points"])
          log << "    " << std::left << std::setw(30) << p["name"].get<std::string>() << std::right
              << std::setw(10) << FormatNumber(p["reference_lux"].get<double>(), 4) << " lx ± "
              << FormatNumber(p["reference_standard_error_lux"].get<double>(), 2) << std::setw(10)
              << FormatNumber(100 * p["relative_error"].get<double>(), 3) << " %\n";
      if (row.contains("goals"))
        for (const json& g : row["goals"]) {
          auto yes = [&](const char* key) { return g["holds"][key].get<bool>() ? "yes" : "no"; };
          log << "    goal " << std::left << std::setw(36) << g["label"].get<std::string>()
              << std::right << " model " << FormatNumber(g["model"].get<double>(), 4) << ", fresh "
              << FormatNumber(g["fresh"].get<double>(), 4);
          if (g["reference"].is_null()) {
            log << ", reference n/a (" << g["reference_unavailable"].get<std::string>() << ")\n";
            continue;
          }
          log << ", reference " << FormatNumber(g["reference"].get<double>(), 4) << " ± "
              << FormatNumber(g["reference_standard_error"].get<double>(), 2) << " (fresh "
              << FormatNumber(100 * g["fresh_relative_error"].get<double>(), 3)
              << " %); holds in model/fresh/reference: " << yes("model") << "/" << yes("fresh")
              << "/" << yes("reference") << "\n";
        }
      if (!c.note.empty()) log << "    note: " << c.note << "\n";
      log << "    targets: " << row["verdict"].dump() << "\n";
      rows.push_back(std::move(row));
    }
    (*doc)["truth"]["targets"] = {{"max_l1_relative", targets.max_l1_relative},
                                  {"max_surface_relative", targets.max_surface_relative},
                                  {"max_energy_difference", targets.max_energy_difference},
                                  {"max_point_rms_relative", targets.max_point_rms_relative},
                                  {"max_point_abs_relative", targets.max_point_abs_relative}};
    (*doc)["truth"]["scenes"] = std::move(rows);
    return OkStatus();
  }

 private:
  // The goals' optimised design of the optimizer scene: BuildDesignProblem,
  // Optimize (the goals' own iteration limit), DesignSpace::Apply; the
  // goals' grids become the case's points.
  Status Optimise(const Goals& goals, const BenchPlan& plan, TruthCase* c) const {
    DesignProblemOptions options;
    options.radiosity.threads = plan.optimizer_threads;
    RADIOPT_ASSIGN_OR_RETURN(std::unique_ptr<DesignProblem> problem,
                             BuildDesignProblem(optimizer_scene_, goals, options));
    OptimizerSummary summary;
    RADIOPT_RETURN_IF_ERROR(Optimize(*problem, goals.optimizer, &summary));
    c->x = summary.final_x;
    c->scene = problem->model->space().Apply(c->x.data());
    c->model_goals = summary.goals;  // Optimize judged them at final_x.
    c->grids = problem->goals.grids;
    c->points = ReferencePointsOf(c->grids);
    c->problem = std::move(problem);
    return OkStatus();
  }

  // Each goal of a design as the model, the fresh solve and the reference
  // judge it (parallel lists).
  static json GoalRows(const std::vector<GoalOutcome>& model, const std::vector<GoalOutcome>& fresh,
                       const std::vector<ReferenceGoal>& reference) {
    json rows = json::array();
    for (size_t k = 0; k < fresh.size() && k < model.size() && k < reference.size(); ++k) {
      const ReferenceGoal& r = reference[k];
      json row = {{"label", fresh[k].label},
                  {"model", model[k].final_value},
                  {"fresh", fresh[k].final_value},
                  {"holds", {{"model", model[k].satisfied}, {"fresh", fresh[k].satisfied}}}};
      if (r.available) {
        row["reference"] = r.value;
        row["reference_standard_error"] = r.standard_error;
        row["fresh_relative_error"] = r.value != 0.0 ? fresh[k].final_value / r.value - 1.0 : 0.0;
        row["holds"]["reference"] = r.satisfied;
      } else {
        row["reference"] = nullptr;
        row["reference_unavailable"] = r.unavailable_reason;
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }

  json Measure(const TruthCase& c, const BenchPlan& plan, const TruthTargets& targets) const {
    RadiosityOptions options;
    options.threads = plan.optimizer_threads;
    RadiositySummary summary;
    const auto solve_start = std::chrono::steady_clock::now();
    // A design is solved by CheckFinalDesign (the same solve, and its goals).
    StatusOr<FinalDesignCheck> check = FailedPreconditionError("no design");
    StatusOr<RadiositySolution> solution = FailedPreconditionError("not solved");
    if (c.problem != nullptr) {
      check = CheckFinalDesign(*c.problem, c.x, options);
      if (!check.ok())
        return {{"case", c.name}, {"ok", false}, {"message", check.status().message()}};
      summary = check->solve_summary;
      solution = std::move(check->solution);
    } else {
      solution = SolveRadiosity(c.scene, options, &summary);
    }
    const double solve_s = SecondsSince(solve_start);
    if (!solution.ok())
      return {{"case", c.name}, {"ok", false}, {"message", solution.status().message()}};
    const std::vector<SurfaceStatistics> stats = ComputeSurfaceStatistics(*solution);
    const EnergyBalance energy = ComputeEnergyBalance(*solution);

    LightTracerOptions tracer;
    tracer.photons = plan.options.truth_photons;
    tracer.paths_per_point = plan.options.truth_paths_per_point;
    tracer.threads = plan.optimizer_threads;
    StatusOr<ReferenceResult> truth = TraceReference(c.scene, tracer, c.points);
    if (!truth.ok())
      return {{"case", c.name}, {"ok", false}, {"message", truth.status().message()}};
    std::vector<double> engine_lux;
    for (const SurfaceStatistics& s : stats) engine_lux.push_back(s.mean_illuminance_lux);
    StatusOr<ReferenceComparison> comparison = CompareWithReference(*truth, engine_lux);
    if (!comparison.ok())
      return {{"case", c.name}, {"ok", false}, {"message", comparison.status().message()}};

    json row = {
        {"case", c.name},
        {"source", c.source},
        {"ok", true},
        {"leaves", summary.leaves},
        {"columns_balanced", summary.columns_balanced},
        {"solve_s", solve_s},
        {"reference_s", truth->time_s},
        {"photons", truth->photons},
        {"l1_relative", comparison->l1_relative},
        {"signed_relative", comparison->signed_relative},
        {"reference_standard_error_relative", comparison->reference_standard_error_relative}};
    const double emitted = std::max(1e-300, truth->emitted_flux_lm);
    row["engine_absorbed_fraction"] =
        energy.absorbed_front_lm / std::max(1e-300, energy.emitted_lm);
    row["engine_back_fraction"] = energy.BackFraction();
    row["reference_absorbed_fraction"] = truth->absorbed_front_lm / emitted;
    row["reference_back_fraction"] = truth->absorbed_back_lm / emitted;
    row["reference_absorbed_fraction_standard_error"] = truth->absorbed_fraction_standard_error;
    double total_area = 0.0;
    for (const SurfaceReference& s : truth->surfaces) total_area += s.area_m2;
    json surfaces = json::array();
    double worst = 0.0;
    for (size_t s = 0; s < truth->surfaces.size(); ++s) {
      const SurfaceReference& r = truth->surfaces[s];
      const double share = r.area_m2 / total_area;
      if (share < kMinAreaShare || !(r.mean_illuminance_lux > 0.0)) continue;
      const double error = engine_lux[s] / r.mean_illuminance_lux - 1.0;
      worst = std::max(worst, std::abs(error));
      surfaces.push_back({{"name", r.name},
                          {"area_share", share},
                          {"reference_lux", r.mean_illuminance_lux},
                          {"reference_standard_error_lux", r.standard_error_lux},
                          {"engine_lux", engine_lux[s]},
                          {"relative_error", error}});
    }
    std::sort(surfaces.begin(), surfaces.end(), [](const json& a, const json& b) {
      return std::abs(a["relative_error"].get<double>()) >
             std::abs(b["relative_error"].get<double>());
    });
    row["worst_surface_relative"] = worst;
    row["surfaces"] = std::move(surfaces);
    const double energy_difference = std::abs(row["engine_absorbed_fraction"].get<double>() -
                                              row["reference_absorbed_fraction"].get<double>());
    row["energy_difference"] = energy_difference;
    json verdict = {{"l1", comparison->l1_relative <= targets.max_l1_relative},
                    {"surfaces", worst <= targets.max_surface_relative},
                    {"energy", energy_difference <= targets.max_energy_difference}};

    if (!c.points.empty()) {
      CalculationPointOptions point_options;
      point_options.threads = options.threads;
      const auto points_start = std::chrono::steady_clock::now();
      StatusOr<std::vector<GridResult>> grids = EvaluateGrids(*solution, c.grids, point_options);
      if (!grids.ok())
        return {{"case", c.name}, {"ok", false}, {"message", grids.status().message()}};
      std::vector<double> engine_points;
      for (const GridResult& g : *grids)
        engine_points.insert(engine_points.end(), g.illuminance_lux.begin(),
                             g.illuminance_lux.end());
      StatusOr<std::vector<PointIlluminance>> edges = std::vector<PointIlluminance>();
      if (!c.edge_points.empty())
        edges = ComputePointIlluminance(*solution, c.edge_points, point_options);
      if (!edges.ok())
        return {{"case", c.name}, {"ok", false}, {"message", edges.status().message()}};
      const double points_s = SecondsSince(points_start);
      const size_t grid_points = engine_points.size();
      for (const PointIlluminance& p : *edges) engine_points.push_back(p.illuminance_lux());
      StatusOr<PointComparison> points = ComparePointsWithReference(*truth, engine_points);
      if (!points.ok())
        return {{"case", c.name}, {"ok", false}, {"message", points.status().message()}};
      row["points"] = {
          {"compared", points->compared},
          {"rms_relative", points->rms_relative},
          {"max_abs_relative", points->max_abs_relative},
          {"max_point", points->max_point},
          {"reference_standard_error_rms_relative", points->reference_standard_error_rms_relative},
          {"time_s", points_s}};
      // The edge points on their own, each with its error and the reference's.
      json edge_rows = json::array();
      for (size_t i = grid_points; i < engine_points.size(); ++i) {
        const PointReference& r = truth->points[i];
        edge_rows.push_back({{"name", r.name},
                             {"reference_lux", r.illuminance_lux},
                             {"reference_standard_error_lux", r.standard_error_lux},
                             {"engine_lux", engine_points[i]},
                             {"relative_error", engine_points[i] / r.illuminance_lux - 1.0}});
      }
      row["edge_points"] = std::move(edge_rows);
      if (engine_points.size() > grid_points) {
        // The same comparison as the points', on the edge points alone.
        ReferenceResult edge_truth;
        edge_truth.points.assign(truth->points.begin() + grid_points, truth->points.end());
        StatusOr<PointComparison> edge = ComparePointsWithReference(
            edge_truth,
            std::vector<double>(engine_points.begin() + grid_points, engine_points.end()));
        if (!edge.ok())
          return {{"case", c.name}, {"ok", false}, {"message", edge.status().message()}};
        row["edge_points_summary"] = {{"rms_relative", edge->rms_relative},
                                      {"max_abs_relative", edge->max_abs_relative}};
      }
      verdict["points_rms"] = points->rms_relative <= targets.max_point_rms_relative;
      verdict["points_max"] = points->max_abs_relative <= targets.max_point_abs_relative;
    }
    if (c.problem != nullptr) {
      StatusOr<std::vector<ReferenceGoal>> judged = GoalsOnReference(*c.problem, *truth, 0);
      if (!judged.ok())
        return {{"case", c.name}, {"ok", false}, {"message", judged.status().message()}};
      row["goals"] = GoalRows(c.model_goals, check->goals, *judged);
    }
    row["verdict"] = std::move(verdict);
    if (!c.note.empty()) row["note"] = c.note;
    return row;
  }

  std::vector<TruthCase> cases_;
  Scene optimizer_scene_;
  std::vector<std::pair<std::string, Goals>> goals_;
};

}  // namespace

std::unique_ptr<Suite> MakeTruthSuite() { return std::make_unique<TruthSuite>(); }

}  // namespace bench_internal
}  // namespace radiopt
