// Luminance -> subjective brightness (brils) in object space: the
// perception/ stage (solve/ -> perception/ -> objective/).
//
// Tumblin & Rushmeier, "Tone Reproduction for Realistic Images", IEEE CG&A
// 13(6), 1993, fitted Stevens' brightness data with a family of power laws,
// one per adaptation level; Kawai, Painter & Cohen, "Radioptimization — Goal
// Based Rendering", SIGGRAPH 1993, §4.1, apply it per element in object
// space (view independent: every element adapts the eye in proportion to
// its area). With B_i the photometric radiosity (Y) of element i in lm/m²
// and A_i its area in m² (docs/design.md "Perception"):
//
//   L_i          = max(1e-4 B_i, L_min)                 [lamberts]
//                  (L = B/π cd/m² for a diffuse element, 1 lambert = 1e4/π cd/m²)
//   a            = Σ_i A_i log10(L_i) / Σ_i A_i          (area-weighted log mean)
//   w            = log10(L_w) = a + 0.84                 (white adapting luminance)
//   alpha        = 0.4 w + 2.92
//   beta         = -0.4 w² - 2.584 w + 2.0208
//   P_i          = 10^beta × L_i^alpha                   [brils]
//
// Derivatives (the paper offers both; BrightnessOptions::adaptation_varies):
//   fixed adaptation:  dP_i/dB_j = δ_ij alpha P_i / B_i
//   varying:           dP_i/dB_j = δ_ij alpha P_i / B_i + dP_i/da × da/dB_j,
//                      dP_i/da  = ln10 P_i (0.4 log10 L_i - 0.8 w - 2.584),
//                      da/dB_j  = A_j / (Σ A × ln10 × B_j).
// Both vanish for a floored element (1e-4 B_j <= L_min): its L_j does not
// move with B_j. Floored elements still take part in the adaptation (with
// log10 L_min) and their brightness still depends on a.
//
// Properties worth knowing (each is a unit test):
//  * In a uniform room (every B_i = B), log10 P = beta + alpha (w - 0.84)
//    = -0.432 for every B: the model maps any evenly lit room to 0.37 brils.
//    With adaptation varying, scaling all radiosities by one factor changes
//    log10 P_i by 0.4 (log10 L_i - a) per decade: only contrast with the
//    area-weighted log mean makes an element look brighter.
//  * alpha <= 0 when w <= -7.3 (L_w <= 5e-8 lambert, i.e. an area-weighted
//    log-mean radiosity below 7e-5 lm/m², far darker than the Stevens data
//    the fit came from): there brightness no longer increases with
//    luminance. The formulas are evaluated as stated; values stay finite.
//  * Everything stays finite for B = 0 and for any radiosity in 1e-6..1e7
//    lm/m² (and far beyond): P_i is evaluated as exp(ln10 (beta + alpha
//    log10 L_i)), which at worst underflows to 0.
//
// Example (F = f_brightness = -Σ A_i P_i / Σ A_i, as in objective/):
//   Eigen::VectorXd radiosity_lm_per_m2 = ...;  // Y channel, one per element
//   Eigen::VectorXd area_m2 = ...;
//   BrightnessOptions options;                  // adaptation held fixed
//   StatusOr<BrightnessResult> p = ComputeBrightness(radiosity_lm_per_m2, area_m2, options);
//   if (!p.ok()) return p.status();
//   double f = -area_m2.dot(p->brightness_brils) / area_m2.sum();
//   Eigen::VectorXd df_dp = -area_m2 / area_m2.sum();
//   StatusOr<Eigen::VectorXd> df_db =
//       BrightnessGradientToRadiosity(radiosity_lm_per_m2, area_m2, *p, df_dp);
// For a room lit evenly at 100 lm/m²: L = 0.01 lambert, a = -2, w = -1.16,
// alpha = 2.456, beta = 4.48, P = 10^-0.432 = 0.370 brils.
//
// std::vector<double> data: pass Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()).
//
// Units: radiosity (exitance) in lm/m² (equal to lux for the illuminance of
// a white Lambertian surface), areas in m², luminance in lamberts,
// brightness in brils. All arithmetic in double.
// Allocation: none beyond the output vectors; the overloads that take an
// output pointer reuse its storage when it already has the right size.
// Thread safety: all functions are pure; concurrent calls on distinct
// outputs are safe.
#ifndef RADIOPT_PERCEPTION_BRIGHTNESS_H_
#define RADIOPT_PERCEPTION_BRIGHTNESS_H_

#include <Eigen/Core>
#include <limits>
#include <string>

#include "radiopt/base/status.h"

namespace radiopt {

// Lamberts per lm/m² of a diffuse element's exitance: (B/π) / (1e4/π).
inline constexpr double kLambertPerLmPerM2 = 1e-4;
// log10(L_w) - a: the white adapting luminance sits 0.84 decades (a factor
// of 6.9) above the area-weighted log-mean luminance.
inline constexpr double kWhiteAdaptationOffsetLog10 = 0.84;

struct BrightnessOptions {
  // Floor applied to every element's luminance before taking logarithms,
  // in lamberts; must be finite and > 0. The default 1e-12 lambert
  // corresponds to 1e-8 lm/m², two decades below the darkest radiosity
  // radiopt is specified for (1e-6 lm/m²), so it only ever catches black
  // elements (B = 0) and round-off (B slightly negative). A black element
  // then counts in the adaptation as log10 L = -12; its brightness is
  // 10^beta × L_min^alpha (finite, tiny for normal adaptation) and its
  // derivatives are 0.
  double min_luminance_lambert = 1e-12;
  // false: derivatives hold the adaptation level a fixed (each element's
  // brightness depends only on its own radiosity). true: they include the
  // chain rule through a, so brightening one element also darkens the rest
  // by raising the adaptation. The values P_i do not depend on this flag.
  bool adaptation_varies = false;
};

// InvalidArgument naming the field, its value and the rule when `options`
// is unusable; OK otherwise.
Status ValidateBrightnessOptions(const BrightnessOptions& options);

// The adaptation of the eye to a room. Fields are NaN until computed.
struct AdaptationState {
  // a = Σ A_i log10 L_i / Σ A_i, L in lamberts.
  double mean_log10_luminance_lambert = std::numeric_limits<double>::quiet_NaN();
  // w = log10 L_w = a + 0.84.
  double log10_white_luminance_lambert = std::numeric_limits<double>::quiet_NaN();
  // Exponent of the power law: 0.4 w + 2.92.
  double alpha = std::numeric_limits<double>::quiet_NaN();
  // log10 of the brightness of a 1-lambert element: -0.4 w² - 2.584 w + 2.0208.
  double beta = std::numeric_limits<double>::quiet_NaN();
  // Σ A_i, m² (the denominator of a; the varying-adaptation chain rule needs it).
  double total_area_m2 = std::numeric_limits<double>::quiet_NaN();

  // "a=-2 log10_Lw=-1.16 alpha=2.456 beta=4.48 area=12 m²".
  std::string ToString() const;
};

// alpha and beta for a given white adapting luminance w = log10 L_w
// (lamberts); mean_log10_luminance_lambert = w - 0.84, total_area_m2 stays
// NaN. Use it to evaluate brightness at an adaptation chosen by hand.
AdaptationState AdaptationFromLog10WhiteLuminance(double log10_white_luminance_lambert);

// The area-weighted adaptation of a room. Errors (InvalidArgument, naming
// the array and element): sizes differ or are 0, a radiosity that is not
// finite, an area that is negative or not finite, a total area that is not
// > 0, or bad options. Radiosities <= L_min / 1e-4 (including negative
// round-off) are floored, not rejected.
StatusOr<AdaptationState> ComputeAdaptation(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessOptions& options = {});

// Floored luminance of one element, lamberts: max(1e-4 B, L_min).
double FlooredLuminanceLambert(double radiosity_lm_per_m2, const BrightnessOptions& options = {});

// Brightness of one element at a given adaptation, brils:
// 10^beta × FlooredLuminanceLambert(B)^alpha.
double BrightnessBrils(double radiosity_lm_per_m2, const AdaptationState& adaptation,
                       const BrightnessOptions& options = {});

// dP/dB of one element at fixed adaptation, brils per lm/m²:
// alpha P / B, or exactly 0 when the element is floored (so never NaN,
// including at B = 0).
double BrightnessDerivativeAtFixedAdaptation(double radiosity_lm_per_m2,
                                             const AdaptationState& adaptation,
                                             const BrightnessOptions& options = {});

// Brightness of every element and the adaptation it was computed at.
struct BrightnessResult {
  Eigen::VectorXd brightness_brils;  // P_i, one per element.
  AdaptationState adaptation;
  // The options used; BrightnessGradientToRadiosity reads them so that the
  // floor and the adaptation mode of the derivative match the values.
  BrightnessOptions options;
};

// P_i for every element (errors as ComputeAdaptation).
StatusOr<BrightnessResult> ComputeBrightness(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessOptions& options = {});
// As above into `*result` (not null), reusing its storage; on error
// *result is unspecified.
Status ComputeBrightness(const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
                         const Eigen::Ref<const Eigen::VectorXd>& area_m2,
                         const BrightnessOptions& options, BrightnessResult* result);

// Vector-Jacobian product: given g = dF/dP (one entry per element) for some
// objective F, returns dF/dB_j = Σ_i g_i dP_i/dB_j (per lm/m²), with the
// derivative chosen by brightness.options.adaptation_varies:
//   fixed:    dF/dB_j = g_j alpha P_j / B_j
//   varying:  dF/dB_j = (g_j alpha P_j + S A_j / Σ A) / B_j,
//             S = Σ_i g_i P_i (0.4 log10 L_i - 0.8 w - 2.584),
// and 0 for floored j in both cases. O(n), no dense Jacobian.
// `radiosity_lm_per_m2` and `area_m2` must be the arrays `brightness` was
// computed from (sizes are checked, values are not). Errors:
// InvalidArgument when the sizes of the four arrays differ,
// FailedPrecondition when `brightness` did not come from ComputeBrightness.
// A non-finite g gives a non-finite result; finite inputs always give a
// finite one.
StatusOr<Eigen::VectorXd> BrightnessGradientToRadiosity(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessResult& brightness,
    const Eigen::Ref<const Eigen::VectorXd>& df_dbrightness);
// As above into `*df_dradiosity` (not null), reusing its storage.
Status BrightnessGradientToRadiosity(const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
                                     const Eigen::Ref<const Eigen::VectorXd>& area_m2,
                                     const BrightnessResult& brightness,
                                     const Eigen::Ref<const Eigen::VectorXd>& df_dbrightness,
                                     Eigen::VectorXd* df_dradiosity);

}  // namespace radiopt

#endif  // RADIOPT_PERCEPTION_BRIGHTNESS_H_
