#include "radiopt/objective/grid_terms.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "radiopt/objective/internal/goal_scale.h"
#include "radiopt/objective/objective_terms.h"

namespace radiopt {
namespace {

using objective_internal::kNaN;
using objective_internal::Normaliser;

}  // namespace

const char* ToString(GridQuantity quantity) {
  switch (quantity) {
    case GridQuantity::kMean:
      return "mean";
    case GridQuantity::kMaintainedMean:
      return "maintained_mean";
    case GridQuantity::kUniformity:
      return "uniformity";
  }
  return "unknown";
}

bool ParseGridQuantity(const std::string& text, GridQuantity* quantity) {
  for (GridQuantity q :
       {GridQuantity::kMean, GridQuantity::kMaintainedMean, GridQuantity::kUniformity}) {
    if (text == ToString(q)) {
      *quantity = q;
      return true;
    }
  }
  return false;
}

StatusOr<std::shared_ptr<GridGoalTerm>> GridGoalTerm::Create(GridGoalSpec spec) {
  const std::string what = "grid goal on '" + spec.grid + "': ";
  if (spec.points < 1) return InvalidArgumentError(what + "the grid has no points");
  if (spec.first_receiver < 0) return InvalidArgumentError(what + "first_receiver must be >= 0");
  if (!spec.min && !spec.max) return InvalidArgumentError(what + "needs a min and/or a max");
  for (const std::optional<double>& t : {spec.min, spec.max}) {
    if (t && !(*t >= 0.0 && std::isfinite(*t)))
      return InvalidArgumentError(what + "targets must be finite and >= 0");
    if (t && spec.quantity == GridQuantity::kUniformity && *t > 1.0)
      return InvalidArgumentError(what + "a uniformity target lies in [0, 1]");
  }
  if (spec.min && spec.max && *spec.min > *spec.max)
    return InvalidArgumentError(what + "min must not exceed max");
  if (!(spec.maintenance_factor > 0.0 && spec.maintenance_factor <= 1.0))
    return InvalidArgumentError(what + "maintenance_factor must be in (0, 1]");
  if (!(spec.weight >= 0.0) || !std::isfinite(spec.weight))
    return InvalidArgumentError(what + "weight must be finite and >= 0");
  std::ostringstream name;
  name << "grid " << spec.grid << " " << ToString(spec.quantity);
  if (spec.min && spec.max) {
    name << " in [" << *spec.min << ", " << *spec.max << "]";
  } else if (spec.min) {
    name << " >= " << *spec.min;
  } else {
    name << " <= " << *spec.max;
  }
  return std::shared_ptr<GridGoalTerm>(new GridGoalTerm(std::move(spec), name.str()));
}

bool GridGoalTerm::Values(const TermInput& input, Eigen::VectorXd* e) const {
  const Eigen::VectorXd& all = input.state.receiver_illuminance_lux;
  if (spec_.first_receiver + spec_.points > all.size()) return false;
  *e = all.segment(spec_.first_receiver, spec_.points);
  return e->allFinite();
}

double GridGoalTerm::Smooth(const Eigen::VectorXd& e, Eigen::VectorXd* dv_de) const {
  const double n = static_cast<double>(e.size());
  const double mean = e.sum() / n;
  if (spec_.quantity != GridQuantity::kUniformity) {
    if (dv_de != nullptr) dv_de->setConstant(e.size(), spec_.maintenance_factor / n);
    return spec_.maintenance_factor * mean;
  }
  // A dark grid has no uniformity to speak of: U = 0 with no slope.
  if (!(mean > 0.0)) {
    if (dv_de != nullptr) dv_de->setZero(e.size());
    return 0.0;
  }
  const Eigen::VectorXd q = e / mean;
  const double k = kUniformitySharpness;
  // SmoothExtreme weights the points 1/N; the unweighted form is ln(N)/k
  // lower, which puts it below the true minimum.
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(e.size());
  const double s =
      SmoothExtreme(q, Eigen::VectorXd::Ones(e.size()), -1.0, k, 1.0, &pi) - std::log(n) / k;
  if (dv_de != nullptr)
    *dv_de = pi / mean - Eigen::VectorXd::Constant(e.size(), pi.dot(e) / (n * mean * mean));
  return s;
}

double GridGoalTerm::ViolationOf(double v) const {
  double worst = 0.0;
  if (spec_.min) worst = std::max(worst, (*spec_.min - v) / Normaliser(*spec_.min));
  if (spec_.max) worst = std::max(worst, (v - *spec_.max) / Normaliser(*spec_.max));
  return worst;
}

bool GridGoalTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  Eigen::VectorXd e, dv_de;
  if (!Values(input, &e)) return false;
  const double v = Smooth(e, gradient != nullptr ? &dv_de : nullptr);
  double f = 0.0, df_dv = 0.0;
  if (spec_.min && v < *spec_.min) {
    const double r = (*spec_.min - v) / Normaliser(*spec_.min);
    f += r * r;
    df_dv += -2.0 * r / Normaliser(*spec_.min);
  }
  if (spec_.max && v > *spec_.max) {
    const double r = (v - *spec_.max) / Normaliser(*spec_.max);
    f += r * r;
    df_dv += 2.0 * r / Normaliser(*spec_.max);
  }
  *value = spec_.weight * f;
  if (gradient != nullptr && df_dv != 0.0) {
    const Eigen::MatrixXd& d = input.state.d_receiver_illuminance;
    if (d.rows() < spec_.first_receiver + spec_.points || d.cols() != gradient->d_x.size())
      return false;
    gradient->d_x.noalias() += d.middleRows(spec_.first_receiver, spec_.points).transpose() *
                               (spec_.weight * df_dv * dv_de);
  }
  return std::isfinite(*value);
}

double GridGoalTerm::Achieved(const TermInput& input) const {
  Eigen::VectorXd e;
  return Values(input, &e) ? Smooth(e, nullptr) : kNaN;
}

double GridGoalTerm::Violation(const TermInput& input) const {
  const double v = Achieved(input);
  return std::isnan(v) ? kNaN : ViolationOf(v);
}

double GridGoalTerm::TrueValue(const TermInput& input) const {
  Eigen::VectorXd e;
  if (!Values(input, &e)) return kNaN;
  return TrueValue(std::vector<double>(e.data(), e.data() + e.size()));
}

double GridGoalTerm::TrueValue(const std::vector<double>& illuminance_lux) const {
  if (illuminance_lux.empty()) return kNaN;
  double sum = 0.0, lowest = std::numeric_limits<double>::infinity();
  for (double e : illuminance_lux) {
    sum += e;
    lowest = std::min(lowest, e);
  }
  const double mean = sum / illuminance_lux.size();
  if (spec_.quantity != GridQuantity::kUniformity) return spec_.maintenance_factor * mean;
  return mean > 0.0 ? lowest / mean : 0.0;
}

// ---------------------------------------------------------------------------

bool LightPowerW(const Light& light, double flux_lm, double* power_w, double* d_power_w_per_lm) {
  if (!light.luminous_efficacy_lm_per_w.has_value()) return false;
  const double efficacy = *light.luminous_efficacy_lm_per_w;
  if (!(efficacy > 0.0) || !std::isfinite(efficacy)) return false;
  *power_w = flux_lm / efficacy;
  if (d_power_w_per_lm != nullptr) *d_power_w_per_lm = 1.0 / efficacy;
  return true;
}

StatusOr<std::shared_ptr<PowerDensityTerm>> PowerDensityTerm::Create(const Scene& scene,
                                                                     double area_m2) {
  if (!(area_m2 > 0.0) || !std::isfinite(area_m2))
    return InvalidArgumentError("power density: the area must be > 0 m²");
  std::string unrated;
  for (const Light& light : scene.lights) {
    double power_w = 0.0;
    if (!LightPowerW(light, light.flux_lm, &power_w, nullptr))
      unrated += (unrated.empty() ? "" : ", ") + light.name;
  }
  if (!unrated.empty())
    return InvalidArgumentError(
        "power density: lights without a power rating "
        "(luminous_efficacy_lm_per_w): " +
        unrated);
  if (scene.lights.empty()) return InvalidArgumentError("power density: the scene has no lights");
  return std::shared_ptr<PowerDensityTerm>(new PowerDensityTerm(area_m2));
}

bool PowerDensityTerm::Evaluate(const TermInput& input, double* value,
                                TermGradient* gradient) const {
  const DesignSpace& space = input.model.space();
  const Scene& scene = space.scene();
  std::vector<int> flux_variable(scene.lights.size(), -1);
  for (size_t v = 0; v < space.variables().size(); ++v)
    if (space.variables()[v].kind == VariableKind::kFlux)
      flux_variable[space.variables()[v].target] = static_cast<int>(v);
  double total_w = 0.0;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const int v = flux_variable[l];
    const double flux_lm = v >= 0 ? space.Physical(input.x, v) : scene.lights[l].flux_lm;
    double power_w = 0.0, d_power = 0.0;
    if (!LightPowerW(scene.lights[l], flux_lm, &power_w, &d_power)) return false;
    total_w += power_w;
    if (v >= 0 && gradient != nullptr) {
      const int j = space.offset(v);
      gradient->d_x[j] += d_power * space.entry_scale(j) / area_m2_;
    }
  }
  *value = total_w / area_m2_;
  return std::isfinite(*value);
}

double PowerDensityTerm::Of(const Scene& scene) const {
  double total_w = 0.0;
  for (const Light& light : scene.lights) {
    double power_w = 0.0;
    if (LightPowerW(light, light.flux_lm, &power_w, nullptr)) total_w += power_w;
  }
  return total_w / area_m2_;
}

}  // namespace radiopt
