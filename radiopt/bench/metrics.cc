#include "radiopt/bench/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radiopt {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

const SurfaceMeans* FindSurface(const std::vector<SurfaceMeans>& run, const std::string& name) {
  for (const SurfaceMeans& s : run) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

}  // namespace

double RelativeL1(const std::vector<ErrorTerm>& terms) {
  double num = 0.0, den = 0.0;
  for (const ErrorTerm& t : terms) {
    num += t.weight * std::abs(t.value - t.reference);
    den += t.weight * std::abs(t.reference);
  }
  return den > 0.0 ? num / den : kNan;
}

double SelfConvergedError(const std::vector<SurfaceMeans>& run,
                          const std::vector<SurfaceMeans>& reference) {
  std::map<std::string, double> by_name;
  for (const SurfaceMeans& s : reference) by_name[s.name] = s.radiosity_y;
  std::vector<ErrorTerm> terms;
  for (const SurfaceMeans& s : run) {
    const auto it = by_name.find(s.name);
    if (it != by_name.end()) terms.push_back({s.area_m2, s.radiosity_y, it->second});
  }
  return RelativeL1(terms);
}

double PeerError(const std::map<std::string, PeerPolygon>& peer,
                 const std::vector<SurfaceMeans>& run, PeerChannel channel) {
  static const double kY[3] = {0.2126, 0.7152, 0.0722};
  std::vector<ErrorTerm> terms;
  for (const SurfaceMeans& s : run) {
    const auto it = peer.find(s.name);
    if (it == peer.end()) continue;
    const PeerPolygon& p = it->second;
    switch (channel) {
      case PeerChannel::kRed:
      case PeerChannel::kGreen:
      case PeerChannel::kBlue: {
        const int c = static_cast<int>(channel);
        terms.push_back({p.area_m2, s.radiosity_rgb[c], p.radiosity_rgb[c]});
        break;
      }
      case PeerChannel::kRgbSummed:
        for (int c = 0; c < 3; ++c)
          terms.push_back({p.area_m2, s.radiosity_rgb[c], p.radiosity_rgb[c]});
        break;
      case PeerChannel::kY: {
        double y = 0.0, y_ref = 0.0;
        for (int c = 0; c < 3; ++c) {
          y += kY[c] * s.radiosity_rgb[c];
          y_ref += kY[c] * p.radiosity_rgb[c];
        }
        terms.push_back({p.area_m2, y, y_ref});
        break;
      }
    }
  }
  return RelativeL1(terms);
}

double UniformRadiosityError(const std::vector<SurfaceMeans>& run, double radiosity_lm_per_m2) {
  std::vector<ErrorTerm> terms;
  for (const SurfaceMeans& s : run)
    terms.push_back({s.area_m2, s.radiosity_y, radiosity_lm_per_m2});
  return RelativeL1(terms);
}

double MeanIlluminanceError(const std::vector<SurfaceMeans>& run, double illuminance_lux) {
  double area = 0.0, sum = 0.0;
  for (const SurfaceMeans& s : run) {
    area += s.area_m2;
    sum += s.area_m2 * s.illuminance_y;
  }
  return RelativeL1({{1.0, sum / area, illuminance_lux}});
}

double SurfaceIlluminanceError(const std::vector<SurfaceMeans>& run, const std::string& surface,
                               double illuminance_lux) {
  const SurfaceMeans* s = FindSurface(run, surface);
  return RelativeL1({{1.0, s ? s->illuminance_y : kNan, illuminance_lux}});
}

double ReceivedFluxError(const std::vector<SurfaceMeans>& run, const std::string& surface,
                         double min_lm, double max_lm) {
  const SurfaceMeans* s = FindSurface(run, surface);
  if (!s) return kNan;
  const double flux_lm = s->illuminance_y * s->area_m2;
  return std::abs(flux_lm - std::clamp(flux_lm, min_lm, max_lm)) / max_lm;
}

double MaxRelativeError(const Eigen::VectorXd& g, const Eigen::VectorXd& r) {
  const double floor = 1e-4 * r.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (int j = 0; j < g.size(); ++j) {
    const double scale = std::max({std::abs(g[j]), std::abs(r[j]), floor});
    if (scale > 0) worst = std::max(worst, std::abs(g[j] - r[j]) / scale);
  }
  return worst;
}

int FastestWithin(const std::vector<TimedError>& runs, double max_error) {
  int best = -1;
  for (size_t i = 0; i < runs.size(); ++i) {
    const TimedError& r = runs[i];
    if (!(r.error <= max_error) || std::isnan(r.total_s)) continue;
    if (best < 0 || r.total_s < runs[best].total_s) best = static_cast<int>(i);
  }
  return best;
}

PowerLawFit FitPowerLaw(const std::vector<double>& x, const std::vector<double>& y) {
  PowerLawFit fit;
  fit.exponent = fit.coefficient = std::numeric_limits<double>::quiet_NaN();
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!(x[i] > 0 && y[i] > 0 && std::isfinite(x[i]) && std::isfinite(y[i]))) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    n += 1;
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  fit.points = static_cast<int>(n);
  // Centred sums: the normal equations' determinant without cancellation.
  const double vxx = sxx - sx * sx / std::max(n, 1.0), vxy = sxy - sx * sy / std::max(n, 1.0);
  if (n < 2 || !(vxx > 1e-12 * std::max(1.0, sxx))) return fit;
  fit.ok = true;
  fit.exponent = vxy / vxx;
  fit.coefficient = std::exp((sy - fit.exponent * sx) / n);
  return fit;
}

}  // namespace radiopt
