// report.json: what radiopt_optimize found (output/).
//
// One file per optimisation, for people (what changed, which goals hold)
// and for scripts (the benchmark harness compares counters). Schema, keys in
// this order:
//
//   {"variables": [{"target": "Spot1", "kind": "flux",
//                   "initial": 1000, "final": 640},
//                  {"target": "Spot1", "kind": "direction",
//                   "initial": [0, -1, 0], "final": [0.1, -0.99, 0]}],
//    "objective": {"initial": 3.2, "final": 1.1,
//                  "terms": {"energy": {"initial": 1.44, "final": 0.9}, ...}},
//    "constraints": [{"surfaces": ["DeskTop"], "quantity": "illuminance",
//                     "aggregate": "mean", "target": {"min": 150},
//                     "initial": 480, "model": 150.4, "achieved": 151.2,
//                     "satisfied": true}],
//    "grid_goals": [{"grid": "Task", "quantity": "uniformity",
//                    "target": {"min": 0.6}, "maintenance_factor": 1,
//                    "initial": 0.41, "model": 0.63, "achieved": 0.62,
//                    "satisfied": true, "mean_lux": 540, "min_lux": 335,
//                    "u0": 0.62}],
//    "power_density_w_per_m2": {"initial": 12.1, "final": 7.4},
//    "iterations": 37, "termination": "Function tolerance reached ...",
//    "time_s": 12.5, "evaluations": 52, "radiosity_solves": 52,
//    "influence_solves": 38, "unconverged_radiosity_solves": 0,
//    "unconverged_influence_solves": 0,
//    "warnings": ["goal grid Table mean: met in the optimiser's model ..."]}
//
// * variables: `kind` is emission (luminous exitance, lm/m²), reflectance
//   (luminous, 1), flux (lm), direction (unit vector [x, y, z]) or exponent
//   (cos^n exponent); `target` names the surface or light.
// * objective: the weighted total Σ W_t f_t and each weighted term, at the
//   initial and the final point, terms in the order given.
// * constraints: `target` holds the goal's "equal", or "min" and/or "max"
//   (lux for illuminance, lm/m² for radiosity); `initial` and `model` are
//   the group's aggregate value in the optimiser's model at the start and
//   the end; `achieved` and `satisfied` (GoalSatisfied, optimize/optimizer.h)
//   come from a fresh solve of the final design on a newly refined
//   hierarchy, the numbers radiopt_solve would give for optimized.gltf.
// * grid_goals: `initial` and `model` are the true value (MF Ē or U0) in
//   the optimiser's model at the start and the end; `achieved`, the
//   statistics and `satisfied` come from the same fresh solve; present
//   only when goals.json has grid goals.
// * power_density_w_per_m2: the installed W/m² at the start and the end,
//   present only with a power_density goal.
// * rounds: present (> 1) when the optimisation was run again on a hierarchy
//   refined for its design (radiopt_optimize --rounds); initial values are
//   the first round's, final values and counters cover all rounds.
// * counters: BFGS iterations, Ceres' termination message, wall time,
//   objective evaluations, radiosity solves and influence-vector solves.
// * warnings (only when there are any): ReportWarnings below.
// Numbers are written with full double precision; a non-finite number
// (a counter that was never filled) is written as null.
//
// Example:
//   Optimize(problem, options, &summary);                       // optimize/
//   StatusOr<FinalDesignCheck> fresh = CheckFinalDesign(problem, summary.final_x, radiosity);
//   StatusOr<OptimizationReport> report = BuildOptimizationReport(problem, summary, *fresh);
//   Status s = WriteReportJson("out/report.json", *report);
//
// Thread safety: plain data and free functions; no shared state.
#ifndef RADIOPT_OUTPUT_REPORT_JSON_H_
#define RADIOPT_OUTPUT_REPORT_JSON_H_

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/optimizer.h"

namespace radiopt {

struct ReportVariable {
  std::string target;  // Surface or light name.
  // "emission", "reflectance", "flux", "direction" or "exponent".
  std::string kind;
  // One number (physical units) for a scalar kind; x, y, z for a direction.
  std::vector<double> initial_value;
  std::vector<double> final_value;
};

struct ReportTerm {
  std::string name;            // "energy", "impression private", "constraint ...".
  double initial_value = 0.0;  // Weighted.
  double final_value = 0.0;
};

struct ReportConstraint {
  std::vector<std::string> surfaces;
  std::string quantity;                   // "illuminance" or "radiosity".
  std::string aggregate;                  // "mean", "each", "min" or "max".
  std::optional<double> equal, min, max;  // The target: lux or lm/m².
  double initial_value = 0.0;             // Model, start.
  double model_value = 0.0;               // Model, end.
  double achieved = 0.0;                  // Fresh solve, end.
  bool satisfied = false;                 // On the fresh solve.
  bool model_satisfied = false;           // In the model at the end (for warnings; not written).
};

struct ReportGridGoal {
  std::string grid;
  std::string quantity;  // "mean", "maintained_mean" or "uniformity".
  std::optional<double> min, max;
  double maintenance_factor = 1.0;
  double initial_value = 0.0;  // Model, start.
  double model_value = 0.0;    // Model, end.
  double achieved = 0.0;       // Fresh solve, end.
  bool satisfied = false;
  bool model_satisfied = false;                    // As for constraints.
  double mean_lux = 0.0, min_lux = 0.0, u0 = 0.0;  // Fresh solve's grid.
};

struct OptimizationReport {
  std::vector<ReportVariable> variables;
  double initial_objective = 0.0;
  double final_objective = 0.0;
  std::vector<ReportTerm> terms;  // Names must be unique.
  std::vector<ReportConstraint> constraints;
  std::vector<ReportGridGoal> grid_goals;
  // W/m² at the start and the end; empty without a power-density goal.
  std::optional<std::pair<double, double>> power_density_w_per_m2;
  int iterations = -1;
  std::string termination;
  double time_s = -1.0;
  int64_t evaluations = -1;
  int64_t radiosity_solves = -1;
  int64_t influence_solves = -1;
  // Solves that stopped above their tolerance (LightingCounters); > 0 comes
  // with a warning from the tool.
  int64_t unconverged_radiosity_solves = -1;
  int64_t unconverged_influence_solves = -1;
  // ReportWarnings, filled by BuildOptimizationReport; written as
  // "warnings" only when there are any.
  std::vector<std::string> warnings;
  // Optimisations run, each on a hierarchy refined for the previous one's
  // design (CombineRoundReports); written as "rounds" only when > 1.
  int rounds = 1;
};

// The report of one optimisation: variables, objective and terms, goals
// and counters from `summary` (Optimize on `problem`), each goal's achieved
// value and `satisfied` from `fresh` (CheckFinalDesign at summary.final_x),
// the power density of both designs, the model's counters (set-up
// included). time_s is the optimisation's; a tool
// may replace it with its own wall time. InvalidArgument if the summary is
// not of this problem (sizes differ).
StatusOr<OptimizationReport> BuildOptimizationReport(const DesignProblem& problem,
                                                     const OptimizerSummary& summary,
                                                     const FinalDesignCheck& fresh);

// One report for optimisations run one after another on the same goals,
// each started from the previous one's design on a hierarchy refined for it
// (`rounds` in order, at least one): the first round's initial values
// (variables, objective, terms, goals, power density), the last round's final
// values, fresh solve, termination and warnings, iterations and counters
// summed, time_s summed, rounds = their number. InvalidArgument when the
// rounds do not describe the same variables, terms and goals.
StatusOr<OptimizationReport> CombineRoundReports(const std::vector<OptimizationReport>& rounds);

// Where the optimiser's model and the fresh solve disagree about a goal: met
// in the model but not on the fresh solve, or values more than
// kModelFreshDisagreement of the fresh value apart (or not finite): one line
// per goal naming it and both values, for report.json, the tool's stderr
// and the studio. The
// model keeps the hierarchy refined for the start, so a final design that
// lights the room very differently is described less well; re-running from
// optimized.gltf refines for it.
inline constexpr double kModelFreshDisagreement = 0.05;
std::vector<std::string> ReportWarnings(const OptimizationReport& report);

// The report as JSON text (2-space indented, keys in schema order).
// InvalidArgument naming the entry for an unknown kind, a value of the wrong
// size (1 for scalars, 3 for directions), an empty target or term name, a
// repeated term name, or a constraint without a target.
StatusOr<std::string> OptimizationReportToJson(const OptimizationReport& report);

// Writes OptimizationReportToJson atomically to `path`.
Status WriteReportJson(const std::string& path, const OptimizationReport& report);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_REPORT_JSON_H_
