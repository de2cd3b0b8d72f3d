// OptimizeInRounds on the default conference room: the callbacks' order,
// the stopping rule (NeedsRefinementRound, max_rounds, cancel) and the
// combined report.
#include "radiopt/output/optimization_rounds.h"

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <vector>

#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

const std::string kRoundsScene =
    std::string(RADIOPT_TESTDATA_DIR) + "/default/conference_room.gltf";

constexpr char kRoundsGoals[] = R"({
  "variables": [
    {"surface": "CeilingLight1", "emission": {"min": 0, "max": 20000}},
    {"surface": "CeilingLight2", "emission": {"min": 0, "max": 20000}}
  ],
  "objective": {"energy": 1e-4},
  "constraints": [{"surfaces": ["DeskTop"], "min": 300, "weight": 10, "label": "desk"}],
  "solver": {"max_iterations": 4}
})";

// As much light as the desk's upper bound allows: the design ends on the
// goal's boundary, where the model's and the fresh solve's refinement
// errors decide "met".
constexpr char kBoundedGoals[] = R"({
  "variables": [
    {"surface": "CeilingLight1", "emission": {"min": 0, "max": 200000}},
    {"surface": "CeilingLight2", "emission": {"min": 0, "max": 200000}}
  ],
  "objective": {"energy": -1e-6},
  "constraints": [{"surfaces": ["DeskTop"], "max": 800, "weight": 10, "label": "desk"}],
  "solver": {"max_iterations": 30}
})";

struct Fixture {
  Scene scene;
  Goals goals;
  DesignProblemOptions options;
};

void Load(Fixture* f, const std::string& goals_text = kRoundsGoals) {
  StatusOr<Scene> scene = ReadGltfScene(kRoundsScene);
  ASSERT_TRUE(scene.ok()) << scene.status();
  f->scene = *scene;
  StatusOr<Goals> goals = ParseGoals(goals_text, "test goals", f->scene);
  ASSERT_TRUE(goals.ok()) << goals.status();
  f->goals = *goals;
}

std::unique_ptr<DesignProblem> Build(const Fixture& f) {
  StatusOr<std::unique_ptr<DesignProblem>> built = BuildDesignProblem(f.scene, f.goals, f.options);
  EXPECT_TRUE(built.ok()) << built.status();
  return built.ok() ? std::move(built).value() : nullptr;
}

TEST(OptimizationRounds, MaxRoundsOutsideOneToTenIsRefusedNamingIt) {
  for (int bad : {0, 11}) {
    RoundsOptions rounds;
    rounds.max_rounds = bad;
    const Status status = rounds.Validate();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(status.message().find("RoundsOptions.max_rounds"), std::string::npos) << status;
  }
  Fixture f;
  ASSERT_NO_FATAL_FAILURE(Load(&f));
  RoundsOptions rounds;
  rounds.max_rounds = 0;
  const StatusOr<OptimizationRounds> done =
      OptimizeInRounds(Build(f), f.goals, f.options, f.goals.optimizer, rounds);
  EXPECT_EQ(done.status().code(), StatusCode::kInvalidArgument);
}

TEST(OptimizationRounds, OneRoundCallsEachHookOnceInOrderAndReportsItsFreshSolve) {
  Fixture f;
  ASSERT_NO_FATAL_FAILURE(Load(&f));
  std::unique_ptr<DesignProblem> problem = Build(f);
  ASSERT_TRUE(problem);
  const DesignProblem* first = problem.get();
  std::vector<std::string> calls;
  RoundsOptions rounds;
  rounds.max_rounds = 1;
  rounds.on_round_start = [&](int round, const DesignProblem& p) {
    calls.push_back("start " + std::to_string(round));
    EXPECT_EQ(&p, first);
  };
  rounds.on_optimized = [&](int round, const OptimizerSummary& s) {
    calls.push_back("optimized " + std::to_string(round));
    EXPECT_GE(s.iterations, 1);
  };
  rounds.on_round_end = [&](int round, const OptimizerSummary&, const FinalDesignCheck& fresh) {
    calls.push_back("end " + std::to_string(round));
    EXPECT_EQ(fresh.goals.size(), 1u);
  };
  StatusOr<OptimizationRounds> done =
      OptimizeInRounds(std::move(problem), f.goals, f.options, f.goals.optimizer, rounds);
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_EQ(calls, (std::vector<std::string>{"start 1", "optimized 1", "end 1"}));
  ASSERT_EQ(done->problems.size(), 1u);
  EXPECT_EQ(done->problems[0].get(), first);
  EXPECT_EQ(done->report.rounds, 1);
  EXPECT_EQ(done->report.iterations, done->summary.iterations);
  ASSERT_EQ(done->report.constraints.size(), 1u);
  EXPECT_DOUBLE_EQ(done->report.constraints[0].achieved, done->fresh->goals[0].final_value);
}

// Another round follows exactly when the round's model and fresh solve
// disagree as NeedsRefinementRound says, up to max_rounds; each later round
// optimises a new problem built from the previous final design.
TEST(OptimizationRounds, ARoundFollowsExactlyWhenTheModelAndTheFreshSolveDisagree) {
  Fixture f;
  ASSERT_NO_FATAL_FAILURE(Load(&f, kBoundedGoals));
  f.options.radiosity.refinement.bf_threshold_relative = 1e-3;
  std::vector<bool> needs;
  std::vector<const DesignProblem*> started;
  RoundsOptions rounds;
  rounds.max_rounds = 3;
  rounds.on_round_start = [&](int, const DesignProblem& p) { started.push_back(&p); };
  rounds.on_round_end = [&](int, const OptimizerSummary& s, const FinalDesignCheck& fresh) {
    needs.push_back(NeedsRefinementRound(s.goals, fresh.goals));
  };
  StatusOr<OptimizationRounds> done =
      OptimizeInRounds(Build(f), f.goals, f.options, f.goals.optimizer, rounds);
  ASSERT_TRUE(done.ok()) << done.status();
  const int ran = static_cast<int>(needs.size());
  ASSERT_GE(ran, 1);
  for (int r = 0; r + 1 < ran; ++r) EXPECT_TRUE(needs[r]) << "round " << r + 1;
  if (ran < rounds.max_rounds) EXPECT_FALSE(needs.back());
  EXPECT_EQ(done->report.rounds, ran);
  ASSERT_EQ(done->problems.size(), static_cast<size_t>(ran));
  for (int r = 0; r < ran; ++r) EXPECT_EQ(started[r], done->problems[r].get());
}

TEST(OptimizationRounds, ACancelledRunStopsAfterItsRoundsFreshSolve) {
  Fixture f;
  ASSERT_NO_FATAL_FAILURE(Load(&f));
  std::atomic<bool> cancel{true};
  OptimizerOptions optimizer = f.goals.optimizer;
  optimizer.cancel = &cancel;
  int ends = 0;
  RoundsOptions rounds;
  rounds.max_rounds = 10;
  rounds.on_round_end = [&](int, const OptimizerSummary&, const FinalDesignCheck&) { ++ends; };
  StatusOr<OptimizationRounds> done =
      OptimizeInRounds(Build(f), f.goals, f.options, optimizer, rounds);
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_EQ(ends, 1);
  EXPECT_EQ(done->report.rounds, 1);
  EXPECT_EQ(done->summary.outcome, OptimizerOutcome::kCancelled);
}

}  // namespace
}  // namespace radiopt
