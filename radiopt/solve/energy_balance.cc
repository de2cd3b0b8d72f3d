#include "radiopt/solve/energy_balance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "radiopt/base/format.h"

namespace radiopt {
namespace {

// Start points leave their plane by this share of the scene's size, as
// visibility.cc's segment ends do.
constexpr double kRelativeStartOffset = 1e-6;

uint64_t SplitMix(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double Uniform(uint64_t* state) { return (SplitMix(state) >> 11) * (1.0 / 9007199254740992.0); }

// A unit vector at angle acos(cos_theta) from `axis`, azimuth phi.
Vec3 AroundAxis(const Vec3& axis, double cos_theta, double phi) {
  const Vec3 helper = std::abs(axis.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 t = axis.cross(helper).normalized();
  const Vec3 b = axis.cross(t);
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  return cos_theta * axis + sin_theta * (std::cos(phi) * t + std::sin(phi) * b);
}

std::string Percent(double fraction) { return FormatFixed(100.0 * fraction, 1) + " %"; }

std::string Lumens(double lm) { return FormatNumber(lm, 4) + " lm"; }

}  // namespace

double EnergyBalance::BackFraction() const {
  return emitted_lm > 0.0 ? absorbed_back_lm / emitted_lm : 0.0;
}

double EnergyBalance::EscapedFraction() const {
  return emitted_lm > 0.0 ? escaped_lm / emitted_lm : 0.0;
}

EnergyBalance ComputeEnergyBalance(const RadiositySolution& solution, int rays, uint64_t seed) {
  EnergyBalance out;
  const Scene& scene = solution.scene();
  const LightingParameters& params = solution.parameters();
  for (size_t s = 0; s < scene.surfaces.size(); ++s)
    out.emitted_lm += Luminance(params.surface_exitance_lm_per_m2[s]) * scene.surfaces[s].AreaM2();
  for (double flux : params.light_flux_lm) out.emitted_lm += flux;
  out.absorbed_front_lm = solution.AbsorbedFluxLm();

  // Sources of outgoing flux: leaves (B·A) then lights (Φ), as a CDF.
  const ElementForest& forest = solution.forest();
  const std::vector<int>& leaves = solution.transport().leaves();
  std::vector<double> cdf;
  cdf.reserve(leaves.size() + scene.lights.size());
  double total = 0.0;
  for (size_t k = 0; k < leaves.size(); ++k) {
    const double b = Luminance(Rgb(solution.leaf_radiosity().row(k).transpose().array()));
    total += std::max(0.0, b) * forest[leaves[k]].area_m2;
    cdf.push_back(total);
  }
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    total += std::max(0.0, l < params.light_flux_lm.size() ? params.light_flux_lm[l] : 0.0);
    cdf.push_back(total);
  }
  if (!(total > 0.0) || !std::isfinite(total) || rays < 1) return out;

  const std::vector<Triangle> triangles = FlattenTriangles(scene);
  const std::vector<int> twin = TwinTriangles(scene);
  std::vector<int> surface_of;
  surface_of.reserve(triangles.size());
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    for (const Triangle& t : scene.surfaces[s].triangles) {
      surface_of.push_back(static_cast<int>(s));
      for (int v = 0; v < 3; ++v) {
        lo = lo.cwiseMin(t.vertex(v));
        hi = hi.cwiseMax(t.vertex(v));
      }
    }
  }
  for (const Light& l : scene.lights) {
    lo = lo.cwiseMin(l.position_m);
    hi = hi.cwiseMax(l.position_m);
  }
  const double reach_m = 4.0 * (hi - lo).norm() + 1.0;
  const double offset_m = kRelativeStartOffset *
                          std::max({lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff(), reach_m});

  // Systematic sampling of the CDF: ray j carries total / rays from the
  // source whose interval holds (j + 1/2) total / rays.
  std::vector<Segment> segments;
  std::vector<Vec3> directions;
  segments.reserve(static_cast<size_t>(rays));
  directions.reserve(static_cast<size_t>(rays));
  uint64_t state = seed * 0x2545f4914f6cdd1dull + 1;
  size_t source = 0;
  for (int j = 0; j < rays; ++j) {
    const double u = (j + 0.5) / rays * total;
    while (source + 1 < cdf.size() && cdf[source] <= u) ++source;
    Vec3 from, dir;
    int ignore_a = -1, ignore_b = -1;
    if (source < leaves.size()) {
      const Element& e = forest[leaves[source]];
      const double r = std::sqrt(Uniform(&state)), y = Uniform(&state);
      const Vec3 p =
          (1.0 - r) * e.triangle.p0 + r * (1.0 - y) * e.triangle.p1 + r * y * e.triangle.p2;
      // Cosine-weighted over the front hemisphere.
      dir = AroundAxis(e.unit_normal, std::sqrt(Uniform(&state)), 2.0 * kPi * Uniform(&state));
      from = p + offset_m * e.unit_normal;
      ignore_a = e.input_triangle;
      ignore_b = twin[e.input_triangle];
    } else {
      const Light& l = scene.lights[source - leaves.size()];
      const double phi = 2.0 * kPi * Uniform(&state);
      if (l.type == LightType::kSpot) {
        // I ∝ cos^n θ: cos θ = u^(1/(n+1)).
        dir = AroundAxis(l.direction, std::pow(Uniform(&state), 1.0 / (l.exponent + 1.0)), phi);
      } else if (l.type == LightType::kPhotometric && l.photometry &&
                 l.photometry->MaxIntensityCd() > 0.0) {
        // A measured table: uniform directions kept with probability I / I_max
        // (rejection sampling; the table's flux is > 0, so this ends).
        const double max_cd = l.flux_lm / l.photometry->flux_lm * l.photometry->MaxIntensityCd();
        do {
          dir = AroundAxis(Vec3(0, 0, 1), 2.0 * Uniform(&state) - 1.0, 2.0 * kPi * Uniform(&state));
        } while (Uniform(&state) * max_cd > l.IntensityTowardCd(dir));
      } else {
        dir = AroundAxis(Vec3(0, 0, 1), 2.0 * Uniform(&state) - 1.0, phi);
      }
      from = l.position_m;
    }
    segments.push_back(Segment{from, from + reach_m * dir, ignore_a, ignore_b});
    directions.push_back(dir);
  }
  std::vector<int> hits;
  if (!solution.ray_caster().FirstHits(segments, &hits)) return out;

  const double per_ray_lm = total / rays;
  std::map<int, double> back;
  int escaped = 0;
  for (int j = 0; j < rays; ++j) {
    const int t = hits[j];
    if (t < 0 || t >= static_cast<int>(triangles.size())) {
      ++escaped;
      continue;
    }
    // From behind, unless a twin (the other side, coincident) takes the hit.
    if (directions[j].dot(triangles[t].ScaledNormal()) > 0.0 && twin[t] < 0)
      back[surface_of[t]] += per_ray_lm;
  }
  out.rays = rays;
  out.escaped_lm = escaped * per_ray_lm;
  for (const auto& [surface, flux] : back) {
    out.absorbed_back_lm += flux;
    out.back_faces.push_back({surface, flux});
  }
  std::sort(out.back_faces.begin(), out.back_faces.end(),
            [](const BackFaceFlux& a, const BackFaceFlux& b) {
              return a.flux_lm != b.flux_lm ? a.flux_lm > b.flux_lm : a.surface < b.surface;
            });
  return out;
}

std::vector<std::string> SolveWarnings(const RadiositySolution& solution,
                                       const RadiositySummary& summary,
                                       const EnergyBalance& energy) {
  const Scene& scene = solution.scene();
  std::vector<std::string> warnings = scene.warnings;
  if (summary.outcome != SolveOutcome::kConverged) {
    std::ostringstream os;
    os << "the solve did not converge (relative residual " << summary.relative_residual << " after "
       << summary.solver_iterations
       << " iterations): the results are not reliable; raise --max_iterations or check the "
          "scene's emission values";
    warnings.push_back(os.str());
  }
  if (summary.unresolved_direct_light_pieces > 0) {
    std::ostringstream os;
    os << summary.unresolved_direct_light_pieces << " of " << summary.direct_light_pieces
       << " pieces of the leaves' direct light are still wider than a spot's beam resolves after "
       << DirectLightQuadrature::kMaxSpotPieceLevels
       << " splits (a spot within centimetres of a surface?): the direct light there is less "
          "accurate";
    warnings.push_back(os.str());
  }
  if (!(energy.emitted_lm > 0.0)) {
    warnings.push_back(
        "the scene emits no light (no light and no emissive surface): every result is 0");
    return warnings;
  }
  if (energy.BackFraction() > kBackFaceWarningFraction) {
    std::ostringstream os;
    os << Percent(energy.BackFraction()) << " of the emitted flux ("
       << Lumens(energy.absorbed_back_lm) << " of " << Lumens(energy.emitted_lm)
       << ") lands on the back of single-sided surfaces, where radiopt absorbs it, most on ";
    const size_t top = std::min<size_t>(3, energy.back_faces.size());
    for (size_t i = 0; i < top; ++i) {
      const BackFaceFlux& b = energy.back_faces[i];
      os << (i > 0 ? ", " : "") << "'" << scene.surfaces[b.surface].name << "' ("
         << Percent(b.flux_lm / energy.emitted_lm) << ")";
    }
    os << ": is the mesh inside out? set doubleSided or flip its normals";
    warnings.push_back(os.str());
  }
  if (energy.EscapedFraction() > 0.5) {
    warnings.push_back(Percent(energy.EscapedFraction()) +
                       " of the emitted flux leaves the scene (an open scene, or a room with a "
                       "hole): surfaces receive only the rest");
  }
  return warnings;
}

}  // namespace radiopt
