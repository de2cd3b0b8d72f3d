#include "radiopt/objective/objective_terms.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "radiopt/base/format.h"
#include "radiopt/objective/internal/goal_scale.h"

namespace radiopt {
namespace {

using objective_internal::kNaN;
using objective_internal::Normaliser;

// Per-leaf membership of a surface class. False when the class vector does
// not cover the model's scene (a caller bug, but inside a Ceres callback
// we report it as an undefined point rather than abort).
bool LeafClassMasks(const TermInput& input, const std::vector<SurfaceClass>& classes,
                    std::vector<bool>* wall, std::vector<bool>* horizontal) {
  const std::vector<int>& leaf_surface = input.model.leaf_surface();
  const size_t surfaces = input.model.space().scene().surfaces.size();
  if (classes.size() != surfaces) return false;
  wall->assign(leaf_surface.size(), false);
  horizontal->assign(leaf_surface.size(), false);
  for (size_t i = 0; i < leaf_surface.size(); ++i) {
    const int s = leaf_surface[i];
    if (s < 0 || static_cast<size_t>(s) >= surfaces) return false;
    (*wall)[i] = classes[s] == SurfaceClass::kWall;
    (*horizontal)[i] = classes[s] == SurfaceClass::kHorizontal;
  }
  return true;
}

// P per leaf in the mode of PatternTermOptions (see the header); keeps
// what the derivative needs.
struct LeafBrightness {
  BrightnessResult result;  // Unfrozen modes.
  Eigen::VectorXd frozen_brils;
  const Eigen::VectorXd& brils() const {
    return frozen_brils.size() > 0 ? frozen_brils : result.brightness_brils;
  }
};

bool ComputeLeafBrightness(const TermInput& input, const PatternTermOptions& options,
                           LeafBrightness* p) {
  const Eigen::VectorXd& b = input.state.radiosity_lm_per_m2;
  const Eigen::VectorXd& a = input.model.leaf_area_m2();
  if (b.size() != a.size() || b.size() == 0) return false;
  if (options.frozen_adaptation) {
    const AdaptationState& frozen = *options.frozen_adaptation;
    if (!std::isfinite(frozen.alpha) || !std::isfinite(frozen.beta)) return false;
    if (!ValidateBrightnessOptions(options.brightness).ok()) return false;
    p->frozen_brils.resize(b.size());
    for (Eigen::Index i = 0; i < b.size(); ++i) {
      p->frozen_brils[i] = BrightnessBrils(b[i], frozen, options.brightness);
    }
    return p->frozen_brils.allFinite();
  }
  return ComputeBrightness(b, a, options.brightness, &p->result).ok();
}

// Adds ∂f/∂B = (∂f/∂P)^T ∂P/∂B to the gradient: perception's
// vector-Jacobian product (no dense Jacobian) or, frozen, its per-element
// derivative at that adaptation.
bool AddBrightnessGradient(const TermInput& input, const PatternTermOptions& options,
                           const LeafBrightness& p, const Eigen::VectorXd& df_dp,
                           TermGradient* gradient) {
  const Eigen::VectorXd& b = input.state.radiosity_lm_per_m2;
  if (gradient->d_radiosity.size() != b.size()) return false;
  if (options.frozen_adaptation) {
    for (Eigen::Index i = 0; i < b.size(); ++i) {
      gradient->d_radiosity[i] +=
          df_dp[i] * BrightnessDerivativeAtFixedAdaptation(b[i], *options.frozen_adaptation,
                                                           options.brightness);
    }
    return true;
  }
  Eigen::VectorXd df_db;
  if (!BrightnessGradientToRadiosity(b, input.model.leaf_area_m2(), p.result, df_dp, &df_db).ok()) {
    return false;
  }
  gradient->d_radiosity += df_db;
  return true;
}

// The three pattern terms with their coefficients, sharing one brightness
// evaluation and one vector-Jacobian product.
bool EvaluatePattern(const TermInput& input, const std::vector<SurfaceClass>& classes,
                     const PatternTermOptions& options, const ImpressionCoefficients& c,
                     double* value, TermGradient* gradient) {
  LeafBrightness leaf;
  if (!ComputeLeafBrightness(input, options, &leaf)) return false;
  const Eigen::VectorXd& brils = leaf.brils();
  const Eigen::VectorXd& area = input.model.leaf_area_m2();
  Eigen::VectorXd df_dp;
  Eigen::VectorXd* dp = nullptr;
  if (gradient != nullptr) {
    df_dp = Eigen::VectorXd::Zero(area.size());
    dp = &df_dp;
  }
  double f = 0.0;
  if (c.brightness != 0.0) {
    const std::vector<bool> all(area.size(), true);
    f += -c.brightness * MaskedAreaMean(brils, area, all, -c.brightness, dp);
  }
  if (c.non_uniform != 0.0 || c.peripheral != 0.0) {
    std::vector<bool> wall, horizontal;
    if (!LeafClassMasks(input, classes, &wall, &horizontal)) return false;
    if (c.non_uniform != 0.0) {
      f += -c.non_uniform * NonUniformity(brils, area, wall, input.model.leaf_neighbours(),
                                          options.non_uniform_epsilon_brils, -c.non_uniform, dp);
    }
    if (c.peripheral != 0.0) {
      f += c.peripheral * (MaskedAreaMean(brils, area, horizontal, c.peripheral, dp) -
                           MaskedAreaMean(brils, area, wall, -c.peripheral, dp));
    }
  }
  *value = f;
  if (gradient != nullptr && !AddBrightnessGradient(input, options, leaf, df_dp, gradient))
    return false;
  return std::isfinite(f);
}

}  // namespace

// ---------------------------------------------------------------------------

const char* ToString(SurfaceClass surface_class) {
  switch (surface_class) {
    case SurfaceClass::kWall:
      return "wall";
    case SurfaceClass::kHorizontal:
      return "horizontal";
    case SurfaceClass::kOther:
      return "other";
  }
  return "unknown";
}

bool ParseSurfaceClass(const std::string& text, SurfaceClass* surface_class) {
  for (SurfaceClass c : {SurfaceClass::kWall, SurfaceClass::kHorizontal, SurfaceClass::kOther}) {
    if (text == ToString(c)) {
      *surface_class = c;
      return true;
    }
  }
  return false;
}

std::vector<SurfaceClass> ClassifySurfaces(const Scene& scene) {
  std::vector<SurfaceClass> classes;
  classes.reserve(scene.surfaces.size());
  for (const Surface& surface : scene.surfaces) {
    // ScaledNormal has length 2A: summing it is the area-weighted normal.
    Vec3 n = Vec3::Zero();
    for (const Triangle& t : surface.triangles) n += t.ScaledNormal();
    const double length = n.norm();
    SurfaceClass c = SurfaceClass::kOther;
    if (length > 0.0) {
      const double ny = n.y() / length;
      if (std::abs(ny) <= 0.3) {
        c = SurfaceClass::kWall;
      } else if (ny >= 0.7) {
        c = SurfaceClass::kHorizontal;
      }
    }
    classes.push_back(c);
  }
  return classes;
}

// ---------------------------------------------------------------------------

double MaskedAreaMean(const Eigen::VectorXd& values, const Eigen::VectorXd& area_m2,
                      const std::vector<bool>& mask, double scale, Eigen::VectorXd* d_values) {
  double total_area = 0.0, weighted = 0.0;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!mask[i]) continue;
    total_area += area_m2[i];
    weighted += area_m2[i] * values[i];
  }
  if (!(total_area > 0.0)) return 0.0;
  if (d_values != nullptr) {
    const double factor = scale / total_area;
    for (Eigen::Index i = 0; i < values.size(); ++i) {
      if (mask[i]) (*d_values)[i] += factor * area_m2[i];
    }
  }
  return weighted / total_area;
}

double NonUniformity(const Eigen::VectorXd& brightness_brils, const Eigen::VectorXd& area_m2,
                     const std::vector<bool>& wall, const std::vector<std::vector<int>>& neighbours,
                     double epsilon_brils, double scale, Eigen::VectorXd* d_brightness) {
  const Eigen::Index n = brightness_brils.size();
  // Per wall leaf: its deviation from the neighbourhood mean and the
  // neighbourhood's area (needed again for the derivative).
  std::vector<double> deviation(n, 0.0), neighbour_area(n, 0.0);
  double wall_area = 0.0, sum_squares = 0.0;
  for (Eigen::Index w = 0; w < n; ++w) {
    if (!wall[w]) continue;
    wall_area += area_m2[w];
    double na = 0.0, nap = 0.0;
    if (static_cast<size_t>(w) < neighbours.size()) {
      for (int j : neighbours[w]) {
        // Neighbours outside the leaf range are ignored like non-wall ones.
        if (j < 0 || j >= n || j == w || !wall[j]) continue;
        na += area_m2[j];
        nap += area_m2[j] * brightness_brils[j];
      }
    }
    if (!(na > 0.0)) continue;  // Pbar_w = P_w: no contribution.
    deviation[w] = nap / na - brightness_brils[w];
    neighbour_area[w] = na;
    sum_squares += area_m2[w] * deviation[w] * deviation[w];
  }
  const double mean_square = wall_area > 0.0 ? sum_squares / wall_area : 0.0;
  const double root = std::sqrt(mean_square + epsilon_brils * epsilon_brils);
  if (d_brightness != nullptr && wall_area > 0.0 && root > 0.0) {
    // f = −sqrt(S/W + ε²): ∂f/∂S = −1/(2 W root); S = Σ_w A_w d_w²,
    // ∂d_w/∂P_w = −1, ∂d_w/∂P_j = A_j / na_w for j in N(w).
    const double df_ds = -scale / (2.0 * wall_area * root);
    for (Eigen::Index w = 0; w < n; ++w) {
      if (neighbour_area[w] <= 0.0) continue;
      const double g = df_ds * 2.0 * area_m2[w] * deviation[w];
      (*d_brightness)[w] -= g;
      for (int j : neighbours[w]) {
        if (j < 0 || j >= n || j == w || !wall[j]) continue;
        (*d_brightness)[j] += g * area_m2[j] / neighbour_area[w];
      }
    }
  }
  return -root;
}

double SmoothExtreme(const Eigen::VectorXd& values, const Eigen::VectorXd& area_m2, double sign,
                     double sharpness, double scale, Eigen::VectorXd* d_values) {
  double total_area = 0.0;
  double extreme = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!(area_m2[i] > 0.0)) continue;
    total_area += area_m2[i];
    extreme = std::max(extreme, sign * values[i]);
  }
  if (!(total_area > 0.0)) return 0.0;
  extreme *= sign;
  // v = m + sign/k log Σ w_i exp(sign k (v_i − m)): every exponent <= 0.
  double sum = 0.0;
  Eigen::VectorXd terms = Eigen::VectorXd::Zero(values.size());
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!(area_m2[i] > 0.0)) continue;
    terms[i] = area_m2[i] / total_area * std::exp(sign * sharpness * (values[i] - extreme));
    sum += terms[i];
  }
  if (d_values != nullptr) *d_values += (scale / sum) * terms;
  return extreme + sign * std::log(sum) / sharpness;
}

// ---------------------------------------------------------------------------

bool EnergyTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  const DesignSpace& space = input.model.space();
  const Scene& scene = space.scene();
  std::vector<int> flux_variable(scene.lights.size(), -1);
  std::vector<int> emission_variable(scene.surfaces.size(), -1);
  for (size_t v = 0; v < space.variables().size(); ++v) {
    const VariableSpec& spec = space.variables()[v];
    if (spec.kind == VariableKind::kFlux) flux_variable[spec.target] = static_cast<int>(v);
    if (spec.kind == VariableKind::kEmission) emission_variable[spec.target] = static_cast<int>(v);
  }
  double f = 0.0;
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const Light& light = scene.lights[l];
    double per_lm = 1.0;  // lm -> lm, or lm -> W through the efficacy.
    if (light.luminous_efficacy_lm_per_w.has_value()) {
      const double efficacy = *light.luminous_efficacy_lm_per_w;
      if (!(efficacy > 0.0) || !std::isfinite(efficacy)) return false;
      per_lm = 1.0 / efficacy;
    }
    const int v = flux_variable[l];
    const double flux_lm = v >= 0 ? space.Physical(input.x, v) : light.flux_lm;
    f += per_lm * flux_lm;
    if (v >= 0 && gradient != nullptr) {
      const int j = space.offset(v);
      gradient->d_x[j] += per_lm * space.entry_scale(j);
    }
  }
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    const Surface& surface = scene.surfaces[s];
    const int v = emission_variable[s];
    const double exitance =
        v >= 0 ? space.Physical(input.x, v)
               : Luminance(scene.materials[surface.material].EmittedExitanceLmPerM2());
    if (exitance == 0.0 && v < 0) continue;
    const double area_m2 = surface.AreaM2();
    f += exitance * area_m2;
    if (v >= 0 && gradient != nullptr) {
      const int j = space.offset(v);
      gradient->d_x[j] += area_m2 * space.entry_scale(j);
    }
  }
  *value = f;
  return std::isfinite(f);
}

bool BrightnessTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  ImpressionCoefficients c;
  c.brightness = 1.0;
  return EvaluatePattern(input, {}, options_, c, value, gradient);
}

bool NonUniformTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  ImpressionCoefficients c;
  c.non_uniform = -1.0;  // The pattern sum subtracts c_n f_non_uniform.
  return EvaluatePattern(input, classes_, options_, c, value, gradient);
}

bool PeripheralTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  ImpressionCoefficients c;
  c.peripheral = 1.0;
  return EvaluatePattern(input, classes_, options_, c, value, gradient);
}

ImpressionCoefficients DefaultImpression(const std::string& name) {
  if (name == "clear") return {1.0, 1.0, 0.2};
  if (name == "pleasant") return {0.0, -1.0, 1.0};
  if (name == "private") return {-1.0, -1.0, 1.0};
  return {};
}

bool IsImpressionName(const std::string& name) {
  return name == "clear" || name == "pleasant" || name == "private";
}

bool ImpressionTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  return EvaluatePattern(input, classes_, options_, coefficients_, value, gradient);
}

// ---------------------------------------------------------------------------

const char* ToString(ConstraintQuantity quantity) {
  switch (quantity) {
    case ConstraintQuantity::kIlluminance:
      return "illuminance";
    case ConstraintQuantity::kRadiosity:
      return "radiosity";
  }
  return "unknown";
}

bool ParseConstraintQuantity(const std::string& text, ConstraintQuantity* quantity) {
  for (ConstraintQuantity q : {ConstraintQuantity::kIlluminance, ConstraintQuantity::kRadiosity}) {
    if (text == ToString(q)) {
      *quantity = q;
      return true;
    }
  }
  return false;
}

const char* ToString(ConstraintAggregate aggregate) {
  switch (aggregate) {
    case ConstraintAggregate::kMean:
      return "mean";
    case ConstraintAggregate::kEach:
      return "each";
    case ConstraintAggregate::kMin:
      return "min";
    case ConstraintAggregate::kMax:
      return "max";
  }
  return "unknown";
}

bool ParseConstraintAggregate(const std::string& text, ConstraintAggregate* aggregate) {
  for (ConstraintAggregate a : {ConstraintAggregate::kMean, ConstraintAggregate::kEach,
                                ConstraintAggregate::kMin, ConstraintAggregate::kMax}) {
    if (text == ToString(a)) {
      *aggregate = a;
      return true;
    }
  }
  return false;
}

const char* ToString(PenaltyKind penalty) {
  switch (penalty) {
    case PenaltyKind::kQuadratic:
      return "quadratic";
    case PenaltyKind::kQuartic:
      return "quartic";
  }
  return "unknown";
}

bool ParsePenaltyKind(const std::string& text, PenaltyKind* penalty) {
  for (PenaltyKind p : {PenaltyKind::kQuadratic, PenaltyKind::kQuartic}) {
    if (text == ToString(p)) {
      *penalty = p;
      return true;
    }
  }
  return false;
}

StatusOr<std::shared_ptr<ConstraintTerm>> ConstraintTerm::Create(const Scene& scene,
                                                                 ConstraintSpec spec) {
  const std::string where = "constraint: ";
  if (spec.surfaces.empty()) return InvalidArgumentError(where + "'surfaces' is empty");
  std::vector<bool> mask(scene.surfaces.size(), false);
  std::string names;
  for (int s : spec.surfaces) {
    if (s < 0 || static_cast<size_t>(s) >= scene.surfaces.size()) {
      return InvalidArgumentError(where + "surface index " + std::to_string(s) +
                                  " is out of range [0, " + std::to_string(scene.surfaces.size()) +
                                  ")");
    }
    if (mask[s]) {
      return InvalidArgumentError(where + "surface " + std::to_string(s) + " '" +
                                  scene.surfaces[s].name + "' is listed twice");
    }
    mask[s] = true;
    names += (names.empty() ? "" : "+") + scene.surfaces[s].name;
  }
  if (!spec.equal && !spec.min && !spec.max) {
    return InvalidArgumentError(where + names + ": needs 'equal', 'min' or 'max'");
  }
  if (spec.equal && (spec.min || spec.max)) {
    return InvalidArgumentError(where + names + ": 'equal' excludes 'min' and 'max'");
  }
  for (const auto& [key, target] :
       {std::pair<const char*, std::optional<double>>{"equal", spec.equal},
        {"min", spec.min},
        {"max", spec.max}}) {
    if (target && !(std::isfinite(*target) && *target >= 0.0)) {
      return InvalidArgumentError(where + names + ": '" + key + "' is " + FormatNumber(*target) +
                                  "; it must be finite and >= 0");
    }
  }
  if (spec.min && spec.max && *spec.min > *spec.max) {
    return InvalidArgumentError(where + names + ": 'min' " + FormatNumber(*spec.min) +
                                " exceeds 'max' " + FormatNumber(*spec.max));
  }
  if (!(std::isfinite(spec.weight) && spec.weight >= 0.0)) {
    return InvalidArgumentError(where + names + ": 'weight' is " + FormatNumber(spec.weight) +
                                "; it must be finite and >= 0");
  }
  std::string name =
      "constraint " + names + " " + ToString(spec.quantity) + " " + ToString(spec.aggregate);
  if (spec.equal) {
    name += " = " + FormatNumber(*spec.equal);
  } else if (spec.min && spec.max) {
    name += " in [" + FormatNumber(*spec.min) + ", " + FormatNumber(*spec.max) + "]";
  } else if (spec.min) {
    name += " >= " + FormatNumber(*spec.min);
  } else {
    name += " <= " + FormatNumber(*spec.max);
  }
  return std::shared_ptr<ConstraintTerm>(
      new ConstraintTerm(std::move(spec), std::move(mask), std::move(name)));
}

double ConstraintTerm::TargetScale() const {
  double scale = 0.0;
  for (const std::optional<double>& t : {spec_.equal, spec_.min, spec_.max}) {
    if (t) scale = std::max(scale, *t);
  }
  return scale > 0.0 ? scale : 1.0;
}

bool ConstraintTerm::Gather(const TermInput& input, std::vector<int>* leaves, Eigen::VectorXd* q,
                            Eigen::VectorXd* a) const {
  if (surface_mask_.size() != input.model.space().scene().surfaces.size()) return false;
  return Gather(Leaves{input.model.leaf_surface(), input.model.leaf_area_m2(),
                       input.state.illuminance_lux, input.state.radiosity_lm_per_m2},
                leaves, q, a);
}

bool ConstraintTerm::Gather(const Leaves& in, std::vector<int>* leaves, Eigen::VectorXd* q,
                            Eigen::VectorXd* a) const {
  const std::vector<int>& leaf_surface = in.surface;
  const Eigen::VectorXd& area = in.area_m2;
  const Eigen::VectorXd& values = spec_.quantity == ConstraintQuantity::kIlluminance
                                      ? in.illuminance_lux
                                      : in.radiosity_lm_per_m2;
  if (values.size() != area.size() || leaf_surface.size() != static_cast<size_t>(area.size())) {
    return false;
  }
  leaves->clear();
  for (size_t i = 0; i < leaf_surface.size(); ++i) {
    const int s = leaf_surface[i];
    if (s >= 0 && static_cast<size_t>(s) < surface_mask_.size() && surface_mask_[s]) {
      leaves->push_back(static_cast<int>(i));
    }
  }
  q->resize(leaves->size());
  a->resize(leaves->size());
  for (size_t k = 0; k < leaves->size(); ++k) {
    (*q)[k] = values[(*leaves)[k]];
    (*a)[k] = area[(*leaves)[k]];
  }
  return !leaves->empty() && a->sum() > 0.0;
}

double ConstraintTerm::Penalty(double v, double* dp_dv) const {
  double p = 0.0, dp = 0.0;
  const bool quartic = spec_.penalty == PenaltyKind::kQuartic;
  auto add = [&](double r, double dr_dv) {
    const double r2 = r * r;
    p += quartic ? r2 * r2 : r2;
    dp += (quartic ? 4.0 * r2 * r : 2.0 * r) * dr_dv;
  };
  if (spec_.equal) {
    const double n = Normaliser(*spec_.equal);
    add((v - *spec_.equal) / n, 1.0 / n);
  }
  if (spec_.min) {
    const double n = Normaliser(*spec_.min);
    const double r = (*spec_.min - v) / n;
    if (r > 0.0) add(r, -1.0 / n);
  }
  if (spec_.max) {
    const double n = Normaliser(*spec_.max);
    const double r = (v - *spec_.max) / n;
    if (r > 0.0) add(r, 1.0 / n);
  }
  if (dp_dv != nullptr) *dp_dv = dp;
  return p;
}

double ConstraintTerm::SignedViolation(double v) const {
  if (spec_.equal) return std::abs(v - *spec_.equal) / Normaliser(*spec_.equal);
  double worst = -std::numeric_limits<double>::infinity();
  if (spec_.min) worst = std::max(worst, (*spec_.min - v) / Normaliser(*spec_.min));
  if (spec_.max) worst = std::max(worst, (v - *spec_.max) / Normaliser(*spec_.max));
  return worst;
}

double ConstraintTerm::Aggregate(const Eigen::VectorXd& q, const Eigen::VectorXd& a,
                                 Eigen::VectorXd* dv_dq) const {
  switch (spec_.aggregate) {
    case ConstraintAggregate::kMin:
      return SmoothExtreme(q, a, -1.0, kSharpness / TargetScale(), 1.0, dv_dq);
    case ConstraintAggregate::kMax:
      return SmoothExtreme(q, a, 1.0, kSharpness / TargetScale(), 1.0, dv_dq);
    case ConstraintAggregate::kMean:
    case ConstraintAggregate::kEach:
      break;
  }
  const std::vector<bool> all(q.size(), true);
  return MaskedAreaMean(q, a, all, 1.0, dv_dq);
}

bool ConstraintTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  std::vector<int> leaves;
  Eigen::VectorXd q, a;
  if (!Gather(input, &leaves, &q, &a)) return false;
  Eigen::VectorXd df_dq = Eigen::VectorXd::Zero(q.size());
  double f = 0.0;
  if (spec_.aggregate == ConstraintAggregate::kEach) {
    const double total_area = a.sum();
    for (Eigen::Index k = 0; k < q.size(); ++k) {
      double dp = 0.0;
      const double share = a[k] / total_area;
      f += share * Penalty(q[k], &dp);
      df_dq[k] = spec_.weight * share * dp;
    }
    f *= spec_.weight;
  } else {
    Eigen::VectorXd dv_dq = Eigen::VectorXd::Zero(q.size());
    const double v = Aggregate(q, a, gradient != nullptr ? &dv_dq : nullptr);
    double dp = 0.0;
    f = spec_.weight * Penalty(v, &dp);
    df_dq = (spec_.weight * dp) * dv_dq;
  }
  *value = f;
  if (gradient != nullptr) {
    Eigen::VectorXd& target = spec_.quantity == ConstraintQuantity::kIlluminance
                                  ? gradient->d_illuminance
                                  : gradient->d_radiosity;
    if (target.size() != input.model.leaf_area_m2().size()) return false;
    for (size_t k = 0; k < leaves.size(); ++k) target[leaves[k]] += df_dq[k];
  }
  return std::isfinite(f);
}

template <typename Input>
double ConstraintTerm::OfGathered(const Input& input,
                                  double (ConstraintTerm::*of)(const Eigen::VectorXd&,
                                                               const Eigen::VectorXd&)
                                      const) const {
  std::vector<int> leaves;
  Eigen::VectorXd q, a;
  return Gather(input, &leaves, &q, &a) ? (this->*of)(q, a) : kNaN;
}

double ConstraintTerm::Violation(const TermInput& input) const {
  return OfGathered(input, &ConstraintTerm::WorstOf);
}
double ConstraintTerm::Violation(const Leaves& in) const {
  return OfGathered(in, &ConstraintTerm::WorstOf);
}
double ConstraintTerm::Achieved(const TermInput& input) const {
  return OfGathered(input, &ConstraintTerm::AchievedOf);
}
double ConstraintTerm::Achieved(const Leaves& in) const {
  return OfGathered(in, &ConstraintTerm::AchievedOf);
}

double ConstraintTerm::WorstOf(const Eigen::VectorXd& q, const Eigen::VectorXd& a) const {
  double worst = 0.0;
  if (spec_.aggregate == ConstraintAggregate::kEach) {
    for (Eigen::Index k = 0; k < q.size(); ++k) worst = std::max(worst, SignedViolation(q[k]));
  } else {
    worst = std::max(worst, SignedViolation(Aggregate(q, a, nullptr)));
  }
  return worst;
}

double ConstraintTerm::AchievedOf(const Eigen::VectorXd& q, const Eigen::VectorXd& a) const {
  if (spec_.aggregate != ConstraintAggregate::kEach) return Aggregate(q, a, nullptr);
  Eigen::Index worst = 0;
  double worst_violation = -std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < q.size(); ++k) {
    const double r = SignedViolation(q[k]);
    if (r > worst_violation) {
      worst_violation = r;
      worst = k;
    }
  }
  return q[worst];
}

// ---------------------------------------------------------------------------

bool BarrierTerm::Evaluate(const TermInput& input, double* value, TermGradient* gradient) const {
  const DesignSpace& space = input.model.space();
  const double log4 = 2.0 * std::log(2.0);
  double f = 0.0;
  for (int j = 0; j < space.size(); ++j) {
    if (space.variables()[space.variable_of_entry(j)].kind == VariableKind::kDirection) continue;
    const double u = input.x[j];
    if (!(u >= 0.0 && u <= 1.0)) return false;  // Also rejects NaN.
    f += -std::log(std::max(u, epsilon_)) - std::log(std::max(1.0 - u, epsilon_)) - log4;
    if (gradient != nullptr) {
      // Within ε of a bound the capped logarithm is constant.
      gradient->d_x[j] +=
          (u > epsilon_ ? -1.0 / u : 0.0) + (1.0 - u > epsilon_ ? 1.0 / (1.0 - u) : 0.0);
    }
  }
  *value = f;
  return std::isfinite(f);
}

}  // namespace radiopt
