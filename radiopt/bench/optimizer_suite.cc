// The optimizer suite: for each goals file on the default scene,
// BuildDesignProblem + Optimize in a child, with the objective, each term and
// the worst goal violation per iteration, set-up and optimisation time, solve
// counters and the speed target's verdict (targets.h, bench/targets.json).

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/bench/internal/bench_util.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace bench_internal {
namespace {

using nlohmann::json;

json CountersJson(const radiopt::LightingCounters& c) {
  return {{"evaluations", c.evaluations},
          {"cost_only_evaluations", c.cost_only_evaluations},
          {"radiosity_solves", c.radiosity_solves},
          {"influence_solves", c.influence_solves},
          {"radiosity_iterations", c.radiosity_iterations},
          {"influence_iterations", c.influence_iterations},
          {"setup_radiosity_solves", c.setup_radiosity_solves},
          {"setup_influence_solves", c.setup_influence_solves}};
}

// One set-up and optimisation of `goals` on `scene`, in the child. Times:
// setup_s = BuildDesignProblem (initial radiosity solve, light samples,
// influence vectors at x0); optimizer_s = Optimize's wall time less the
// time this harness spends in its iteration callback (the worst-violation
// evaluation), so it is what radiopt_optimize's optimisation phase costs.
json OptimizeOnce(const Scene& scene, const Goals& goals, int threads, int max_iterations) {
  json result;
  radiopt::DesignProblemOptions options;
  options.radiosity.threads = threads;
  const auto setup_start = std::chrono::steady_clock::now();
  radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> built =
      radiopt::BuildDesignProblem(scene, goals, options);
  const double setup_s = SecondsSince(setup_start);
  if (!built.ok()) return {{"ok", false}, {"message", built.status().message()}};
  radiopt::DesignProblem& problem = **built;
  const radiopt::DesignSpace& space = problem.model->space();
  const radiopt::LightingCounters setup_counters = problem.model->counters();
  const Eigen::VectorXd x0 = space.InitialPoint();

  radiopt::OptimizerOptions optimizer = goals.optimizer;
  if (max_iterations >= 0) optimizer.max_iterations = max_iterations;
  json curve = json::array();
  double callback_s = 0.0;
  int64_t callback_evaluations = 0;
  optimizer.callback = [&](const radiopt::IterationReport& it) {
    const auto callback_start = std::chrono::steady_clock::now();
    const int64_t before = problem.model->counters().evaluations;
    const double worst = ValueOrNan(problem.WorstViolation(it.x));
    json terms = json::object();
    for (size_t t = 0; t < it.term_names.size() && t < it.term_values.size(); ++t)
      terms[it.term_names[t]] = it.term_values[t];
    // it.time_s (Ceres' cumulative time) includes the earlier callbacks.
    curve.push_back({{"iteration", it.iteration},
                     {"time_s", it.time_s - callback_s},
                     {"objective", it.objective},
                     {"terms", terms},
                     {"worst_violation", worst},
                     {"gradient_max_norm", it.gradient_max_norm},
                     {"step_norm", it.step_norm},
                     {"evaluations", before - setup_counters.evaluations - callback_evaluations}});
    callback_evaluations += problem.model->counters().evaluations - before;
    callback_s += SecondsSince(callback_start);
    return true;
  };
  radiopt::OptimizerSummary summary;
  const double optimize_cpu_start = ProcessCpuSeconds();
  const auto optimize_start = std::chrono::steady_clock::now();
  radiopt::StatusOr<Eigen::VectorXd> best =
      radiopt::Optimize(*problem.objective, space, x0, optimizer, &summary);
  const double optimize_wall_s = SecondsSince(optimize_start);
  const double optimize_cpu_s = ProcessCpuSeconds() - optimize_cpu_start;
  if (!best.ok()) return {{"ok", false}, {"message", best.status().message()}};
  const radiopt::LightingCounters counters = problem.model->counters();

  json kinds = json::object();
  for (const radiopt::VariableSpec& v : space.variables()) {
    const std::string kind = radiopt::ToString(v.kind);
    kinds[kind] = kinds.value(kind, 0) + 1;
  }
  // The design goals before and after (cost-only evaluations after every
  // counter above was read).
  json constraints = json::array();
  {
    radiopt::StatusOr<radiopt::TermInput> initial = problem.InputAt(x0.data());
    std::vector<double> initial_achieved;
    for (const auto& c : problem.constraints)
      initial_achieved.push_back(initial.ok() ? c->Achieved(*initial) : std::nan(""));
    radiopt::StatusOr<radiopt::TermInput> final_input = problem.InputAt(best->data());
    for (size_t c = 0; c < problem.constraints.size(); ++c) {
      constraints.push_back(
          {{"label", problem.goals.constraints[c].label},
           {"initial", initial_achieved[c]},
           {"achieved",
            final_input.ok() ? problem.constraints[c]->Achieved(*final_input) : std::nan("")},
           {"violation",
            final_input.ok() ? problem.constraints[c]->Violation(*final_input) : std::nan("")}});
    }
  }
  const double final_violation = ValueOrNan(problem.WorstViolation(best->data()));

  const double optimizer_s = optimize_wall_s - callback_s;
  const int iterations = std::max(summary.iterations, 0);
  result["ok"] = true;
  result["variables"] = space.variables().size();
  result["design_entries"] = space.size();
  result["variable_kinds"] = kinds;
  result["linear"] = space.IsLinear();
  result["leaves"] = problem.model->leaf_count();
  result["links"] = problem.initial_solve.links;
  result["threads"] = options.radiosity.threads;
  result["max_iterations"] = optimizer.max_iterations;
  result["setup_s"] = setup_s;
  result["setup_radiosity_s"] = problem.initial_solve.total_time_s;
  result["setup_model_s"] = setup_s - problem.initial_solve.total_time_s;
  result["optimizer_s"] = optimizer_s;
  result["optimizer_ceres_s"] = summary.time_s - callback_s;
  result["callback_s"] = callback_s;
  result["total_s"] = setup_s + optimizer_s;
  result["iterations"] = summary.iterations;
  result["time_per_iteration_s"] = optimizer_s / std::max(1, iterations);
  // CPU time of all threads (the harness's callbacks included): on a shared
  // machine the wall time above inflates with the load, this does not.
  result["optimizer_cpu_s"] = optimize_cpu_s;
  result["cpu_per_iteration_s"] = optimize_cpu_s / std::max(1, iterations);
  result["outcome"] = radiopt::ToString(summary.outcome);
  result["termination"] = summary.termination;
  result["converged"] = summary.outcome == radiopt::OptimizerOutcome::kConverged;
  result["initial_objective"] = summary.initial_objective;
  result["final_objective"] = summary.final_objective;
  result["final_worst_violation"] = final_violation;
  result["constraints"] = constraints;
  result["cost_evaluations"] = summary.cost_evaluations;
  result["gradient_evaluations"] = summary.gradient_evaluations;
  // Counters of the optimisation phase alone: the model's totals less the
  // set-up's and less the harness's own worst-violation evaluations.
  radiopt::LightingCounters phase = counters;
  phase.evaluations -= setup_counters.evaluations + callback_evaluations;
  result["model_counters_total"] = CountersJson(counters);
  result["model_evaluations_optimizer"] = phase.evaluations;
  result["harness_evaluations"] = callback_evaluations;
  result["radiosity_solves_optimizer"] =
      counters.radiosity_solves - counters.setup_radiosity_solves;
  result["influence_solves_optimizer"] =
      counters.influence_solves - counters.setup_influence_solves;
  result["curve"] = curve;
  return result;
}

// OUT/optimizer_<goals>.csv: the curve, one row per iteration, one column per term.
// One iteration of a run's curve, as the child reported it.
struct CurvePoint {
  int iteration = 0;
  double time_s = 0.0, objective = 0.0, worst_violation = 0.0;
  double gradient_max_norm = 0.0, step_norm = 0.0;
  int64_t evaluations = 0;
  std::map<std::string, double> terms;  // Weighted, by term name.
};

std::vector<CurvePoint> CurveFromJson(const json& curve) {
  std::vector<CurvePoint> points;
  for (const json& p : curve) {
    CurvePoint point;
    point.iteration = p["iteration"].get<int>();
    point.time_s = Number(p, "time_s");
    point.objective = Number(p, "objective");
    point.worst_violation = Number(p, "worst_violation");
    point.gradient_max_norm = Number(p, "gradient_max_norm");
    point.step_norm = Number(p, "step_norm");
    point.evaluations = p["evaluations"].get<int64_t>();
    for (auto it = p["terms"].begin(); it != p["terms"].end(); ++it)
      point.terms[it.key()] = Number(p["terms"], it.key().c_str());
    points.push_back(std::move(point));
  }
  return points;
}

// OUT/optimizer_<goals>.csv: the curve, one row per iteration, one column per term.
Status WriteCurveCsv(const std::string& path, const std::vector<CurvePoint>& curve) {
  std::vector<std::string> term_names;
  for (const CurvePoint& point : curve)
    for (const auto& [name, value] : point.terms)
      if (std::find(term_names.begin(), term_names.end(), name) == term_names.end())
        term_names.push_back(name);
  std::ostringstream csv;
  csv << "iteration,time_s,objective,worst_violation,gradient_max_norm,step_norm,evaluations";
  for (const std::string& t : term_names) csv << ",term_" << t;
  csv << "\n" << std::setprecision(10);
  for (const CurvePoint& point : curve) {
    csv << point.iteration << "," << point.time_s << "," << point.objective << ","
        << point.worst_violation << "," << point.gradient_max_norm << "," << point.step_norm << ","
        << point.evaluations;
    for (const std::string& t : term_names) {
      const auto it = point.terms.find(t);
      csv << "," << (it != point.terms.end() ? FormatNumber(it->second, 10) : "");
    }
    csv << "\n";
  }
  return WriteFileAtomically(path, csv.str());
}

json TargetJson(const BenchTargets& targets, const json& run) {
  OptimizerTimes times;
  times.linear = run["linear"].get<bool>();
  times.variables = run["variables"].get<int>();
  times.converged = run["converged"].get<bool>();
  times.optimizer_s = run["optimizer_s"].get<double>();
  times.total_s = run["total_s"].get<double>();
  times.time_per_iteration_s = run["time_per_iteration_s"].get<double>();
  const TargetVerdict verdict = JudgeOptimizerRun(targets, times);
  json target = {{"name", verdict.name}};
  if (!verdict.applies) return target;
  target["limit_s"] = verdict.limit_s;
  target["converged"] = times.converged;
  target["optimizer_s"] = times.optimizer_s;
  target["setup_plus_optimizer_s"] = times.total_s;
  target["holds_optimizer_phase"] = verdict.holds_optimizer_phase;
  target["holds_including_setup"] = verdict.holds_including_setup;
  if (verdict.iteration_limit_s > 0.0) {
    target["iteration_limit_s"] = verdict.iteration_limit_s;
    target["time_per_iteration_s"] = times.time_per_iteration_s;
    target["holds_per_iteration"] = verdict.holds_per_iteration;
  }
  return target;
}

class OptimizerSuite : public Suite {
 public:
  std::string name() const override { return "optimizer"; }
  Status Load(const BenchContext& context) override {
    const BenchPlan& plan = *context.plan;
    RADIOPT_ASSIGN_OR_RETURN(Scene scene, ReadSceneFlag(plan.options.optimizer_scene));
    scene_ = std::move(scene);
    for (const std::string& path : plan.optimizer_goals) {
      StatusOr<Goals> goals = ReadGoalsFile(path, *scene_);
      if (!goals.ok()) return goals.status();
      goals_.push_back({path, std::move(goals).value()});
    }
    return OkStatus();
  }
  Status Run(const BenchContext& context, json* doc) override;

 private:
  // The curves of the runs that succeeded, by goals name.
  void PlotObjective(
      const BenchContext& context,
      const std::vector<std::pair<std::string, std::vector<CurvePoint>>>& curves) const;

  std::optional<Scene> scene_;
  std::vector<std::pair<std::string, Goals>> goals_;
};

// Objective against time and against iteration, log y. Objectives may be
// negative (impressions), so each run plots its relative gap
// (f_k − f_final) / (f_0 − f_final), 1 at the start; the final point (gap 0)
// is left off.
void OptimizerSuite::PlotObjective(
    const BenchContext& context,
    const std::vector<std::pair<std::string, std::vector<CurvePoint>>>& curves) const {
  const std::string& out = context.plan->options.out;
  std::string files, names;
  for (const auto& [name, curve] : curves) {
    if (curve.empty()) continue;
    const double f0 = curve.front().objective;
    const double f_final = curve.back().objective;
    if (!(f0 > f_final)) continue;
    std::ostringstream data;
    for (const CurvePoint& point : curve) {
      const double gap = (point.objective - f_final) / (f0 - f_final);
      if (gap > 0) data << point.iteration << " " << point.time_s << " " << gap << "\n";
    }
    const std::string dat = out + "/optimizer_" + name + ".dat";
    if (!WriteFileAtomically(dat, data.str()).ok()) {
      std::cerr << "radiopt_bench: could not write " << dat << "\n";
      return;
    }
    files += (files.empty() ? "" : " ") + dat;
    names += (names.empty() ? "" : " ") + name;
  }
  if (files.empty()) return;
  for (const char* axis : {"time", "iteration"}) {
    std::ostringstream variables;
    variables << "files = " << GnuplotString(files) << "\n"
              << "names = " << GnuplotString(names) << "\n"
              << "axis = " << GnuplotString(axis) << "\n"
              << "png = " << GnuplotString(out + "/optimizer_objective_" + axis + ".png") << "\n"
              << "threads = " << context.plan->optimizer_threads << "\n";
    Plot(context, std::string("optimizer_objective_") + axis, "optimizer_objective.gp",
         variables.str());
  }
}

Status OptimizerSuite::Run(const BenchContext& context, json* doc) {
  const BenchPlan& plan = *context.plan;
  const BenchOptions& o = plan.options;
  std::ostream& log = *context.log;
  log << "\noptimizer suite: " << o.optimizer_scene << ", " << plan.optimizer_threads
      << " thread(s)\n"
      << std::left << std::setw(16) << "goals" << std::right << std::setw(5) << "vars"
      << std::setw(8) << "entries" << std::setw(7) << "iters" << std::setw(9) << "setup"
      << std::setw(9) << "optim" << std::setw(9) << "per it" << std::setw(7) << "evals"
      << std::setw(7) << "B solv" << std::setw(8) << "infl" << std::setw(13) << "objective"
      << std::setw(10) << "violation"
      << "  outcome / target\n";
  json optimizer_runs = json::array();
  std::vector<std::pair<std::string, std::vector<CurvePoint>>> curves;
  for (const auto& [path, goals] : goals_) {
    const double load = LoadAverage1();
    const std::string name = Stem(path);
    json best;
    for (int r = 0; r < o.optimizer_repeat; ++r) {
      const ChildResult child = RunInChild(
          [&, &goals = goals] {
            return OptimizeOnce(*scene_, goals, plan.optimizer_threads, o.optimizer_max_iterations)
                .dump();
          },
          o.max_run_seconds);
      json run = ChildOutputJson(child);
      if (best.is_null() || !run["ok"].get<bool>() ||
          (best["ok"].get<bool>() && run["total_s"].get<double>() < best["total_s"].get<double>()))
        best = run;
      if (!run["ok"].get<bool>()) break;
    }
    best["goals"] = name;
    best["goals_file"] = path;
    best["load_1min"] = load;
    best["repeat"] = o.optimizer_repeat;
    if (!best["ok"].get<bool>()) {
      log << std::left << std::setw(16) << name
          << "FAILED: " << best.value("message", std::string()) << "\n";
      optimizer_runs.push_back(best);
      continue;
    }
    best["target"] = TargetJson(context.targets, best);
    const json& t = best["target"];
    std::string verdict = t["name"].get<std::string>();
    if (t.contains("limit_s")) {
      verdict += std::string(": ") + (t["holds_optimizer_phase"].get<bool>() ? "holds" : "FAILS") +
                 " (optimiser), " + (t["holds_including_setup"].get<bool>() ? "holds" : "FAILS") +
                 " (with set-up)";
      if (t.contains("iteration_limit_s"))
        verdict += std::string("; ") + (t["holds_per_iteration"].get<bool>() ? "holds" : "FAILS") +
                   " per iteration (< " + FormatFixed(t["iteration_limit_s"].get<double>(), 3) +
                   ")";
    }
    log << std::left << std::setw(16) << name << std::right << std::setw(5)
        << best["variables"].get<int>() << std::setw(8) << best["design_entries"].get<int>()
        << std::setw(7) << best["iterations"].get<int>() << std::setw(9)
        << FormatFixed(best["setup_s"].get<double>(), 3) << std::setw(9)
        << FormatFixed(best["optimizer_s"].get<double>(), 3) << std::setw(9)
        << FormatFixed(best["time_per_iteration_s"].get<double>(), 3) << std::setw(7)
        << best["model_evaluations_optimizer"].get<int64_t>() << std::setw(7)
        << best["radiosity_solves_optimizer"].get<int64_t>() << std::setw(8)
        << best["influence_solves_optimizer"].get<int64_t>() << std::setw(13)
        << FormatNumber(best["final_objective"].get<double>(), 6) << std::setw(10)
        << FormatNumber(Number(best, "final_worst_violation"), 2) << "  "
        << best["outcome"].get<std::string>() << "; " << verdict << "\n";
    curves.push_back({name, CurveFromJson(best["curve"])});
    RADIOPT_RETURN_IF_ERROR(
        WriteCurveCsv(o.out + "/optimizer_" + name + ".csv", curves.back().second));
    optimizer_runs.push_back(best);
  }
  PlotObjective(context, curves);
  (*doc)["optimizer"] = {
      {"definitions",
       {{"setup_s",
         "BuildDesignProblem: initial radiosity solve (setup_radiosity_s) + light "
         "samples and influence vectors at x0 (setup_model_s)"},
        {"optimizer_s",
         "Optimize wall time less the harness's iteration callback "
         "(callback_s, the worst-violation evaluation); set-up excluded"},
        {"total_s", "setup_s + optimizer_s"},
        {"curve.time_s", "Ceres' cumulative time at the iteration less earlier callbacks"},
        {"target",
         "speed target: converged (Ceres) and the time below the limit, judged on "
         "optimizer_s (holds_optimizer_phase) and on total_s "
         "(holds_including_setup)"}}},
      {"runs", optimizer_runs}};
  return OkStatus();
}

}  // namespace

std::unique_ptr<Suite> MakeOptimizerSuite() { return std::make_unique<OptimizerSuite>(); }

}  // namespace bench_internal
}  // namespace radiopt
