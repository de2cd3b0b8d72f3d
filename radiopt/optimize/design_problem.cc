#include "radiopt/optimize/design_problem.h"

#include <algorithm>

namespace radiopt {

StatusOr<TermInput> DesignProblem::InputAt(const double* x) {
  RADIOPT_ASSIGN_OR_RETURN(const LightingState* state, model->Evaluate(x, /*with_gradient=*/false));
  return TermInput{*model, *state, x};
}

StatusOr<double> DesignProblem::WorstViolation(const double* x) {
  RADIOPT_ASSIGN_OR_RETURN(const TermInput input, InputAt(x));
  double worst = 0.0;
  for (const std::shared_ptr<ConstraintTerm>& c : constraints)
    worst = std::max(worst, c->Violation(input));
  for (const std::shared_ptr<GridGoalTerm>& g : grid_goals) worst = std::max(worst, g->Violation(input));
  return worst;
}

StatusOr<std::unique_ptr<DesignProblem>> BuildDesignProblem(const Scene& scene, Goals goals,
                                                            const DesignProblemOptions& options) {
  auto problem = std::make_unique<DesignProblem>();
  RADIOPT_ASSIGN_OR_RETURN(RadiositySolution solution,
                           SolveRadiosity(scene, options.radiosity, &problem->initial_solve));
  RADIOPT_ASSIGN_OR_RETURN(DesignSpace space, DesignSpace::Create(scene, goals.variables));
  LightingModelOptions model_options = options.model;
  model_options.threads = options.radiosity.threads;
  std::vector<CalculationPoint> receivers;
  for (const Grid& grid : goals.grids) {
    problem->grid_first_receiver.push_back(static_cast<int>(receivers.size()));
    receivers.insert(receivers.end(), grid.points.begin(), grid.points.end());
  }
  RADIOPT_ASSIGN_OR_RETURN(problem->model, LightingModel::Create(std::move(solution), std::move(space),
                                                                 model_options, receivers));

  std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
  for (const auto& [surface, surface_class] : goals.classes) classes[surface] = surface_class;
  PatternTermOptions pattern;
  pattern.brightness.adaptation_varies = goals.adaptation_varies;
  if (!goals.adaptation_varies) {
    // Keep the eye adapted to the initial design.
    const Eigen::VectorXd x0 = problem->model->space().InitialPoint();
    RADIOPT_ASSIGN_OR_RETURN(const LightingState* state, problem->model->Evaluate(x0.data(), false));
    RADIOPT_ASSIGN_OR_RETURN(AdaptationState adaptation,
                             ComputeAdaptation(state->radiosity_lm_per_m2, problem->model->leaf_area_m2(),
                                               pattern.brightness));
    pattern.frozen_adaptation = adaptation;
  }

  std::vector<SumFunction::WeightedTerm> terms;
  auto add = [&](std::shared_ptr<const ObjectiveTerm> term, double weight) {
    if (weight != 0.0) terms.push_back({std::move(term), weight});
  };
  add(std::make_shared<EnergyTerm>(), goals.ObjectiveWeight("energy"));
  add(std::make_shared<BrightnessTerm>(pattern), goals.ObjectiveWeight("brightness"));
  add(std::make_shared<NonUniformTerm>(classes, pattern), goals.ObjectiveWeight("non_uniform"));
  add(std::make_shared<PeripheralTerm>(classes, pattern), goals.ObjectiveWeight("peripheral"));
  for (const char* impression : {"clear", "pleasant", "private"}) {
    ImpressionCoefficients coefficients = DefaultImpression(impression);
    const auto it = goals.impressions.find(impression);
    if (it != goals.impressions.end()) coefficients = it->second.Apply(coefficients);
    add(std::make_shared<ImpressionTerm>(impression, coefficients, classes, pattern),
        goals.ObjectiveWeight(impression));
  }
  for (const ConstraintGoal& goal : goals.constraints) {
    StatusOr<std::shared_ptr<ConstraintTerm>> term = ConstraintTerm::Create(scene, goal.spec);
    if (!term.ok()) return InvalidArgumentError(goal.source + ": " + term.status().message());
    problem->constraints.push_back(*term);
    // The goal's weight is inside the term.
    add(*term, 1.0);
  }
  for (GridGoal& goal : goals.grid_goals) {
    goal.spec.first_receiver = problem->grid_first_receiver[goal.grid];
    StatusOr<std::shared_ptr<GridGoalTerm>> term = GridGoalTerm::Create(goal.spec);
    if (!term.ok()) return InvalidArgumentError(goal.source + ": " + term.status().message());
    problem->grid_goals.push_back(*term);
    add(*term, 1.0);
  }
  if (goals.power_density) {
    StatusOr<std::shared_ptr<PowerDensityTerm>> term =
        PowerDensityTerm::Create(scene, goals.power_density->area_m2);
    if (!term.ok()) return InvalidArgumentError("power_density: " + term.status().message());
    problem->power_density = *term;
    add(*term, goals.power_density->weight);
  }
  if (problem->model->space().size() > 0) add(std::make_shared<BarrierTerm>(), goals.barrier_weight);
  problem->goals = std::move(goals);
  problem->objective = std::make_unique<SumFunction>(problem->model.get(), std::move(terms));
  return problem;
}

}  // namespace radiopt
