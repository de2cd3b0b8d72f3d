#include "radiopt/photometry/photometric_table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace radiopt {
namespace {

constexpr double kDegToRad = kPi / 180.0;
// Angles in files are written with a few decimals; two angles closer than
// this are the same angle.
constexpr double kAngleToleranceDeg = 1e-6;

bool SameAngle(double a, double b) { return std::abs(a - b) <= kAngleToleranceDeg; }

// Maps an angle of the full circle [0, 360] to the stored range.
double FoldDeg(PhotometricSymmetry symmetry, double c) {
  switch (symmetry) {
    case PhotometricSymmetry::kNone:
    case PhotometricSymmetry::kAxial:
      return c;
    case PhotometricSymmetry::kAboutC0C180:
      return c <= 180.0 ? c : 360.0 - c;
    case PhotometricSymmetry::kAboutC90C270:
      if (c < 90.0) return 180.0 - c;
      if (c > 270.0) return 540.0 - c;
      return c;
    case PhotometricSymmetry::kQuadrants: {
      const double half = c <= 180.0 ? c : 360.0 - c;
      return half <= 90.0 ? half : 180.0 - half;
    }
  }
  return c;
}

// ∫_a^b I(γ) sin γ dγ for I linear from ia at a to ib at b (radians).
double LinearTimesSinIntegral(double a, double b, double ia, double ib) {
  const double h = b - a;
  if (h <= 0.0) return 0.0;
  return ia * (std::cos(a) - std::cos(b)) +
         (ib - ia) / h * (std::sin(b) - std::sin(a) - h * std::cos(b));
}

// Index i with v[i] <= x < v[i+1] (clamped to [0, size-2]); v ascending, size >= 2.
size_t Bracket(const std::vector<double>& v, double x) {
  const auto it = std::upper_bound(v.begin(), v.end(), x);
  const size_t upper = static_cast<size_t>(it - v.begin());
  if (upper == 0) return 0;
  return std::min(upper - 1, v.size() - 2);
}

}  // namespace

const char* ToString(PhotometricSymmetry symmetry) {
  switch (symmetry) {
    case PhotometricSymmetry::kNone:
      return "none";
    case PhotometricSymmetry::kAxial:
      return "axial";
    case PhotometricSymmetry::kAboutC0C180:
      return "about the C0-C180 plane";
    case PhotometricSymmetry::kAboutC90C270:
      return "about the C90-C270 plane";
    case PhotometricSymmetry::kQuadrants:
      return "quadrants (C0-C180 and C90-C270 planes)";
  }
  return "?";
}

void StoredCRangeDeg(PhotometricSymmetry symmetry, double* first_deg, double* last_deg) {
  switch (symmetry) {
    case PhotometricSymmetry::kNone:
      *first_deg = 0.0, *last_deg = 360.0;
      return;
    case PhotometricSymmetry::kAxial:
      *first_deg = 0.0, *last_deg = 0.0;
      return;
    case PhotometricSymmetry::kAboutC0C180:
      *first_deg = 0.0, *last_deg = 180.0;
      return;
    case PhotometricSymmetry::kAboutC90C270:
      *first_deg = 90.0, *last_deg = 270.0;
      return;
    case PhotometricSymmetry::kQuadrants:
      *first_deg = 0.0, *last_deg = 90.0;
      return;
  }
}

double TiltTable::Factor(double tilt_deg) const {
  if (angle_deg.empty()) return 1.0;
  if (tilt_deg <= angle_deg.front()) return factor.front();
  if (tilt_deg >= angle_deg.back()) return factor.back();
  const size_t i = Bracket(angle_deg, tilt_deg);
  const double span = angle_deg[i + 1] - angle_deg[i];
  const double t = span > 0.0 ? (tilt_deg - angle_deg[i]) / span : 0.0;
  return (1.0 - t) * factor[i] + t * factor[i + 1];
}

Status PhotometricTable::SetFromStoredPlanes(PhotometricSymmetry stored_symmetry,
                                             const std::vector<double>& stored_c_deg,
                                             const std::vector<double>& stored_gamma_deg,
                                             const std::vector<double>& values_cd) {
  auto error = [&](const std::string& what) { return InvalidArgumentError(source + ": " + what); };
  // Candela values near DBL_MAX pass the number parser, but their integral
  // overflows: refuse the file rather than keep an infinite flux.
  auto set_flux = [&]() -> Status {
    flux_lm = IntegrateFluxLm();
    if (std::isfinite(flux_lm)) return OkStatus();
    flux_lm = 0.0;
    return error("the intensities are too large: their integrated flux is not finite");
  };
  const size_t nc = stored_c_deg.size(), ng = stored_gamma_deg.size();
  if (ng < 2) return error("needs at least 2 vertical (gamma) angles, has " + std::to_string(ng));
  if (nc < 1) return error("has no horizontal (C) angles");
  if (values_cd.size() != nc * ng) return error("intensity count does not match the angles");
  for (size_t i = 0; i < ng; ++i) {
    if (!(stored_gamma_deg[i] >= 0.0 && stored_gamma_deg[i] <= 180.0))
      return error("vertical angle " + std::to_string(stored_gamma_deg[i]) +
                   " is outside [0, 180]");
    if (i > 0 && !(stored_gamma_deg[i] > stored_gamma_deg[i - 1]))
      return error("vertical angles must increase (angle " + std::to_string(i + 1) + ")");
  }
  for (size_t i = 1; i < nc; ++i) {
    if (!(stored_c_deg[i] > stored_c_deg[i - 1]))
      return error("horizontal angles must increase (angle " + std::to_string(i + 1) + ")");
  }
  symmetry = stored_symmetry;
  gamma_deg = stored_gamma_deg;
  if (symmetry == PhotometricSymmetry::kAxial) {
    if (nc != 1) return error("axial symmetry stores one plane, not " + std::to_string(nc));
    c_deg = {0.0};
    intensity_cd = values_cd;
    return set_flux();
  }
  double first = 0, last = 0;
  StoredCRangeDeg(symmetry, &first, &last);
  std::ostringstream range;
  range << "symmetry " << ToString(symmetry) << " stores C from " << first << " to " << last
        << " degrees, the file has " << stored_c_deg.front() << " to " << stored_c_deg.back();
  const bool last_ok = symmetry == PhotometricSymmetry::kNone
                           ? (nc >= 2 && stored_c_deg.back() <= last + kAngleToleranceDeg)
                           : SameAngle(stored_c_deg.back(), last);
  if (!SameAngle(stored_c_deg.front(), first) || !last_ok) return error(range.str());

  // The images of every stored angle under the symmetry's mirrors, each with
  // the stored plane it copies.
  std::vector<std::pair<double, size_t>> planes;
  for (size_t i = 0; i < nc; ++i) {
    const double s = stored_c_deg[i];
    for (const double image : {s, 360.0 - s, 180.0 - s, 180.0 + s, 540.0 - s}) {
      if (image < -kAngleToleranceDeg || image > 360.0 + kAngleToleranceDeg) continue;
      if (!SameAngle(FoldDeg(symmetry, image), s)) continue;
      planes.emplace_back(std::clamp(image, 0.0, 360.0), i);
    }
  }
  if (symmetry == PhotometricSymmetry::kNone && !SameAngle(stored_c_deg.back(), 360.0))
    planes.emplace_back(360.0, 0);  // Close the circle with plane 0.
  std::sort(planes.begin(), planes.end());
  c_deg.clear();
  intensity_cd.clear();
  for (const auto& [angle, stored] : planes) {
    if (!c_deg.empty() && SameAngle(angle, c_deg.back())) continue;
    c_deg.push_back(angle);
    intensity_cd.insert(intensity_cd.end(), values_cd.begin() + stored * ng,
                        values_cd.begin() + (stored + 1) * ng);
  }
  return set_flux();
}

double PhotometricTable::IntensityCd(double c, double gamma) const {
  return IntensityCd(c, gamma, nullptr, nullptr);
}

double PhotometricTable::IntensityCd(double c, double gamma, double* d_dc, double* d_dgamma) const {
  if (d_dc) *d_dc = 0.0;
  if (d_dgamma) *d_dgamma = 0.0;
  const size_t ng = gamma_deg.size();
  if (ng < 2 || c_deg.empty() || !std::isfinite(c) || !std::isfinite(gamma)) return 0.0;
  if (gamma < gamma_deg.front() - kAngleToleranceDeg ||
      gamma > gamma_deg.back() + kAngleToleranceDeg)
    return 0.0;
  const size_t ig = Bracket(gamma_deg, gamma);
  const double g_span = gamma_deg[ig + 1] - gamma_deg[ig];
  const double u = std::clamp((gamma - gamma_deg[ig]) / g_span, 0.0, 1.0);
  auto along_gamma = [&](size_t plane, double* slope) {
    const double* row = &intensity_cd[plane * ng];
    *slope = (row[ig + 1] - row[ig]) / g_span;
    return (1.0 - u) * row[ig] + u * row[ig + 1];
  };
  double slope0 = 0.0;
  const double i0 = along_gamma(0, &slope0);
  if (c_deg.size() == 1) {
    if (d_dgamma) *d_dgamma = slope0;
    return i0;
  }
  double wrapped = std::fmod(c, 360.0);
  if (wrapped < 0.0) wrapped += 360.0;
  const size_t ic = Bracket(c_deg, wrapped);
  const double c_span = c_deg[ic + 1] - c_deg[ic];
  const double t = std::clamp((wrapped - c_deg[ic]) / c_span, 0.0, 1.0);
  double slope_a = 0.0, slope_b = 0.0;
  const double ia = along_gamma(ic, &slope_a);
  const double ib = along_gamma(ic + 1, &slope_b);
  if (d_dc) *d_dc = (ib - ia) / c_span;
  if (d_dgamma) *d_dgamma = (1.0 - t) * slope_a + t * slope_b;
  return (1.0 - t) * ia + t * ib;
}

double PhotometricTable::IntensityCd(const Vec3& local) const {
  double c = 0.0, gamma = 0.0;
  LocalDirectionToCGammaDeg(local, &c, &gamma);
  return IntensityCd(c, gamma);
}

double PhotometricTable::MaxIntensityCd() const {
  return intensity_cd.empty() ? 0.0 : *std::max_element(intensity_cd.begin(), intensity_cd.end());
}

double PhotometricTable::IntegrateFluxLm() const {
  const size_t ng = gamma_deg.size();
  if (ng < 2 || c_deg.empty()) return 0.0;
  auto plane_integral = [&](size_t plane) {
    double sum = 0.0;
    for (size_t i = 0; i + 1 < ng; ++i)
      sum += LinearTimesSinIntegral(gamma_deg[i] * kDegToRad, gamma_deg[i + 1] * kDegToRad,
                                    intensity_cd[plane * ng + i], intensity_cd[plane * ng + i + 1]);
    return sum;
  };
  if (c_deg.size() == 1) return 2.0 * kPi * plane_integral(0);
  double flux = 0.0, previous = plane_integral(0);
  for (size_t ic = 0; ic + 1 < c_deg.size(); ++ic) {
    const double next = plane_integral(ic + 1);
    flux += 0.5 * (c_deg[ic + 1] - c_deg[ic]) * kDegToRad * (previous + next);
    previous = next;
  }
  return flux;
}

void LocalDirectionToCGammaDeg(const Vec3& local, double* c_deg, double* gamma_deg) {
  const double horizontal = std::hypot(local.x(), local.y());
  *gamma_deg = std::atan2(horizontal, -local.z()) / kDegToRad;
  // At the poles C is undefined; round-off must not pick a plane at random.
  const bool c_defined = horizontal > 1e-12 * std::abs(local.z());
  double c = c_defined ? std::atan2(local.y(), local.x()) / kDegToRad : 0.0;
  if (c < 0.0) c += 360.0;
  if (c >= 360.0) c -= 360.0;
  *c_deg = c;
}

Vec3 LocalDirection(double c_deg, double gamma_deg) {
  const double c = c_deg * kDegToRad, g = gamma_deg * kDegToRad;
  return Vec3(std::sin(g) * std::cos(c), std::sin(g) * std::sin(c), -std::cos(g));
}

}  // namespace radiopt
