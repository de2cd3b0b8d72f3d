#include "radiopt/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "radiopt/base/error_list.h"

namespace radiopt {

double Surface::AreaM2() const {
  double area = 0.0;
  for (const Triangle& t : triangles) area += t.AreaM2();
  return area;
}

const char* ToString(LightType type) {
  switch (type) {
    case LightType::kPoint:
      return "point";
    case LightType::kSpot:
      return "spot";
    case LightType::kPhotometric:
      return "photometric";
  }
  return "unknown";
}

double Light::IntensityCd(double cos_theta) const {
  if (type == LightType::kPoint) return flux_lm / (4.0 * kPi);
  if (type == LightType::kPhotometric) {
    // The C0 half-plane at angle θ from the nadir (see the header).
    if (!photometry || !(photometry->flux_lm > 0.0)) return 0.0;
    const double gamma_deg = std::acos(std::clamp(cos_theta, -1.0, 1.0)) * 180.0 / kPi;
    return flux_lm / photometry->flux_lm * photometry->IntensityCd(0.0, gamma_deg);
  }
  if (cos_theta <= 0.0) return 0.0;
  return flux_lm * (exponent + 1.0) / (2.0 * kPi) * std::pow(cos_theta, exponent);
}

double Light::IntensityTowardCd(const Vec3& toward) const {
  if (type != LightType::kPhotometric) return IntensityCd(direction.dot(toward));
  if (!photometry || !(photometry->flux_lm > 0.0)) return 0.0;
  Vec3 c0, c90;
  PhotometricFrame(direction, photometry_c0, &c0, &c90);
  const Vec3 local(toward.dot(c0), toward.dot(c90), -toward.dot(direction));
  return flux_lm / photometry->flux_lm * photometry->IntensityCd(local);
}

double Light::OnAxisIntensityCd() const {
  if (type == LightType::kPhotometric) return IntensityTowardCd(direction);
  return IntensityCd(1.0);
}

void PhotometricFrame(const Vec3& nadir, const Vec3& c0_reference, Vec3* c0, Vec3* c90) {
  Vec3 projected = c0_reference - c0_reference.dot(nadir) * nadir;
  if (!(projected.norm() > 1e-9)) {
    const Vec3 fallback = std::abs(nadir.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 0, 1);
    projected = fallback - fallback.dot(nadir) * nadir;
  }
  *c0 = projected.normalized();
  *c90 = c0->cross(nadir);
}

double PhotometricTiltFactor(const PhotometricTable& table, const Vec3& nadir) {
  if (table.tilt.empty()) return 1.0;
  const double tilt_deg = std::acos(std::clamp(-nadir.y(), -1.0, 1.0)) * 180.0 / kPi;
  return table.tilt.Factor(tilt_deg);
}

void SetLightPhotometry(Light* light, std::shared_ptr<const PhotometricTable> table,
                        const std::string& file, double multiplier, double dimming) {
  light->type = LightType::kPhotometric;
  light->exponent = 0.0;
  light->photometry_tilt_factor = PhotometricTiltFactor(*table, light->direction);
  light->rated_flux_lm = multiplier * light->photometry_tilt_factor * table->flux_lm;
  light->rated_power_w = multiplier * table->input_power_w;
  light->flux_lm = dimming * light->rated_flux_lm;
  if (table->input_power_w > 0.0)
    light->luminous_efficacy_lm_per_w =
        light->photometry_tilt_factor * table->flux_lm / table->input_power_w;
  light->photometry_file = file;
  light->photometry = std::move(table);
}

double PhotometricMultiplier(const Light& light) {
  if (!light.photometry || !(light.photometry->flux_lm > 0.0)) return 0.0;
  return light.rated_flux_lm / (light.photometry_tilt_factor * light.photometry->flux_lm);
}

double PhotometricIntensityAndAxisGradient(const Light& light, const Vec3& raw_axis,
                                           const Vec3& toward, Vec3* d_intensity_d_axis) {
  *d_intensity_d_axis = Vec3::Zero();
  if (!light.photometry || !(light.photometry->flux_lm > 0.0)) return 0.0;
  const double axis_length = raw_axis.norm();
  const Vec3 n = raw_axis / axis_length;
  // Frame: u = r − (r·n) n, x = u/|u|, y = x × n (PhotometricFrame).
  Vec3 r = light.photometry_c0;
  Vec3 u = r - r.dot(n) * n;
  if (!(u.norm() > 1e-9)) {
    r = std::abs(n.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 0, 1);
    u = r - r.dot(n) * n;
  }
  const double u_norm = u.norm();
  const Vec3 x = u / u_norm;
  const Vec3 y = x.cross(n);
  const double a = toward.dot(x), b = toward.dot(y), g = -toward.dot(n);
  double c_deg = 0.0, gamma_deg = 0.0;
  LocalDirectionToCGammaDeg(Vec3(a, b, g), &c_deg, &gamma_deg);
  double d_dc = 0.0, d_dgamma = 0.0;
  const double scale = light.flux_lm / light.photometry->flux_lm;
  const double intensity =
      scale * light.photometry->IntensityCd(c_deg, gamma_deg, &d_dc, &d_dgamma);
  // Chain rule, angles in radians, local coordinates (a, b, z) with
  // z = −w·n: C = atan2(b, a), γ = atan2(h, −z), h = √(a² + b²).
  constexpr double kDegPerRad = 180.0 / kPi;
  const double h2 = a * a + b * b, h = std::sqrt(h2);
  Eigen::RowVector3d d_local = Eigen::RowVector3d::Zero();  // dI/d(a, b, z).
  if (h > 1e-12) {
    const double dI_dC = d_dc * kDegPerRad, dI_dG = d_dgamma * kDegPerRad;
    const double rho2 = h2 + g * g;
    d_local[0] = dI_dC * (-b / h2) + dI_dG * (-g / rho2) * (a / h);
    d_local[1] = dI_dC * (a / h2) + dI_dG * (-g / rho2) * (b / h);
    d_local[2] = dI_dG * (h / rho2);
  }
  // d(a, b, z)/dn: da = wᵀ dx, db = wᵀ dy, dz = −wᵀ.
  const Mat3 I = Mat3::Identity();
  const Mat3 du_dn = -(r.dot(n)) * I - n * r.transpose();
  const Mat3 dx_dn = (I - x * x.transpose()) / u_norm * du_dn;
  auto cross_matrix = [](const Vec3& v) {
    Mat3 m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  };
  // y = x × n: dy = dx × n + x × dn = −[n]× dx + [x]× dn.
  const Mat3 dy_dn = -cross_matrix(n) * dx_dn + cross_matrix(x);
  Eigen::Matrix3d d_abg_dn;
  d_abg_dn.row(0) = toward.transpose() * dx_dn;
  d_abg_dn.row(1) = toward.transpose() * dy_dn;
  d_abg_dn.row(2) = -toward.transpose();
  const Mat3 dn_dv = (I - n * n.transpose()) / axis_length;
  const Eigen::RowVector3d gradient = scale * d_local * d_abg_dn * dn_dv;
  *d_intensity_d_axis = gradient.transpose();
  return intensity;
}

int Scene::FindSurface(const std::string& name) const {
  for (size_t i = 0; i < surfaces.size(); ++i)
    if (surfaces[i].name == name) return static_cast<int>(i);
  return -1;
}

int Scene::FindLight(const std::string& name) const {
  for (size_t i = 0; i < lights.size(); ++i)
    if (lights[i].name == name) return static_cast<int>(i);
  return -1;
}

int Scene::TriangleCount() const {
  int n = 0;
  for (const Surface& s : surfaces) n += static_cast<int>(s.triangles.size());
  return n;
}

double Scene::TotalAreaM2() const {
  double area = 0.0;
  for (const Surface& s : surfaces) area += s.AreaM2();
  return area;
}

double Scene::EmittedFluxLm() const {
  double flux = 0.0;
  for (const Surface& s : surfaces) {
    if (s.material < 0 || s.material >= static_cast<int>(materials.size())) continue;
    flux += Luminance(materials[s.material].EmittedExitanceLmPerM2()) * s.AreaM2();
  }
  for (const Light& l : lights) flux += l.flux_lm;
  return flux;
}

std::vector<Triangle> ReversedWinding(const std::vector<Triangle>& triangles) {
  std::vector<Triangle> out;
  out.reserve(triangles.size());
  for (const Triangle& t : triangles) out.push_back(Triangle{t.p0, t.p2, t.p1});
  return out;
}

std::vector<int> TwinTriangles(const Scene& scene) {
  std::vector<int> first(scene.surfaces.size() + 1, 0);
  for (size_t s = 0; s < scene.surfaces.size(); ++s)
    first[s + 1] = first[s] + static_cast<int>(scene.surfaces[s].triangles.size());
  std::vector<int> twin(static_cast<size_t>(first.back()), -1);
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    const int t = scene.surfaces[s].twin;
    if (t < 0 || t >= static_cast<int>(scene.surfaces.size())) continue;
    const int n = static_cast<int>(scene.surfaces[s].triangles.size());
    if (static_cast<int>(scene.surfaces[t].triangles.size()) != n) continue;
    for (int k = 0; k < n; ++k) twin[first[s] + k] = first[t] + k;
  }
  return twin;
}

namespace {

bool IsGrey(const Rgb& c) { return c[0] == c[1] && c[1] == c[2]; }

}  // namespace

bool IsGreyScene(const Scene& scene) {
  for (const Material& m : scene.materials)
    if (!IsGrey(m.reflectance) || !IsGrey(m.emission_luminance_cd_per_m2)) return false;
  for (const Light& l : scene.lights)
    if (!IsGrey(l.color)) return false;
  return true;
}

namespace {

bool IsFinite(const Vec3& v) { return v.allFinite(); }

std::string Describe(const std::string& source, const std::string& kind, size_t index,
                     const std::string& name) {
  if (!source.empty()) return source;
  std::ostringstream os;
  os << kind << " " << index << " '" << name << "'";
  return os.str();
}

constexpr double kMinTriangleAreaM2 = 1e-12;
// Far above any real source, far below where radiosities overflow or the
// solver's tolerances stop meaning anything.
constexpr double kMaxEmissionLuminanceCdPerM2 = 1e12;
constexpr double kUnitTolerance = 1e-6;

}  // namespace

Status ValidateScene(const Scene& scene, const std::string& context) {
  ErrorList errors(context);
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    const std::string where = Describe(m.source, "material", i, m.name);
    if (!m.reflectance.allFinite() || (m.reflectance < 0.0).any() || (m.reflectance > 1.0).any()) {
      std::ostringstream os;
      os << "reflectance (" << m.reflectance.transpose()
         << ") must be finite and within [0, 1] in every channel";
      errors.Add(where, os.str());
    }
    if (m.emission_luminance_cd_per_m2.allFinite() &&
        m.emission_luminance_cd_per_m2.maxCoeff() > kMaxEmissionLuminanceCdPerM2) {
      std::ostringstream os;
      os << "emission " << m.emission_luminance_cd_per_m2.maxCoeff()
         << " cd/m2 is beyond any real light source (the sun's disc is about 1.6e9 cd/m2); "
            "radiopt refuses luminances above 1e12 cd/m2, where the solve would lose its "
            "precision (check emissiveFactor and emissiveStrength)";
      errors.Add(where, os.str());
    }
    if (!m.emission_luminance_cd_per_m2.allFinite() ||
        (m.emission_luminance_cd_per_m2 < 0.0).any()) {
      std::ostringstream os;
      os << "emission (" << m.emission_luminance_cd_per_m2.transpose()
         << " cd/m2) must be finite and non-negative";
      errors.Add(where, os.str());
    }
  }
  std::set<std::string> surface_names;
  for (size_t i = 0; i < scene.surfaces.size(); ++i) {
    const Surface& s = scene.surfaces[i];
    const std::string where = Describe(s.source, "surface", i, s.name);
    if (s.name.empty()) errors.Add(where, "surface has no name (name the glTF node)");
    if (!s.name.empty() && !surface_names.insert(s.name).second)
      errors.Add(where, "duplicate surface name '" + s.name + "' (surface names must be unique)");
    if (s.material < 0 || s.material >= static_cast<int>(scene.materials.size()))
      errors.Add(where, "material index " + std::to_string(s.material) + " does not exist");
    if (s.triangles.empty()) errors.Add(where, "surface has no triangles");
    int non_finite = 0, degenerate = 0;
    for (const Triangle& t : s.triangles) {
      if (!IsFinite(t.p0) || !IsFinite(t.p1) || !IsFinite(t.p2)) {
        ++non_finite;
      } else if (!(t.AreaM2() > kMinTriangleAreaM2)) {
        ++degenerate;
      }
    }
    if (non_finite > 0)
      errors.Add(where, std::to_string(non_finite) + " triangle(s) have NaN or infinite vertices");
    if (degenerate > 0)
      errors.Add(where, std::to_string(degenerate) + " triangle(s) have zero area (< 1e-12 m2)");
    if (s.twin != -1) {
      const int n = static_cast<int>(scene.surfaces.size());
      const Surface* t = s.twin >= 0 && s.twin < n ? &scene.surfaces[s.twin] : nullptr;
      if (t == nullptr || s.twin == static_cast<int>(i) || t->twin != static_cast<int>(i) ||
          t->back_side == s.back_side) {
        errors.Add(where, "twin " + std::to_string(s.twin) +
                              " is not the other side of this surface (twins name each other, "
                              "one is the back side)");
      } else if (t->triangles.size() != s.triangles.size()) {
        errors.Add(where, "its twin has a different number of triangles");
      } else {
        for (size_t k = 0; k < s.triangles.size(); ++k) {
          const Triangle& a = s.triangles[k];
          const Triangle& b = t->triangles[k];
          if (a.p0 != b.p0 || a.p1 != b.p2 || a.p2 != b.p1) {
            errors.Add(where, "triangle " + std::to_string(k) +
                                  " is not its twin's triangle reversed (p0, p2, p1)");
            break;
          }
        }
      }
    } else if (s.back_side) {
      errors.Add(where, "a back side needs a twin");
    }
  }
  std::set<std::string> light_names;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const std::string where = Describe(l.source, "light", i, l.name);
    if (l.name.empty()) errors.Add(where, "light has no name (name the glTF node)");
    if (!l.name.empty() && !light_names.insert(l.name).second)
      errors.Add(where, "duplicate light name '" + l.name + "'");
    if (!IsFinite(l.position_m)) errors.Add(where, "position is not finite");
    if (!std::isfinite(l.flux_lm) || l.flux_lm < 0.0)
      errors.Add(where, "flux " + std::to_string(l.flux_lm) + " lm must be finite and >= 0");
    if (!l.color.allFinite() || (l.color < 0.0).any())
      errors.Add(where, "colour must be finite and non-negative");
    if (l.luminous_efficacy_lm_per_w && !(*l.luminous_efficacy_lm_per_w > 0.0))
      errors.Add(where, "luminous efficacy must be > 0 lm/W");
    if (l.type == LightType::kPhotometric) {
      if (!l.photometry) errors.Add(where, "a photometric light needs its table (photometry)");
      if (!IsFinite(l.direction) || std::abs(l.direction.norm() - 1.0) > kUnitTolerance)
        errors.Add(where, "photometric light direction must be a finite unit vector");
      if (!IsFinite(l.photometry_c0) || !(l.photometry_c0.norm() > 0.0))
        errors.Add(where, "photometric light C0 axis must be finite and non-zero");
    }
    if (l.type == LightType::kSpot) {
      if (!IsFinite(l.direction) || std::abs(l.direction.norm() - 1.0) > kUnitTolerance)
        errors.Add(where, "spot direction must be a finite unit vector");
      if (!std::isfinite(l.exponent) || l.exponent < 0.0)
        errors.Add(where,
                   "spot exponent " + std::to_string(l.exponent) + " must be finite and >= 0");
    }
  }
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const Camera& c = scene.cameras[i];
    const std::string where = Describe(c.source, "camera", i, c.name);
    if (!IsFinite(c.position_m) || !IsFinite(c.forward) || !IsFinite(c.up) ||
        std::abs(c.forward.norm() - 1.0) > kUnitTolerance ||
        std::abs(c.up.norm() - 1.0) > kUnitTolerance || std::abs(c.forward.dot(c.up)) > 1e-4)
      errors.Add(where, "camera frame must be finite with orthonormal forward and up");
    if (!(c.yfov_rad > 0.0 && c.yfov_rad < kPi))
      errors.Add(where, "vertical field of view must be within (0, pi) radians");
    if (!(c.aspect_ratio >= 0.0) || !std::isfinite(c.aspect_ratio))
      errors.Add(where, "aspect ratio must be finite and >= 0");
  }
  return errors.ToStatus();
}

int SceneBuilder::AddMaterial(const std::string& name, const Rgb& reflectance,
                              const Rgb& emission_luminance_cd_per_m2) {
  Material m;
  m.name = name;
  m.reflectance = reflectance;
  m.emission_luminance_cd_per_m2 = emission_luminance_cd_per_m2;
  scene_.materials.push_back(m);
  return static_cast<int>(scene_.materials.size()) - 1;
}

int SceneBuilder::AddSurface(const std::string& name, int material,
                             std::vector<Triangle> triangles) {
  Surface s;
  s.name = name;
  s.material = material;
  s.triangles = std::move(triangles);
  scene_.surfaces.push_back(std::move(s));
  return static_cast<int>(scene_.surfaces.size()) - 1;
}

int SceneBuilder::AddDoubleSidedSurface(const std::string& name, int material,
                                        std::vector<Triangle> triangles) {
  std::vector<Triangle> back = ReversedWinding(triangles);
  const int front = AddSurface(name, material, std::move(triangles));
  const int back_index = AddSurface(name + kBackSideSuffix, material, std::move(back));
  scene_.surfaces[front].twin = back_index;
  scene_.surfaces[back_index].twin = front;
  scene_.surfaces[back_index].back_side = true;
  return front;
}

int SceneBuilder::AddQuad(const std::string& name, int material, const Vec3& origin, const Vec3& u,
                          const Vec3& v) {
  const Vec3 a = origin, b = origin + u, c = origin + u + v, d = origin + v;
  return AddSurface(name, material, {Triangle{a, b, c}, Triangle{a, c, d}});
}

void SceneBuilder::AddBox(const std::string& name, int material, const Vec3& lo, const Vec3& hi,
                          bool inward) {
  const Vec3 dx(hi.x() - lo.x(), 0, 0), dy(0, hi.y() - lo.y(), 0), dz(0, 0, hi.z() - lo.z());
  // Each face as (origin, u, v) with u × v pointing into the box.
  struct Face {
    const char* suffix;
    Vec3 origin, u, v;
  };
  const Face faces[] = {
      {"_floor", lo, dz, dx},        {"_ceiling", lo + dy, dx, dz}, {"_wall_x0", lo, dy, dz},
      {"_wall_x1", lo + dx, dz, dy}, {"_wall_z0", lo, dx, dy},      {"_wall_z1", lo + dz, dy, dx},
  };
  for (const Face& f : faces) {
    if (inward) {
      AddQuad(name + f.suffix, material, f.origin, f.u, f.v);
    } else {
      AddQuad(name + f.suffix, material, f.origin, f.v, f.u);
    }
  }
}

int SceneBuilder::AddPointLight(const std::string& name, const Vec3& position_m, double flux_lm) {
  Light l;
  l.name = name;
  l.type = LightType::kPoint;
  l.position_m = position_m;
  l.flux_lm = flux_lm;
  scene_.lights.push_back(l);
  return static_cast<int>(scene_.lights.size()) - 1;
}

int SceneBuilder::AddSpotLight(const std::string& name, const Vec3& position_m,
                               const Vec3& direction, double exponent, double flux_lm) {
  Light l;
  l.name = name;
  l.type = LightType::kSpot;
  l.position_m = position_m;
  l.direction = direction.normalized();
  l.exponent = exponent;
  l.flux_lm = flux_lm;
  scene_.lights.push_back(l);
  return static_cast<int>(scene_.lights.size()) - 1;
}

int SceneBuilder::AddPhotometricLight(const std::string& name, const Vec3& position_m,
                                      const Vec3& nadir, const Vec3& c0,
                                      std::shared_ptr<const PhotometricTable> table,
                                      double multiplier) {
  Light l;
  l.name = name;
  l.position_m = position_m;
  l.direction = nadir.normalized();
  Vec3 c90;
  PhotometricFrame(l.direction, c0.normalized(), &l.photometry_c0, &c90);
  const std::string file = table->source;
  SetLightPhotometry(&l, std::move(table), file, multiplier, /*dimming=*/1.0);
  scene_.lights.push_back(l);
  return static_cast<int>(scene_.lights.size()) - 1;
}

int SceneBuilder::AddCamera(const Camera& camera) {
  scene_.cameras.push_back(camera);
  return static_cast<int>(scene_.cameras.size()) - 1;
}

StatusOr<Scene> SceneBuilder::Build(const std::string& context) && {
  RADIOPT_RETURN_IF_ERROR(ValidateScene(scene_, context));
  return std::move(scene_);
}

}  // namespace radiopt
