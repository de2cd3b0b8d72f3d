// The objective library of goal-based lighting design (objective/): energy,
// perceptual pattern terms (brightness, non-uniformity, peripheral), the
// impressions built from them (clear, pleasant, private), design-goal
// penalties on surface groups and the barrier that keeps the design vector
// inside its bounds. Each is an ObjectiveTerm (terms.h); TermFunction and
// SumFunction turn them into Ceres FirstOrderFunctions over the design
// vector. Kawai, Painter & Cohen, "Radioptimization — Goal Based Rendering",
// SIGGRAPH 1993, §4; formulas as restated in docs/design.md "Objective library".
//
// Notation (per leaf element i of the model's fixed hierarchy): A_i area
// (m²), B_i photometric radiosity (lm/m²), H_i illuminance (lux), P_i
// Tumblin–Rushmeier brightness (brils, perception/brightness.h, computed
// over ALL leaves so that the whole room sets the adaptation), class(i) the
// SurfaceClass of the leaf's surface. All terms are minimised.
//
//   energy        Σ_lights Φ_l [lm]  (Φ_l/η_l [W] where the light has a
//                 luminous efficacy η_l)  +  Σ_emitting surfaces E_s A_s [lm]
//   brightness    −Σ_i A_i P_i / Σ_i A_i                            [brils]
//   non_uniform   −sqrt( Σ_w A_w (Pbar_w − P_w)² / Σ_w A_w + ε² )   [brils]
//                 over wall leaves w; Pbar_w = area-weighted mean P of the
//                 wall leaves that share an edge with w (P_w if none)
//   peripheral    mean_A P(horizontal leaves) − mean_A P(wall leaves) [brils]
//   impression    c_b brightness − c_n non_uniform + c_p peripheral
//   constraint    weight × p(r), r the normalised violation of a design goal
//   barrier       Σ_j [−log max(u_j, ε) − log max(1 − u_j, ε) − 2 log 2]
//
// Example (a desk goal, energy saving and a private impression):
//   std::vector<SurfaceClass> classes = ClassifySurfaces(scene);
//   ConstraintSpec desk;
//   desk.surfaces = {scene.FindSurface("DeskTop")};
//   desk.min = 500.0;  // lux, area-weighted mean
//   auto goal = ConstraintTerm::Create(scene, desk);
//   SumFunction f(model, {{std::make_shared<EnergyTerm>(), 1e-4},
//                         {*goal, 1.0},
//                         {std::make_shared<ImpressionTerm>("private",
//                              DefaultImpression("private"), classes), 1.0},
//                         {std::make_shared<BarrierTerm>(), 1e-4}});
//
// Units: as noted per term. Every value and partial is finite for finite,
// non-negative B and H (brightness floors black leaves, see brightness.h).
// Thread safety: terms are immutable after construction; Evaluate is const
// and reentrant.
#ifndef RADIOPT_OBJECTIVE_OBJECTIVE_TERMS_H_
#define RADIOPT_OBJECTIVE_OBJECTIVE_TERMS_H_

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/objective/terms.h"
#include "radiopt/perception/brightness.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// ---------------------------------------------------------------------------
// Surface classes.

// Walls carry the non-uniformity and the "peripheral" mode; horizontal
// (upward-facing) surfaces are the work planes and floors; everything else
// (ceilings, sloped surfaces) takes part only in brightness and adaptation.
enum class SurfaceClass { kWall, kHorizontal, kOther };
const char* ToString(SurfaceClass surface_class);  // "wall", "horizontal", "other".
bool ParseSurfaceClass(const std::string& text, SurfaceClass* surface_class);

// One class per scene surface from its area-weighted normal
// n = Σ_t A_t n_t / |Σ_t A_t n_t| (+Y up): |n_y| <= 0.3 (within 17.5° of
// vertical) -> wall, n_y >= 0.7 (within 45.6° of facing up) -> horizontal,
// else (ceilings, steep slopes, surfaces whose normals cancel) -> other.
// goals.json may override any entry before the terms are built.
std::vector<SurfaceClass> ClassifySurfaces(const Scene& scene);

// ---------------------------------------------------------------------------
// Per-leaf math (free functions on Eigen vectors, so that they can be tested
// without a lighting model). Every `d_*` output is ADDED to (it must be
// sized like the input; null skips the derivative).

// Area-weighted mean of `values` over the leaves with mask[i]:
//   m = Σ_{mask} A_i v_i / Σ_{mask} A_i,   ∂m/∂v_i = mask_i A_i / Σ_{mask} A,
// scaled by `scale` in the derivative (d_values += scale ∂m/∂v). Returns 0
// (and adds nothing) when no leaf is masked or their area is 0.
double MaskedAreaMean(const Eigen::VectorXd& values, const Eigen::VectorXd& area_m2,
                      const std::vector<bool>& mask, double scale, Eigen::VectorXd* d_values);

// The non-uniformity term on brightness P (brils):
//   f = −sqrt( Σ_w A_w (Pbar_w − P_w)² / Σ_w A_w + ε² ),
//   Pbar_w = Σ_{j∈N(w)} A_j P_j / Σ_{j∈N(w)} A_j,
// with w over the leaves with wall[w] and N(w) the wall leaves among
// neighbours[w] (w itself excluded); Pbar_w = P_w when N(w) is empty. ε
// (brils, > 0) keeps f differentiable where the walls are perfectly uniform;
// it biases f by at most ε. Without wall leaves f = −ε.
// d_brightness += scale ∂f/∂P.
double NonUniformity(const Eigen::VectorXd& brightness_brils, const Eigen::VectorXd& area_m2,
                     const std::vector<bool>& wall, const std::vector<std::vector<int>>& neighbours,
                     double epsilon_brils, double scale, Eigen::VectorXd* d_brightness);

// Smooth, area-weighted maximum (sign = +1) or minimum (sign = −1):
//   v = sign/k log( Σ_i w_i exp(sign k v_i) ),  w_i = A_i / Σ A,
//   ∂v/∂v_i = w_i exp(sign k (v_i − v)) (softmax weights, summing to 1),
// evaluated with the extreme value factored out (no overflow). v lies
// between the area-weighted mean and the true extreme, within
// ln(1/w_extreme)/k of the latter; area weights make it independent of how
// finely a surface is meshed. k > 0 in 1/(unit of v).
double SmoothExtreme(const Eigen::VectorXd& values, const Eigen::VectorXd& area_m2, double sign,
                     double sharpness, double scale, Eigen::VectorXd* d_values);

// ---------------------------------------------------------------------------
// Terms.

// f = Σ_lights Φ_l (lm; Φ_l/η_l in W where the light has
// luminous_efficacy_lm_per_w η_l) + Σ_surfaces E_s A_s (lm, E_s the
// photometric emitted exitance). Free variables (flux, emission) take their
// value from the design vector, the rest from the scene; direct partials
// only: ∂f/∂x_j = scale_j (1/η_l or 1) for a flux, scale_j A_s for an
// emission. Mixing watts and lumens in one sum is the user's choice (the
// paper's "energy" counts whatever the lights are rated in).
class EnergyTerm : public ObjectiveTerm {
 public:
  std::string name() const override { return "energy"; }
  bool NeedsLighting() const override { return false; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;
};

// How the perceptual terms treat the eye's adaptation a (brightness.h).
// Three modes, in order of precedence:
//  * frozen_adaptation set: every P_i = BrightnessBrils(B_i, *frozen) at
//    that adaptation (e.g. ComputeAdaptation of the initial design: the eye
//    stays adapted to the room as it was); value and gradient agree exactly.
//  * brightness.adaptation_varies = true (the default here): P at the
//    current adaptation, derivative with the chain rule through a; exact.
//  * brightness.adaptation_varies = false: the paper's "fixed adaptation"
//    derivative, P at the current adaptation but ∂a/∂B dropped. This is an
//    approximation of the gradient of the value actually computed, and
//    fails a numeric gradient check by the size of the dropped term (often
//    more than the gradient itself: a uniform brightening changes nothing);
//    line-search BFGS may stall on it. Offered for comparison with the paper.
struct PatternTermOptions {
  BrightnessOptions brightness = [] {
    BrightnessOptions options;
    options.adaptation_varies = true;
    return options;
  }();
  std::optional<AdaptationState> frozen_adaptation;
  // ε of the non-uniformity term, brils, > 0. 1e-3 brils is 0.3 % of the
  // 0.37 brils of any evenly lit room (brightness.h), so f is exact to
  // that much and its curvature at perfect uniformity is bounded by 1/ε.
  double non_uniform_epsilon_brils = 1e-3;
};

// f = −Σ_i A_i P_i / Σ_i A_i over all leaves (brils).
class BrightnessTerm : public ObjectiveTerm {
 public:
  explicit BrightnessTerm(const PatternTermOptions& options = {}) : options_(options) {}
  std::string name() const override { return "brightness"; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;

 private:
  PatternTermOptions options_;
};

// f = NonUniformity(P, A, wall leaves, model.leaf_neighbours(), ε) (brils).
// `classes` has one entry per scene surface (ClassifySurfaces).
class NonUniformTerm : public ObjectiveTerm {
 public:
  NonUniformTerm(std::vector<SurfaceClass> classes, const PatternTermOptions& options = {})
      : classes_(std::move(classes)), options_(options) {}
  std::string name() const override { return "non_uniform"; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;

 private:
  std::vector<SurfaceClass> classes_;
  PatternTermOptions options_;
};

// f = mean_A P(horizontal leaves) − mean_A P(wall leaves) (brils); a class
// without leaves contributes 0. Minimising it moves light onto the walls.
class PeripheralTerm : public ObjectiveTerm {
 public:
  PeripheralTerm(std::vector<SurfaceClass> classes, const PatternTermOptions& options = {})
      : classes_(std::move(classes)), options_(options) {}
  std::string name() const override { return "peripheral"; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;

 private:
  std::vector<SurfaceClass> classes_;
  PatternTermOptions options_;
};

// f = c_b f_brightness − c_n f_non_uniform + c_p f_peripheral.
// Positive c_b: brighter; positive c_n: more uniform walls; positive c_p:
// more light on the walls than on the horizontal surfaces.
struct ImpressionCoefficients {
  double brightness = 0.0;   // c_b
  double non_uniform = 0.0;  // c_n
  double peripheral = 0.0;   // c_p
};

// radiopt's defaults for "clear", "pleasant" and "private". Kawai et al.
// fitted them to Flynn's studies, but the values were lost from the
// paper's text; these follow only the DIRECTIONS of Flynn's findings:
//   clear    {c_b  1, c_n  1, c_p 0.2}: bright, uniform, a little peripheral
//   pleasant {c_b  0, c_n −1, c_p 1  }: non-uniform, peripheral, brightness neutral
//   private  {c_b −1, c_n −1, c_p 1  }: dim, non-uniform, peripheral
// goals.json may override every coefficient. Unknown names give all zeros;
// check IsImpressionName first.
ImpressionCoefficients DefaultImpression(const std::string& name);
bool IsImpressionName(const std::string& name);

class ImpressionTerm : public ObjectiveTerm {
 public:
  // `impression` names the term ("impression private").
  ImpressionTerm(std::string impression, const ImpressionCoefficients& coefficients,
                 std::vector<SurfaceClass> classes, const PatternTermOptions& options = {})
      : impression_(std::move(impression)),
        coefficients_(coefficients),
        classes_(std::move(classes)),
        options_(options) {}
  std::string name() const override { return "impression " + impression_; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;
  const ImpressionCoefficients& coefficients() const { return coefficients_; }

 private:
  std::string impression_;
  ImpressionCoefficients coefficients_;
  std::vector<SurfaceClass> classes_;
  PatternTermOptions options_;
};

// ---------------------------------------------------------------------------
// Design goals.

enum class ConstraintQuantity { kIlluminance, kRadiosity };
const char* ToString(ConstraintQuantity quantity);  // "illuminance", "radiosity".
bool ParseConstraintQuantity(const std::string& text, ConstraintQuantity* quantity);

enum class ConstraintAggregate { kMean, kEach, kMin, kMax };
const char* ToString(ConstraintAggregate aggregate);  // "mean", "each", "min", "max".
bool ParseConstraintAggregate(const std::string& text, ConstraintAggregate* aggregate);

enum class PenaltyKind { kQuadratic, kQuartic };
const char* ToString(PenaltyKind penalty);  // "quadratic", "quartic".
bool ParsePenaltyKind(const std::string& text, PenaltyKind* penalty);

struct ConstraintSpec {
  // Scene surface indices; their leaves form one group.
  std::vector<int> surfaces;
  ConstraintQuantity quantity = ConstraintQuantity::kIlluminance;
  ConstraintAggregate aggregate = ConstraintAggregate::kMean;
  // Targets in lux (illuminance) or lm/m² (radiosity), each >= 0: `equal`
  // alone, or `min` and/or `max` (both: a range, min <= max).
  std::optional<double> equal;
  std::optional<double> min;
  std::optional<double> max;
  // Multiplies the penalty, finite and >= 0.
  double weight = 1.0;
  PenaltyKind penalty = PenaltyKind::kQuadratic;
};

// A design goal as a penalty. The group's value v is, over the union of the
// surfaces' leaves (areas A_i, values q_i = H_i or B_i):
//   mean  v = Σ A_i q_i / Σ A_i
//   min   v = SmoothExtreme(q, A, −1, k),  max: SmoothExtreme(q, A, +1, k),
//         k = kSharpness / s, s the target scale (the largest target, or 1
//         when all targets are 0): the smooth extreme is within
//         s ln(1/w)/30 of the true one (w the extreme leaf's area share).
// Normalised violations (t̂ = t, or 1 for a target of 0):
//   equal  r = (v − t)/t̂;   min  r_lo = max(0, (lo − v)/lô);
//   max    r_hi = max(0, (v − hi)/hî)
// Penalty f = weight Σ_sides p(r), p(r) = r² (quadratic) or r⁴ (quartic);
// zero while an inequality holds. `each` applies the goal to every leaf:
//   f = weight Σ_i (A_i/ΣA) Σ_sides p(r_i).
class ConstraintTerm : public ObjectiveTerm {
 public:
  static constexpr double kSharpness = 30.0;

  // InvalidArgument naming the field: no surfaces, a surface index out of
  // range or repeated, no target, `equal` with `min`/`max`, a negative or
  // non-finite target, min > max, a negative or non-finite weight.
  static StatusOr<std::shared_ptr<ConstraintTerm>> Create(const Scene& scene, ConstraintSpec spec);

  // "constraint DeskTop illuminance mean >= 500".
  std::string name() const override { return name_; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;

  // Worst normalised violation (>= 0; |r| for equal; for `each` over all
  // leaves): for progress lines and the report's `satisfied` (0 = met).
  // NaN if the input does not fit the scene the term was built for.
  double Violation(const TermInput& input) const;
  // The aggregate value v (mean / smooth min / smooth max). For `each`:
  // the value of the leaf whose normalised violation (signed: negative
  // where the goal holds with slack) is largest, i.e. the leaf closest to
  // failing. NaN as above.
  double Achieved(const TermInput& input) const;

  // The same on any hierarchy's leaves (a fresh solve of the final design,
  // not the model's): per leaf its surface, area and photometric values.
  struct Leaves {
    const std::vector<int>& surface;
    const Eigen::VectorXd& area_m2;
    const Eigen::VectorXd& illuminance_lux;
    const Eigen::VectorXd& radiosity_lm_per_m2;
  };
  double Violation(const Leaves& leaves) const;
  double Achieved(const Leaves& leaves) const;

  const ConstraintSpec& spec() const { return spec_; }

 private:
  ConstraintTerm(ConstraintSpec spec, std::vector<bool> surface_mask, std::string name)
      : spec_(std::move(spec)), surface_mask_(std::move(surface_mask)), name_(std::move(name)) {}
  double TargetScale() const;
  // Per leaf value, leaf membership; false if the input does not fit.
  bool Gather(const TermInput& input, std::vector<int>* leaves, Eigen::VectorXd* q,
              Eigen::VectorXd* a) const;
  bool Gather(const Leaves& in, std::vector<int>* leaves, Eigen::VectorXd* q,
              Eigen::VectorXd* a) const;
  // Penalty (unweighted) of one value and its derivative d p/d v.
  double Penalty(double v, double* dp_dv) const;
  // Signed worst normalised violation of one value.
  double SignedViolation(double v) const;
  double Aggregate(const Eigen::VectorXd& q, const Eigen::VectorXd& a,
                   Eigen::VectorXd* dv_dq) const;
  // Violation and Achieved of gathered values, and either of an input
  // (NaN when it does not fit).
  double WorstOf(const Eigen::VectorXd& q, const Eigen::VectorXd& a) const;
  double AchievedOf(const Eigen::VectorXd& q, const Eigen::VectorXd& a) const;
  template <typename Input>
  double OfGathered(const Input& input,
                    double (ConstraintTerm::*of)(const Eigen::VectorXd&, const Eigen::VectorXd&)
                        const) const;

  ConstraintSpec spec_;
  std::vector<bool> surface_mask_;
  std::string name_;
};

// f = Σ_j [−log max(u_j, ε) − log max(1 − u_j, ε) − 2 log 2] over every
// scalar design entry u_j (direction blocks excluded): 0 at u = ½, growing
// without bound towards 0 and 1, and capped at −log ε − 2 log 2 ≈ 229
// within ε = 1e-100 of a bound (there its partial is 0), so that a design on
// its bound can still be evaluated and reported. The cap must sit far below
// any point the optimiser visits: a variable below it would feel no barrier
// and sink further (with ε = 1e-9 one reached 1e-77). Evaluate returns false when
// any u_j < 0 or > 1 (the optimiser's chart never proposes such a point; the
// check guards every other caller). Dimensionless; the caller sets its
// weight, which the optimiser lowers stage by stage (goals: 1e-4 → 1e-8).
// ∂f/∂u_j = −1/u_j + 1/(1 − u_j).
class BarrierTerm : public ObjectiveTerm {
 public:
  explicit BarrierTerm(double epsilon = 1e-100) : epsilon_(epsilon) {}
  std::string name() const override { return "barrier"; }
  bool NeedsLighting() const override { return false; }
  bool IsBoundBarrier() const override { return true; }
  bool Evaluate(const TermInput& input, double* value, TermGradient* gradient) const override;

 private:
  double epsilon_;
};

}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_OBJECTIVE_TERMS_H_
