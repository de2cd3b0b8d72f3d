#include "radiopt/perception/brightness.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "radiopt/base/format.h"

namespace radiopt {
namespace {

constexpr double kLn10 = 2.30258509299404568402;

// "Floored" is decided on the unfloored luminance so that B = 0, negative
// round-off and (defensively) NaN all take the zero-derivative branch.
inline bool IsAboveFloor(double radiosity_lm_per_m2, double floor_lambert) {
  return kLambertPerLmPerM2 * radiosity_lm_per_m2 > floor_lambert;
}

inline double Log10FlooredLuminance(double radiosity_lm_per_m2, double floor_lambert) {
  return std::log10(std::max(kLambertPerLmPerM2 * radiosity_lm_per_m2, floor_lambert));
}

// 10^beta × L^alpha evaluated as one exponential: 10^beta alone overflows or
// underflows long before the product does (beta is quadratic in w).
inline double BrightnessFromLog10Luminance(double log10_luminance, double alpha, double beta) {
  return std::exp(kLn10 * (beta + alpha * log10_luminance));
}

Status CheckSameSize(const char* what, Eigen::Index size, Eigen::Index radiosity_size) {
  if (size == radiosity_size) return OkStatus();
  return InvalidArgumentError(std::string("perception: ") + what + " has " + std::to_string(size) +
                              " elements but radiosity_lm_per_m2 has " +
                              std::to_string(radiosity_size));
}

// One validating pass over the elements: Σ A_i log10 L_i and Σ A_i, handing
// each element's log10 L_i to `sink` so that ComputeBrightness need not take
// the logarithm twice.
template <typename Sink>
StatusOr<AdaptationState> AccumulateAdaptation(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessOptions& options,
    Sink&& sink) {
  RADIOPT_RETURN_IF_ERROR(ValidateBrightnessOptions(options));
  const Eigen::Index n = radiosity_lm_per_m2.size();
  RADIOPT_RETURN_IF_ERROR(CheckSameSize("area_m2", area_m2.size(), n));
  if (n == 0) return InvalidArgumentError("perception: no elements (radiosity_lm_per_m2 is empty)");
  const double floor_lambert = options.min_luminance_lambert;
  double weighted_log10_sum = 0.0;
  double total_area_m2 = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double b = radiosity_lm_per_m2[i];
    const double area = area_m2[i];
    if (!std::isfinite(b)) {
      return InvalidArgumentError("perception: radiosity_lm_per_m2[" + std::to_string(i) +
                                  "] = " + FormatNumber(b) + " is not finite");
    }
    if (!std::isfinite(area) || area < 0.0) {
      return InvalidArgumentError("perception: area_m2[" + std::to_string(i) +
                                  "] = " + FormatNumber(area) + " must be finite and >= 0");
    }
    const double log10_luminance = Log10FlooredLuminance(b, floor_lambert);
    sink(i, log10_luminance);
    weighted_log10_sum += area * log10_luminance;
    total_area_m2 += area;
  }
  if (!(total_area_m2 > 0.0) || !std::isfinite(total_area_m2)) {
    return InvalidArgumentError("perception: total area of the " + std::to_string(n) +
                                " elements is " + FormatNumber(total_area_m2) +
                                " m²; it must be finite and > 0");
  }
  const double a = weighted_log10_sum / total_area_m2;
  AdaptationState state = AdaptationFromLog10WhiteLuminance(a + kWhiteAdaptationOffsetLog10);
  // Keep a as summed rather than (a + 0.84) - 0.84, which rounds.
  state.mean_log10_luminance_lambert = a;
  state.total_area_m2 = total_area_m2;
  return state;
}

}  // namespace

Status ValidateBrightnessOptions(const BrightnessOptions& options) {
  if (!std::isfinite(options.min_luminance_lambert) || !(options.min_luminance_lambert > 0.0)) {
    return InvalidArgumentError("perception: BrightnessOptions::min_luminance_lambert = " +
                                FormatNumber(options.min_luminance_lambert) +
                                " must be finite and > 0 (it is the floor before log10)");
  }
  return OkStatus();
}

std::string AdaptationState::ToString() const {
  std::ostringstream os;
  os.precision(6);
  os << "a=" << mean_log10_luminance_lambert << " log10_Lw=" << log10_white_luminance_lambert
     << " alpha=" << alpha << " beta=" << beta << " area=" << total_area_m2 << " m²";
  return os.str();
}

AdaptationState AdaptationFromLog10WhiteLuminance(double log10_white_luminance_lambert) {
  const double w = log10_white_luminance_lambert;
  AdaptationState state;
  state.mean_log10_luminance_lambert = w - kWhiteAdaptationOffsetLog10;
  state.log10_white_luminance_lambert = w;
  state.alpha = 0.4 * w + 2.92;
  state.beta = -0.4 * w * w - 2.584 * w + 2.0208;
  return state;
}

StatusOr<AdaptationState> ComputeAdaptation(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessOptions& options) {
  return AccumulateAdaptation(radiosity_lm_per_m2, area_m2, options, [](Eigen::Index, double) {});
}

double FlooredLuminanceLambert(double radiosity_lm_per_m2, const BrightnessOptions& options) {
  return std::max(kLambertPerLmPerM2 * radiosity_lm_per_m2, options.min_luminance_lambert);
}

double BrightnessBrils(double radiosity_lm_per_m2, const AdaptationState& adaptation,
                       const BrightnessOptions& options) {
  return BrightnessFromLog10Luminance(
      Log10FlooredLuminance(radiosity_lm_per_m2, options.min_luminance_lambert), adaptation.alpha,
      adaptation.beta);
}

double BrightnessDerivativeAtFixedAdaptation(double radiosity_lm_per_m2,
                                             const AdaptationState& adaptation,
                                             const BrightnessOptions& options) {
  if (!IsAboveFloor(radiosity_lm_per_m2, options.min_luminance_lambert)) return 0.0;
  return adaptation.alpha * BrightnessBrils(radiosity_lm_per_m2, adaptation, options) /
         radiosity_lm_per_m2;
}

Status ComputeBrightness(const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
                         const Eigen::Ref<const Eigen::VectorXd>& area_m2,
                         const BrightnessOptions& options, BrightnessResult* result) {
  Eigen::VectorXd& p = result->brightness_brils;
  p.resize(radiosity_lm_per_m2.size());
  // The output doubles as scratch for log10 L_i until alpha and beta are known.
  StatusOr<AdaptationState> adaptation = AccumulateAdaptation(
      radiosity_lm_per_m2, area_m2, options,
      [&p](Eigen::Index i, double log10_luminance) { p[i] = log10_luminance; });
  if (!adaptation.ok()) return adaptation.status();
  const double alpha = adaptation->alpha;
  const double beta = adaptation->beta;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    p[i] = BrightnessFromLog10Luminance(p[i], alpha, beta);
  }
  result->adaptation = *adaptation;
  result->options = options;
  return OkStatus();
}

StatusOr<BrightnessResult> ComputeBrightness(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessOptions& options) {
  BrightnessResult result;
  RADIOPT_RETURN_IF_ERROR(ComputeBrightness(radiosity_lm_per_m2, area_m2, options, &result));
  return result;
}

Status BrightnessGradientToRadiosity(const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
                                     const Eigen::Ref<const Eigen::VectorXd>& area_m2,
                                     const BrightnessResult& brightness,
                                     const Eigen::Ref<const Eigen::VectorXd>& df_dbrightness,
                                     Eigen::VectorXd* df_dradiosity) {
  const Eigen::Index n = radiosity_lm_per_m2.size();
  RADIOPT_RETURN_IF_ERROR(CheckSameSize("area_m2", area_m2.size(), n));
  RADIOPT_RETURN_IF_ERROR(
      CheckSameSize("brightness.brightness_brils", brightness.brightness_brils.size(), n));
  RADIOPT_RETURN_IF_ERROR(CheckSameSize("df_dbrightness", df_dbrightness.size(), n));
  const AdaptationState& adaptation = brightness.adaptation;
  if (!std::isfinite(adaptation.alpha) || !std::isfinite(adaptation.total_area_m2)) {
    return FailedPreconditionError(
        "perception: BrightnessGradientToRadiosity needs a BrightnessResult from "
        "ComputeBrightness (its adaptation is " +
        adaptation.ToString() + ")");
  }
  const double floor_lambert = brightness.options.min_luminance_lambert;
  const double alpha = adaptation.alpha;
  const Eigen::VectorXd& p = brightness.brightness_brils;
  df_dradiosity->resize(n);
  Eigen::VectorXd& out = *df_dradiosity;

  // Σ_i g_i dP_i/da, with the ln10 of dP_i/da left out because it cancels
  // against the 1/ln10 of da/dB_j.
  double adaptation_term_per_m2 = 0.0;
  if (brightness.options.adaptation_varies) {
    const double w = adaptation.log10_white_luminance_lambert;
    const double offset = -0.8 * w - 2.584;
    double s = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      s += df_dbrightness[i] * p[i] *
           (0.4 * Log10FlooredLuminance(radiosity_lm_per_m2[i], floor_lambert) + offset);
    }
    adaptation_term_per_m2 = s / adaptation.total_area_m2;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const double b = radiosity_lm_per_m2[j];
    out[j] = IsAboveFloor(b, floor_lambert)
                 ? (df_dbrightness[j] * alpha * p[j] + adaptation_term_per_m2 * area_m2[j]) / b
                 : 0.0;
  }
  return OkStatus();
}

StatusOr<Eigen::VectorXd> BrightnessGradientToRadiosity(
    const Eigen::Ref<const Eigen::VectorXd>& radiosity_lm_per_m2,
    const Eigen::Ref<const Eigen::VectorXd>& area_m2, const BrightnessResult& brightness,
    const Eigen::Ref<const Eigen::VectorXd>& df_dbrightness) {
  Eigen::VectorXd out;
  RADIOPT_RETURN_IF_ERROR(BrightnessGradientToRadiosity(radiosity_lm_per_m2, area_m2, brightness,
                                                        df_dbrightness, &out));
  return out;
}

}  // namespace radiopt
