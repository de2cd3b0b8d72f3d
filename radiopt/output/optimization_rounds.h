// Optimisation in rounds (output/): what radiopt_optimize --rounds and the
// studio run.
//
// Optimize, then CheckFinalDesign; when a goal holds in the optimiser's
// model but not on the fresh solve (NeedsRefinementRound), the problem is
// built again from the final design, on a hierarchy refined for it, and
// optimised once more, at most `max_rounds` times in all. A cancelled run
// stops after its round's fresh solve. The report combines the rounds
// (CombineRoundReports).
//
//   RoundsOptions rounds;
//   rounds.max_rounds = 2;
//   StatusOr<OptimizationRounds> done =
//       OptimizeInRounds(std::move(problem), goals, options, optimizer, rounds);
//
// Thread safety: runs on the calling thread; the callbacks are called there.
#ifndef RADIOPT_OUTPUT_OPTIMIZATION_ROUNDS_H_
#define RADIOPT_OUTPUT_OPTIMIZATION_ROUNDS_H_

#include <functional>
#include <memory>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/report_json.h"

namespace radiopt {

struct RoundsOptions {
  // Optimisations at most, in 1..10.
  int max_rounds = 2;
  // Before each round's optimisation (round 1, 2, ...): where an iteration
  // callback learns which problem the iterations belong to.
  std::function<void(int round, const DesignProblem& problem)> on_round_start;
  // After each round's optimisation, before its fresh solve.
  std::function<void(int round, const OptimizerSummary& summary)> on_optimized;
  // After each round's fresh solve, with that round's summary.
  std::function<void(int round, const OptimizerSummary& summary, const FinalDesignCheck& fresh)>
      on_round_end;

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

struct OptimizationRounds {
  // Each round's problem; problems[0] is the first (the initial design's).
  std::vector<std::unique_ptr<DesignProblem>> problems;
  OptimizerSummary summary;                       // The last round's.
  std::shared_ptr<const FinalDesignCheck> fresh;  // The last round's final design, solved afresh.
  OptimizationReport report;                      // All rounds (CombineRoundReports).
};

// Errors are Optimize's, CheckFinalDesign's and BuildDesignProblem's
// ("round 2: ..." from the second round on).
StatusOr<OptimizationRounds> OptimizeInRounds(std::unique_ptr<DesignProblem> first,
                                              const Goals& goals,
                                              const DesignProblemOptions& options,
                                              const OptimizerOptions& optimizer,
                                              const RoundsOptions& rounds);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_OPTIMIZATION_ROUNDS_H_
