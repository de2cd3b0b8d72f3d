#include "radiopt/output/optimization_rounds.h"

#include <string>
#include <utility>

#include "radiopt/base/option_check.h"

namespace radiopt {

Status RoundsOptions::Validate() const {
  return OptionCheck("RoundsOptions").InRange("max_rounds", max_rounds, 1, 10).ToStatus();
}

StatusOr<OptimizationRounds> OptimizeInRounds(std::unique_ptr<DesignProblem> first,
                                              const Goals& goals,
                                              const DesignProblemOptions& options,
                                              const OptimizerOptions& optimizer,
                                              const RoundsOptions& rounds) {
  RADIOPT_RETURN_IF_ERROR(rounds.Validate());
  if (!first) return InvalidArgumentError("OptimizeInRounds: no design problem");
  OptimizationRounds done;
  done.problems.push_back(std::move(first));
  std::vector<OptimizationReport> reports;
  for (int round = 1;; ++round) {
    const std::string prefix = round > 1 ? "round " + std::to_string(round) + ": " : "";
    auto failed = [&prefix](const Status& status) {
      return Status(status.code(), prefix + status.message());
    };
    const DesignProblem& problem = *done.problems.back();
    if (rounds.on_round_start) rounds.on_round_start(round, problem);
    const Status optimized = Optimize(problem, optimizer, &done.summary);
    if (!optimized.ok()) return failed(optimized);
    if (rounds.on_optimized) rounds.on_optimized(round, done.summary);
    StatusOr<FinalDesignCheck> checked =
        CheckFinalDesign(problem, done.summary.final_x, options.radiosity);
    if (!checked.ok()) return failed(checked.status());
    done.fresh = std::make_shared<const FinalDesignCheck>(std::move(checked).value());
    StatusOr<OptimizationReport> report =
        BuildOptimizationReport(problem, done.summary, *done.fresh);
    if (!report.ok()) return failed(report.status());
    reports.push_back(std::move(report).value());
    if (rounds.on_round_end) rounds.on_round_end(round, done.summary, *done.fresh);
    const bool cancelled = done.summary.outcome == OptimizerOutcome::kCancelled ||
                           (optimizer.cancel != nullptr && optimizer.cancel->load());
    if (round >= rounds.max_rounds || cancelled ||
        !NeedsRefinementRound(done.summary.goals, done.fresh->goals))
      break;
    StatusOr<std::unique_ptr<DesignProblem>> next =
        BuildDesignProblem(done.fresh->design, goals, options);
    if (!next.ok())
      return Status(next.status().code(),
                    "round " + std::to_string(round + 1) + ": " + next.status().message());
    done.problems.push_back(std::move(next).value());
  }
  RADIOPT_ASSIGN_OR_RETURN(done.report, CombineRoundReports(reports));
  return done;
}

}  // namespace radiopt
