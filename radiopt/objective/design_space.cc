#include "radiopt/objective/design_space.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "radiopt/base/error_list.h"

namespace radiopt {

namespace {

// Initial values sit at least this far inside their bounds (in the scaled
// [0, 1] coordinate), so that a barrier is finite at the start.
constexpr double kBoundMargin = 1e-6;

Rgb ChromaOf(const Rgb& colour) {
  const double y = Luminance(colour);
  return y > 0.0 ? Rgb(colour / y) : Rgb::Ones();
}

bool IsSurfaceKind(VariableKind kind) {
  return kind == VariableKind::kEmission || kind == VariableKind::kReflectance;
}

}  // namespace

const char* ToString(VariableKind kind) {
  switch (kind) {
    case VariableKind::kEmission:
      return "emission";
    case VariableKind::kReflectance:
      return "reflectance";
    case VariableKind::kFlux:
      return "flux";
    case VariableKind::kDirection:
      return "direction";
    case VariableKind::kExponent:
      return "exponent";
  }
  return "unknown";
}

bool ParseVariableKind(const std::string& text, VariableKind* kind) {
  for (VariableKind k : {VariableKind::kEmission, VariableKind::kReflectance, VariableKind::kFlux,
                         VariableKind::kDirection, VariableKind::kExponent}) {
    if (text == ToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

StatusOr<DesignSpace> DesignSpace::Create(const Scene& scene, std::vector<VariableSpec> variables) {
  DesignSpace space;
  space.scene_ = scene;
  ErrorList errors("");
  std::set<std::pair<int, int>> seen;
  const int surfaces = static_cast<int>(scene.surfaces.size());
  const int lights = static_cast<int>(scene.lights.size());
  for (int s = 0; s < surfaces; ++s) {
    const Material& m = scene.materials[scene.surfaces[s].material];
    space.emission_chroma_.push_back(ChromaOf(m.EmittedExitanceLmPerM2()));
    space.reflectance_chroma_.push_back(ChromaOf(m.reflectance));
  }
  for (size_t v = 0; v < variables.size(); ++v) {
    const VariableSpec& spec = variables[v];
    std::ostringstream where;
    const bool surface_kind = IsSurfaceKind(spec.kind);
    const int limit = surface_kind ? surfaces : lights;
    where << "variable " << v << " (" << ToString(spec.kind);
    if (spec.target >= 0 && spec.target < limit) {
      where << " of "
            << (surface_kind ? "surface '" + scene.surfaces[spec.target].name + "'"
                             : "light '" + scene.lights[spec.target].name + "'");
    }
    where << ")";
    if (spec.target < 0 || spec.target >= limit) {
      errors.Add(where.str(), "target " + std::to_string(spec.target) + " is not a " +
                                  (surface_kind ? "surface" : "light") + " of the scene");
      continue;
    }
    if (!seen.insert({static_cast<int>(spec.kind), spec.target}).second) {
      errors.Add(where.str(), "the same parameter is freed twice");
      continue;
    }
    const LightType light_type = surface_kind ? LightType::kPoint : scene.lights[spec.target].type;
    if ((spec.kind == VariableKind::kDirection && light_type != LightType::kSpot &&
         light_type != LightType::kPhotometric) ||
        (spec.kind == VariableKind::kExponent && light_type != LightType::kSpot)) {
      const bool aim = spec.kind == VariableKind::kDirection;
      errors.Add(where.str(), "light '" + scene.lights[spec.target].name + "' is not a spot light" +
                                  (aim ? " or a photometric luminaire" : ""));
      continue;
    }
    if (spec.kind == VariableKind::kDirection) continue;
    if (!std::isfinite(spec.lower) || !std::isfinite(spec.upper) || !(spec.lower < spec.upper)) {
      errors.Add(where.str(), "bounds [" + std::to_string(spec.lower) + ", " +
                                  std::to_string(spec.upper) + "] need lower < upper, both finite");
      continue;
    }
    if (spec.lower < 0.0) {
      errors.Add(where.str(), "lower bound " + std::to_string(spec.lower) + " must be >= 0");
      continue;
    }
    if (spec.kind == VariableKind::kReflectance) {
      const double peak = space.reflectance_chroma_[spec.target].maxCoeff();
      if (!(spec.lower > 0.0) || !(spec.upper < 1.0) || spec.upper * peak > 1.0) {
        errors.Add(where.str(),
                   "reflectance bounds must lie within (0, 1) and keep every "
                   "channel <= 1 (upper <= " +
                       std::to_string(1.0 / peak) + " here)");
        continue;
      }
    }
  }
  if (!errors.empty()) return errors.ToStatus();
  space.variables_ = std::move(variables);
  std::vector<double> initial;
  for (size_t v = 0; v < space.variables_.size(); ++v) {
    const VariableSpec& spec = space.variables_[v];
    space.offsets_.push_back(space.size_);
    if (spec.kind == VariableKind::kDirection) {
      const Vec3& d = scene.lights[spec.target].direction;
      for (int k = 0; k < 3; ++k) {
        initial.push_back(d[k]);
        space.entry_variable_.push_back(static_cast<int>(v));
      }
      space.size_ += 3;
      continue;
    }
    double value = 0.0;
    switch (spec.kind) {
      case VariableKind::kEmission: {
        const Surface& s = scene.surfaces[spec.target];
        value = Luminance(scene.materials[s.material].EmittedExitanceLmPerM2());
        break;
      }
      case VariableKind::kReflectance: {
        const Surface& s = scene.surfaces[spec.target];
        value = Luminance(scene.materials[s.material].reflectance);
        break;
      }
      case VariableKind::kFlux:
        value = scene.lights[spec.target].flux_lm;
        break;
      case VariableKind::kExponent:
        value = scene.lights[spec.target].exponent;
        break;
      case VariableKind::kDirection:
        break;
    }
    const double u = (value - spec.lower) / (spec.upper - spec.lower);
    initial.push_back(std::clamp(u, kBoundMargin, 1.0 - kBoundMargin));
    space.entry_variable_.push_back(static_cast<int>(v));
    space.size_ += 1;
  }
  space.initial_ =
      Eigen::Map<Eigen::VectorXd>(initial.data(), static_cast<Eigen::Index>(initial.size()));
  return space;
}

int DesignSpace::block_size(int v) const {
  return variables_[v].kind == VariableKind::kDirection ? 3 : 1;
}

double DesignSpace::entry_scale(int j) const {
  const VariableSpec& spec = variables_[entry_variable_[j]];
  return spec.kind == VariableKind::kDirection ? 1.0 : spec.upper - spec.lower;
}

bool DesignSpace::IsLinear() const {
  for (const VariableSpec& spec : variables_)
    if (spec.kind != VariableKind::kEmission && spec.kind != VariableKind::kFlux) return false;
  return true;
}

double DesignSpace::Physical(const double* x, int v) const {
  const VariableSpec& spec = variables_[v];
  return spec.lower + x[offsets_[v]] * (spec.upper - spec.lower);
}

Vec3 DesignSpace::Direction(const double* x, int v) const {
  const double* d = x + offsets_[v];
  return Vec3(d[0], d[1], d[2]).normalized();
}

bool DesignSpace::IsFeasible(const double* x) const {
  for (size_t v = 0; v < variables_.size(); ++v) {
    const double* d = x + offsets_[v];
    if (variables_[v].kind == VariableKind::kDirection) {
      const Vec3 dir(d[0], d[1], d[2]);
      if (!dir.allFinite() || !(dir.norm() > 1e-12)) return false;
    } else if (!(d[0] >= 0.0 && d[0] <= 1.0)) {
      return false;
    }
  }
  return true;
}

void DesignSpace::Project(double* x) const {
  for (size_t v = 0; v < variables_.size(); ++v) {
    double* d = x + offsets_[v];
    if (variables_[v].kind == VariableKind::kDirection) {
      Vec3 dir(d[0], d[1], d[2]);
      dir = dir.norm() > 1e-12 ? Vec3(dir.normalized()) : Vec3(0, -1, 0);
      for (int k = 0; k < 3; ++k) d[k] = dir[k];
    } else {
      d[0] = std::isfinite(d[0]) ? std::clamp(d[0], 0.0, 1.0) : 0.5;
    }
  }
}

Scene DesignSpace::Apply(const double* x) const {
  Scene scene = scene_;
  // A freed surface whose material other surfaces share gets its own copy.
  std::vector<int> users(scene.materials.size(), 0);
  for (const Surface& s : scene.surfaces) ++users[s.material];
  auto own_material = [&](int surface) -> Material& {
    Surface& s = scene.surfaces[surface];
    if (users[s.material] > 1) {
      --users[s.material];
      Material copy = scene.materials[s.material];
      copy.name += "_" + s.name;
      copy.gltf_material = -1;
      copy.source = "material for surface '" + s.name + "'";
      scene.materials.push_back(copy);
      s.material = static_cast<int>(scene.materials.size()) - 1;
      users.push_back(1);
    }
    return scene.materials[s.material];
  };
  for (size_t v = 0; v < variables_.size(); ++v) {
    const VariableSpec& spec = variables_[v];
    switch (spec.kind) {
      case VariableKind::kEmission:
        own_material(spec.target).emission_luminance_cd_per_m2 =
            Physical(x, static_cast<int>(v)) * emission_chroma_[spec.target] / kPi;
        break;
      case VariableKind::kReflectance:
        own_material(spec.target).reflectance =
            Physical(x, static_cast<int>(v)) * reflectance_chroma_[spec.target];
        break;
      case VariableKind::kFlux:
        scene.lights[spec.target].flux_lm = Physical(x, static_cast<int>(v));
        break;
      case VariableKind::kDirection:
        scene.lights[spec.target].direction = Direction(x, static_cast<int>(v));
        break;
      case VariableKind::kExponent:
        scene.lights[spec.target].exponent = Physical(x, static_cast<int>(v));
        break;
    }
  }
  return scene;
}

std::string DesignSpace::Describe(int v) const {
  const VariableSpec& spec = variables_[v];
  const bool surface = IsSurfaceKind(spec.kind);
  return std::string(ToString(spec.kind)) + " of " + (surface ? "surface '" : "light '") +
         (surface ? scene_.surfaces[spec.target].name : scene_.lights[spec.target].name) + "'";
}

}  // namespace radiopt
