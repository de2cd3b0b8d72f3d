#include "radiopt/optimize/design_problem.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace radiopt {
namespace {

// A goal's value and violation at one design (initial_value is filled by
// the caller that has both ends).
GoalOutcome MakeGoalOutcome(const std::string& label, bool grid, size_t index, double value,
                            double violation) {
  GoalOutcome o;
  o.label = label;
  o.grid = grid;
  o.index = static_cast<int>(index);
  o.final_value = value;
  o.final_violation = violation;
  o.satisfied = GoalSatisfied(violation);
  return o;
}

// goals.json's label; the term's name for a problem assembled by hand
// (tests) without its Goals.
std::string ConstraintLabel(const DesignProblem& p, size_t c) {
  return c < p.goals.constraints.size() ? p.goals.constraints[c].label : p.constraints[c]->name();
}
std::string GridGoalLabel(const DesignProblem& p, size_t g) {
  return g < p.goals.grid_goals.size() ? p.goals.grid_goals[g].label : p.grid_goals[g]->name();
}

}  // namespace

StatusOr<TermInput> DesignProblem::InputAt(const double* x) const {
  RADIOPT_ASSIGN_OR_RETURN(const LightingState* state, model->Evaluate(x, /*with_gradient=*/false));
  return TermInput{*model, *state, x};
}

StatusOr<std::vector<GoalOutcome>> DesignProblem::GoalsAt(const double* x) const {
  RADIOPT_ASSIGN_OR_RETURN(const TermInput input, InputAt(x));
  std::vector<GoalOutcome> outcomes;
  auto add = [&](const std::string& label, bool grid, size_t index, double value,
                 double violation) {
    outcomes.push_back(MakeGoalOutcome(label, grid, index, value, violation));
  };
  for (size_t c = 0; c < constraints.size(); ++c)
    add(ConstraintLabel(*this, c), false, c, constraints[c]->Achieved(input),
        constraints[c]->Violation(input));
  // Grid goals by their true value (U0 itself, not its smooth minimum).
  for (size_t g = 0; g < grid_goals.size(); ++g) {
    const double value = grid_goals[g]->TrueValue(input);
    add(GridGoalLabel(*this, g), true, g, value, grid_goals[g]->ViolationOf(value));
  }
  return outcomes;
}

StatusOr<double> DesignProblem::WorstViolation(const double* x) const {
  RADIOPT_ASSIGN_OR_RETURN(const std::vector<GoalOutcome> outcomes, GoalsAt(x));
  double worst = 0.0;
  for (const GoalOutcome& o : outcomes) {
    // NaN (a goal the model cannot evaluate) is shown as such, not as "holds".
    if (std::isnan(o.final_violation)) return o.final_violation;
    worst = std::max(worst, o.final_violation);
  }
  return worst;
}

StatusOr<std::vector<ReferenceGoal>> GoalsOnReference(const DesignProblem& problem,
                                                      const ReferenceResult& reference,
                                                      size_t first_grid_point) {
  const Scene& scene = problem.model->solution().scene();
  if (reference.surfaces.size() != scene.surfaces.size())
    return InvalidArgumentError(
        "GoalsOnReference: the reference has " + std::to_string(reference.surfaces.size()) +
        " surfaces, the problem's scene " + std::to_string(scene.surfaces.size()));
  size_t grid_points = 0;
  for (const Grid& grid : problem.goals.grids) grid_points += grid.points.size();
  if (first_grid_point + grid_points > reference.points.size())
    return InvalidArgumentError("GoalsOnReference: the reference has " +
                                std::to_string(reference.points.size()) + " points, the grids " +
                                std::to_string(grid_points) + " from point " +
                                std::to_string(first_grid_point));
  std::vector<ReferenceGoal> goals;
  auto add = [&](const std::string& label, double value, double standard_error, double violation) {
    ReferenceGoal g;
    g.label = label;
    g.available = true;
    g.value = value;
    g.standard_error = standard_error;
    g.violation = violation;
    g.satisfied = GoalSatisfied(violation);
    goals.push_back(std::move(g));
  };
  // One "leaf" per surface at its reference mean: the goal's own mean over
  // its surfaces is then the area-weighted mean of theirs.
  std::vector<int> surface(scene.surfaces.size());
  Eigen::VectorXd area(surface.size()), illuminance(surface.size());
  for (size_t s = 0; s < surface.size(); ++s) {
    surface[s] = static_cast<int>(s);
    area[s] = reference.surfaces[s].area_m2;
    illuminance[s] = reference.surfaces[s].mean_illuminance_lux;
  }
  const Eigen::VectorXd no_radiosity = Eigen::VectorXd::Zero(surface.size());
  const ConstraintTerm::Leaves leaves{surface, area, illuminance, no_radiosity};
  for (size_t c = 0; c < problem.constraints.size(); ++c) {
    const ConstraintTerm& term = *problem.constraints[c];
    const ConstraintSpec& spec = term.spec();
    if (spec.quantity != ConstraintQuantity::kIlluminance ||
        spec.aggregate != ConstraintAggregate::kMean) {
      ReferenceGoal g;
      g.label = ConstraintLabel(problem, c);
      g.unavailable_reason =
          spec.quantity != ConstraintQuantity::kIlluminance
              ? "the reference tallies illuminance, not radiosity"
              : std::string("the reference tallies whole surfaces, not the elements of a ") +
                    ToString(spec.aggregate) + " goal";
      goals.push_back(std::move(g));
      continue;
    }
    double total_area = 0.0, variance = 0.0;
    for (int s : spec.surfaces) {
      const SurfaceReference& r = reference.surfaces[s];
      total_area += r.area_m2;
      variance += r.area_m2 * r.area_m2 * r.standard_error_lux * r.standard_error_lux;
    }
    add(ConstraintLabel(problem, c), term.Achieved(leaves),
        total_area > 0.0 ? std::sqrt(variance) / total_area : 0.0, term.Violation(leaves));
  }
  // Each grid's points in the reference, in the grids' order.
  std::vector<size_t> first_point(problem.goals.grids.size());
  for (size_t g = 0, next = first_grid_point; g < first_point.size(); ++g) {
    first_point[g] = next;
    next += problem.goals.grids[g].points.size();
  }
  for (size_t k = 0; k < problem.grid_goals.size(); ++k) {
    const GridGoalTerm& term = *problem.grid_goals[k];
    const size_t grid = static_cast<size_t>(problem.goals.grid_goals[k].grid);
    const auto begin = reference.points.begin() + first_point[grid];
    const std::vector<PointReference> points(begin,
                                             begin + problem.goals.grids[grid].points.size());
    std::vector<double> lux;
    double sum_variance = 0.0;
    size_t lowest = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      lux.push_back(points[i].illuminance_lux);
      sum_variance += points[i].standard_error_lux * points[i].standard_error_lux;
      if (points[i].illuminance_lux < points[lowest].illuminance_lux) lowest = i;
    }
    const double value = term.TrueValue(lux);
    const double n = static_cast<double>(points.size());
    double mean = 0.0;
    for (double e : lux) mean += e / n;
    const double mean_error = std::sqrt(sum_variance) / n;
    double standard_error = term.spec().maintenance_factor * mean_error;
    if (term.spec().quantity == GridQuantity::kUniformity) {
      standard_error = 0.0;  // U0 = 0: Emin is 0.
      if (value > 0.0)
        standard_error =
            value * std::hypot(points[lowest].standard_error_lux / lux[lowest], mean_error / mean);
    }
    add(GridGoalLabel(problem, k), value, standard_error, term.ViolationOf(value));
  }
  return goals;
}

bool NeedsRefinementRound(const std::vector<GoalOutcome>& model,
                          const std::vector<GoalOutcome>& fresh) {
  for (size_t k = 0; k < model.size() && k < fresh.size(); ++k)
    if (model[k].satisfied && !fresh[k].satisfied) return true;
  return false;
}

StatusOr<FinalDesignCheck> CheckFinalDesign(const DesignProblem& problem, const Eigen::VectorXd& x,
                                            const RadiosityOptions& options) {
  const DesignSpace& space = problem.model->space();
  if (x.size() != space.size())
    return InvalidArgumentError(
        "CheckFinalDesign: the design vector does not match the design space");
  if (problem.goals.grid_goals.size() != problem.grid_goals.size())
    return InvalidArgumentError(
        "CheckFinalDesign: the problem's grid goals do not match its goals");
  Scene design = space.Apply(x.data());
  RadiositySummary solve_summary;
  StatusOr<RadiositySolution> solved = SolveRadiosity(design, options, &solve_summary);
  if (!solved.ok())
    return Status(solved.status().code(), "final solve: " + solved.status().message());
  FinalDesignCheck check{std::move(design), std::move(solved).value(), solve_summary, {}, {}};
  if (!problem.goals.grids.empty()) {
    CalculationPointOptions point_options;
    point_options.threads = options.threads;
    StatusOr<std::vector<GridResult>> grids =
        EvaluateGrids(check.solution, problem.goals.grids, point_options);
    if (!grids.ok())
      return Status(grids.status().code(), "final grids: " + grids.status().message());
    check.grids = std::move(grids).value();
  }
  // The fresh hierarchy's leaves, photometric (Y), as the model gives them.
  const RadiositySolution& solution = check.solution;
  const std::vector<int>& ids = solution.transport().leaves();
  std::vector<int> surface(ids.size());
  Eigen::VectorXd area(ids.size()), illuminance(ids.size()), radiosity(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    const Element& e = solution.forest()[ids[i]];
    surface[i] = e.surface;
    area[i] = e.area_m2;
    illuminance[i] = Luminance(Rgb(solution.leaf_irradiance().row(i).transpose().array()));
    radiosity[i] = Luminance(Rgb(solution.leaf_radiosity().row(i).transpose().array()));
  }
  const ConstraintTerm::Leaves leaves{surface, area, illuminance, radiosity};
  auto add = [&](const std::string& label, bool grid, size_t index, double value,
                 double violation) {
    check.goals.push_back(MakeGoalOutcome(label, grid, index, value, violation));
  };
  for (size_t c = 0; c < problem.constraints.size(); ++c)
    add(ConstraintLabel(problem, c), false, c, problem.constraints[c]->Achieved(leaves),
        problem.constraints[c]->Violation(leaves));
  for (size_t g = 0; g < problem.grid_goals.size(); ++g) {
    const GridGoalTerm& term = *problem.grid_goals[g];
    const double value =
        term.TrueValue(check.grids[problem.goals.grid_goals[g].grid].illuminance_lux);
    add(GridGoalLabel(problem, g), true, g, value, term.ViolationOf(value));
  }
  return check;
}

std::string DesignProblem::ProgressLine(const IterationReport& it) const {
  char head[64];
  std::snprintf(head, sizeof head, "objective %.6g", it.objective);
  std::string detail = head;
  for (size_t t = 0; t < it.term_names.size(); ++t) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "  %s=%.5g", it.term_names[t].c_str(), it.term_values[t]);
    detail += buf;
  }
  char tail[96];
  const StatusOr<double> worst = WorstViolation(it.x);
  if (worst.ok()) {
    std::snprintf(tail, sizeof tail, "  worst_violation %.3g  %.2f s", *worst, it.time_s);
  } else {
    std::snprintf(tail, sizeof tail, "  worst_violation n/a (evaluation failed)  %.2f s",
                  it.time_s);
  }
  detail += tail;
  const LightingCounters& counters = model->counters();
  if (counters.unconverged_radiosity_solves + counters.unconverged_influence_solves > 0)
    detail += "  unconverged solves " + std::to_string(counters.unconverged_radiosity_solves) +
              "+" + std::to_string(counters.unconverged_influence_solves);
  return detail;
}

std::vector<double> VariableValue(const DesignSpace& space, const double* x, int v) {
  if (space.variables()[v].kind == VariableKind::kDirection) {
    const Vec3 d = space.Direction(x, v);
    return {d.x(), d.y(), d.z()};
  }
  return {space.Physical(x, v)};
}

const std::string& VariableTargetName(const DesignSpace& space, int v) {
  const VariableSpec& spec = space.variables()[v];
  const bool surface =
      spec.kind == VariableKind::kEmission || spec.kind == VariableKind::kReflectance;
  return surface ? space.scene().surfaces[spec.target].name
                 : space.scene().lights[spec.target].name;
}

StatusOr<std::unique_ptr<DesignProblem>> BuildDesignProblem(const Scene& scene, Goals goals,
                                                            const DesignProblemOptions& options) {
  auto problem = std::make_unique<DesignProblem>();
  // The model keeps this solve's direct-light samples: they must resolve
  // every beam the design may narrow to (direct_light.h), or a narrow beam
  // aimed at a coarse leaf's sample gains light it does not have.
  RadiosityOptions radiosity = options.radiosity;
  radiosity.spot_exponents.resize(scene.lights.size(), 0.0);
  for (const VariableSpec& v : goals.variables)
    if (v.kind == VariableKind::kExponent && v.target >= 0 &&
        v.target < static_cast<int>(scene.lights.size()))
      radiosity.spot_exponents[v.target] = std::max(radiosity.spot_exponents[v.target], v.upper);
  RADIOPT_ASSIGN_OR_RETURN(RadiositySolution solution,
                           SolveRadiosity(scene, radiosity, &problem->initial_solve));
  RADIOPT_ASSIGN_OR_RETURN(DesignSpace space, DesignSpace::Create(scene, goals.variables));
  LightingModelOptions model_options = options.model;
  model_options.threads = options.radiosity.threads;
  std::vector<CalculationPoint> receivers;
  for (const Grid& grid : goals.grids) {
    problem->grid_first_receiver.push_back(static_cast<int>(receivers.size()));
    receivers.insert(receivers.end(), grid.points.begin(), grid.points.end());
  }
  RADIOPT_ASSIGN_OR_RETURN(
      problem->model,
      LightingModel::Create(std::move(solution), std::move(space), model_options, receivers));

  std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
  for (const auto& [surface, surface_class] : goals.classes) classes[surface] = surface_class;
  PatternTermOptions pattern;
  pattern.brightness.adaptation_varies = goals.adaptation_varies;
  if (!goals.adaptation_varies) {
    // Keep the eye adapted to the initial design.
    const Eigen::VectorXd x0 = problem->model->space().InitialPoint();
    RADIOPT_ASSIGN_OR_RETURN(const LightingState* state,
                             problem->model->Evaluate(x0.data(), false));
    RADIOPT_ASSIGN_OR_RETURN(AdaptationState adaptation,
                             ComputeAdaptation(state->radiosity_lm_per_m2,
                                               problem->model->leaf_area_m2(), pattern.brightness));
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
  if (problem->model->space().size() > 0)
    add(std::make_shared<BarrierTerm>(), goals.barrier_weight);
  problem->goals = std::move(goals);
  problem->objective = std::make_unique<SumFunction>(problem->model.get(), std::move(terms));
  return problem;
}

}  // namespace radiopt
