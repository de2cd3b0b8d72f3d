// libFuzzer target for ParseGoals (radiopt/optimize/goals.h).
//
// goals.json names surfaces and lights, so the parser runs against a fixed
// small scene built once with SceneBuilder that has every name the seed
// corpus uses (the default conference room's, plus the analytic scenes'
// point light 'Bulb'). Oracles beyond "no crash": a failure is a clean error
// naming the context, and goals the parser accepts go straight into
// DesignSpace::Create and ConstraintTerm::Create as the header promises.
//
//   build/sanitize/tests/fuzz/fuzz_goals -max_total_time=600 \
//       -dict=testdata/fuzz/json.dict build/sanitize/fuzz-corpus/goals testdata/fuzz/goals
#include <cstddef>
#include <cstdint>
#include <string>

#include "radiopt/objective/design_space.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/optimize/goals.h"
#include "tests/fuzz/fuzz_checks.h"
#include "tests/fuzz/goals_fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const radiopt::Scene* const scene = new radiopt::Scene(radiopt_fuzz::GoalsFuzzScene());
  const std::string text(reinterpret_cast<const char*>(data), size);
  radiopt::StatusOr<radiopt::Goals> goals = radiopt::ParseGoals(text, "goals.json", *scene);
  radiopt_fuzz::CheckCleanError(goals.status(), "goals.json");
  if (!goals.ok()) return 0;
  const auto space = radiopt::DesignSpace::Create(*scene, goals->variables);
  if (!space.ok())
    radiopt_fuzz::Fail("accepted goals rejected by DesignSpace: " + space.status().ToString());
  for (const radiopt::ConstraintGoal& c : goals->constraints) {
    const auto term = radiopt::ConstraintTerm::Create(*scene, c.spec);
    if (!term.ok())
      radiopt_fuzz::Fail("accepted " + c.source +
                         " rejected by ConstraintTerm: " + term.status().ToString());
  }
  return 0;
}
