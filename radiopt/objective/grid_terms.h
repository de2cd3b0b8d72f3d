// Design goals on calculation grids and the installed power density
// (objective/): the terms a lighting designer states in EN 12464-1's words.
//
// A grid goal reads the model's receivers first .. first + N − 1 (the grid's
// points, LightingModel::Create's `receivers`), E_p in lux, and their
// influence rows ∂E_p/∂x (lighting_model.h); Ē = Σ E_p / N.
//
//   mean             v = MF Ē        (MF the maintenance factor, default 1)
//   maintained_mean  v = MF Ē        (MF required: maintained = MF × new)
//   uniformity       v = smin(E/Ē),  smin(q) = −(1/k) log Σ_p exp(−k q_p)
//
// smin is a smooth minimum that never exceeds the true one:
//   min q − ln(N)/k <= smin(q) <= min q,  k = kUniformitySharpness = 100,
// so a grid of 100 points sits at most 0.046 below the true U0 = Emin/Ē
// (in practice much less: only points near the minimum count), and a
// uniformity goal met by smin is met by the true U0. ∂smin/∂q_p are the
// softmax weights π_p = exp(−k (q_p − smin)), summing to 1, and
//   ∂U/∂E_j = π_j/Ē − (Σ_p π_p E_p)/(N Ē²).
// The penalty is that of ConstraintTerm (quadratic, normalised):
//   f = weight [max(0, (lo − v)/lo)² + max(0, (v − hi)/hi)²].
// Achieved() reports the smooth value, TrueValue() the true one (true U0,
// MF Ē), which is what the report compares on a fresh re-solve.
//
// Power density (W/m²) of the installation over a room's floor area A:
//   f = Σ_l P_l(Φ_l) / A,   P_l = LightPowerW(light, Φ_l),
// with ∂f/∂x through each free flux. Every light needs a power rating.
//
// Example:
//   GridGoalSpec task;
//   task.grid = "Task"; task.first_receiver = 0; task.points = 40;
//   task.quantity = GridQuantity::kUniformity; task.min = 0.6;
//   auto goal = GridGoalTerm::Create(task);
//
// Thread safety: terms are immutable; Evaluate is const and reentrant.
#ifndef RADIOPT_OBJECTIVE_GRID_TERMS_H_
#define RADIOPT_OBJECTIVE_GRID_TERMS_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/objective/terms.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

enum class GridQuantity { kMean, kMaintainedMean, kUniformity };
// "mean", "maintained_mean", "uniformity".
const char* ToString(GridQuantity quantity);
bool ParseGridQuantity(const std::string& text, GridQuantity* quantity);

struct GridGoalSpec {
  std::string grid;        // The grid's name, for the term's name.
  int first_receiver = 0;  // Its first point among the model's receivers.
  int points = 0;          // N >= 1.
  GridQuantity quantity = GridQuantity::kMaintainedMean;
  // Targets: lux for the means, 1 for uniformity; >= 0; min <= max.
  std::optional<double> min, max;
  // MF in (0, 1] (means only).
  double maintenance_factor = 1.0;
  double weight = 1.0;  // Finite, >= 0.
};

class GridGoalTerm : public ObjectiveTerm {
 public:
  static constexpr double kUniformitySharpness = 100.0;

  // InvalidArgument naming the field: no target, a negative target,
  // min > max, a uniformity target above 1, MF outside (0, 1], N < 1, a
  // negative receiver offset, a bad weight.
  static StatusOr<std::shared_ptr<GridGoalTerm>> Create(GridGoalSpec spec);

  // "grid Task maintained_mean >= 500".
  std::string name() const override { return name_; }
  bool ReadsLeafLighting() const override { return false; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;

  // The smooth value v, its worst normalised violation (0 = met), and the
  // true value (MF Ē, or Emin/Ē); NaN if the model has too few receivers.
  double Achieved(const TermInput& input) const;
  double Violation(const TermInput& input) const;
  double TrueValue(const TermInput& input) const;
  // The true value of the quantity from grid values (a fresh solve's).
  double TrueValue(const std::vector<double>& illuminance_lux) const;
  // Worst normalised violation of a value.
  double ViolationOf(double value) const;

  const GridGoalSpec& spec() const { return spec_; }

 private:
  GridGoalTerm(GridGoalSpec spec, std::string name)
      : spec_(std::move(spec)), name_(std::move(name)) {}
  bool Values(const TermInput& input, Eigen::VectorXd* e) const;
  double Smooth(const Eigen::VectorXd& e, Eigen::VectorXd* dv_de) const;

  GridGoalSpec spec_;
  std::string name_;
};

// Electrical power of a light giving flux_lm: Φ/η for a light with a
// luminous efficacy η (lm/W). False when the light has no power rating.
// `d_power_w_per_lm` (may be null) receives ∂P/∂Φ. The one place that says
// what a light draws: photometric lights with a rated input power extend it.
bool LightPowerW(const Light& light, double flux_lm, double* power_w, double* d_power_w_per_lm);

class PowerDensityTerm : public ObjectiveTerm {
 public:
  // InvalidArgument for an area that is not > 0, or naming every light
  // without a power rating.
  static StatusOr<std::shared_ptr<PowerDensityTerm>> Create(const Scene& scene, double area_m2);

  std::string name() const override { return "power_density_w_per_m2"; }
  bool NeedsLighting() const override { return false; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;
  // W/m² of a scene as it stands (the lights' own fluxes).
  double Of(const Scene& scene) const;
  double area_m2() const { return area_m2_; }

 private:
  explicit PowerDensityTerm(double area_m2) : area_m2_(area_m2) {}
  double area_m2_;
};

}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_GRID_TERMS_H_
