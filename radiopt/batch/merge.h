// Merging a batch's results (batch/): one summary of every task, a CSV, and
// the non-dominated designs of a sweep.
//
// summary.json:
//   {"batch_dir": "...", "counts": {"done", "failed", "missing"},
//    "tasks": [{"index", "status": "done" | "failed" | "missing", "inputs",
//               "objective", "terms": {name: weighted final value},
//               "goals_met", "worst_goal_violation", "emitted_flux_lm",
//               "time_s", "optimize_time_s", "error"}],
//    "missing": [indices], "failed": [indices],
//    "pareto": [{"criterion", "points": [{"index", "emitted_flux_lm", "value"}]}],
//    "products": [{"selector", "products": [{"file", "tasks", "done",
//                  "goals_met", "best_index", "best_objective", "lowest_index",
//                  "lowest_objective"}],
//                  "best": {"file", "index", "objective"} | null,
//                  "lowest_objective": {"file", "index", "objective"} | null}]}
// A done task's numbers come from its report.json and solution.json;
// objective is the weighted total minimised, terms its weighted parts,
// goals_met whether every constraint held, worst_goal_violation the largest
// relative shortfall of a goal's achieved value against its target (0 when
// all hold, |achieved - target| / target for "equal"), emitted_flux_lm the
// final design's output (solution.json), time_s the task's wall time
// including the process start, optimize_time_s radiopt_optimize's own.
//
// Products (manifest "photometry" axes): per selector, each product file's
// tasks, how many finished and met every goal, and its best task (lowest
// objective among those that met their goals); "best" is the product whose
// best task is lowest (null when no task with that selector met its goals);
// "lowest_objective" the same over every finished task, goals met or not
// (what a designer looks at when no product meets the goals).
// Objectives compare across products because every task of a batch
// minimises the same terms (with the products' own watts in the energy term).
//
// Pareto fronts: energy (emitted_flux_lm, lower is better) against each
// impression or pattern term the tasks minimise (the term's unweighted
// value: weighted final / its weight, over the done tasks whose goals gave
// it a positive weight) and against worst_goal_violation. A design is on a
// front when no other design is at least as good on both and better on one.
//
// Thread safety: free functions; no shared state.
#ifndef RADIOPT_BATCH_MERGE_H_
#define RADIOPT_BATCH_MERGE_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/batch/manifest.h"

namespace radiopt {

struct ParetoPoint {
  int index = -1;
  double x = 0.0, y = 0.0;  // Both minimised.
};

// The non-dominated points, sorted by x (ties by y). Non-finite points are
// never on the front.
std::vector<ParetoPoint> ParetoFront(const std::vector<ParetoPoint>& points);

// The summary above for the tasks of DIR/tasks.jsonl.
StatusOr<nlohmann::ordered_json> MergeBatch(const std::string& batch_dir,
                                            const std::vector<BatchTask>& tasks);

// One CSV row per task: index, status, scene, goals, room, one column per
// photometry selector (the product's file name), one column per setting key, objective, goals_met,
// worst_goal_violation, emitted_flux_lm, time_s, then one column per term name seen in any task.
std::string SummaryCsv(const nlohmann::ordered_json& summary);

// A gnuplot script drawing every front of `summary` (all designs as grey
// points, the front joined in colour, points labelled with their index)
// from the data file `data_path` (written by ParetoData) into `png_path`.
// Empty when there is no front.
std::string ParetoGnuplotScript(const nlohmann::ordered_json& summary, const std::string& data_path,
                                const std::string& png_path);
// The data file: per criterion two blocks of "index flux value", every
// design then the front sorted by flux, separated by two blank lines
// (gnuplot's `index` 2f and 2f + 1).
std::string ParetoData(const nlohmann::ordered_json& summary);

}  // namespace radiopt

#endif  // RADIOPT_BATCH_MERGE_H_
