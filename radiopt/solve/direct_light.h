// Direct light from point, spot and photometric lights (solve/): the one
// quadrature that SolveRadiosity, ComputePointIlluminance and the
// optimiser's LightingModel (objective/) all use.
//
// The lights never move, so the quadrature points and their shadow rays are
// cast once and kept; what a design changes (a light's flux, aim and beam
// exponent) only re-weights the samples:
//   H_i = Σ_k g_k I(d_k) V_k,   g_k = w_k cos θ_r,k / r_k²,
// with d_k the unit direction from the light to sample k and V_k its
// visibility (only visible samples are kept). A leaf carries the points of
// TriangleQuadrature(quadrature_points); a calculation point is one sample.
//
// For a point light the quadrature only estimates the visible fraction of
// the element's exact solid angle Ω: a leaf's samples are scaled so that
// the unshadowed leaf receives I Ω / A exactly (as the refiner's light links
// do), and a closed room's direct light adds up to the light's flux
// whatever the element sizes.
//
// A spot's intensity varies over a leaf, so its leaves are integrated in
// pieces, each at its exact solid angle as above: a leaf (then each piece)
// is split at its edges' midpoints while its longest edge exceeds θ½ × its
// distance from the light, θ½ = acos(2^(−1/n)) the beam's half-intensity
// angle at the narrowest exponent n asked for (at most π/3, which also
// resolves 1/r² next to the light), at most kMaxSpotPieceLevels times. A
// beam then delivers its flux (a closed room receives it all, within 1 %,
// direct_light_test.cc) wherever it is aimed and however narrow; with one
// sample set per leaf and a beam narrower than the leaf, the flux went
// where the samples were: on the default conference room a spot at
// n = 150 aimed at the ceiling put 5.45 times its flux on the leaves, and
// the optimiser chased that light (README, "The paper's experiments on the default
// scene").
//
// Per lumen, at axis V (unit) and exponent n:
//   spot:        I = (n+1)/(2π) cos^n θ,  cos θ = V·d
//   point:       I = 1/(4π)
//   photometric: the measured table aimed along V (scene.h's frame),
// and, on request, ∂/∂V of the raw (unnormalised) axis and ∂/∂n.
//
// An optimiser re-weights every sample at every trial design (on the default
// conference room about 280 000 per spot, the pieces resolving n = 200), so
// DirectLightQuadrature::Pattern evaluates a receiver's run of samples at
// once, its sums in registers and each receiver's values written once (the
// axis derivative as Σ w d − (Σ w c) V), runs in parallel, and skips a run
// whole when its directions' bounding cone lies behind the beam (every
// c <= 0: its samples add exactly nothing).
// DirectLightPattern::Compute is the sample-by-sample definition it is
// tested against (direct_light_test.cc).
//
// Thread safety: a DirectLightQuadrature is an immutable value after
// construction; DirectLightPattern::Compute writes only its own members.
#ifndef RADIOPT_SOLVE_DIRECT_LIGHT_H_
#define RADIOPT_SOLVE_DIRECT_LIGHT_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/transport.h"

namespace radiopt {

// One visible quadrature sample of a receiver (a leaf slot or a point index).
struct DirectLightSample {
  int receiver = -1;
  double geometry = 0.0;  // w cos θ_r / r² (× the point-light solid-angle factor), 1/m².
  Vec3 direction = Vec3::Zero();  // Unit, from the light to the sample.
};

// Where a light points and how its beam is shaped: the design-dependent
// part of its intensity. `axis` is unit; `axis_length` the norm of the raw
// design vector it came from (1 for a scene's own light).
struct LightBeam {
  Vec3 axis = Vec3(0, -1, 0);
  double axis_length = 1.0;
  double exponent = 0.0;
  static LightBeam FromLight(const Light& light);
};

// A light's direct illuminance per lumen on every receiver, and when asked
// its derivatives with respect to the raw axis (receivers × 3) and the
// exponent.
struct DirectLightPattern {
  Eigen::VectorXd lux_per_lm;
  Eigen::MatrixXd d_axis;
  Eigen::VectorXd d_exponent;

  // Sample by sample (the definition; DirectLightQuadrature::Pattern is
  // the fast path).
  void Compute(const Light& light, const std::vector<DirectLightSample>& samples, int receivers,
               const LightBeam& beam, bool want_axis, bool want_exponent);
};

class DirectLightQuadrature {
 public:
  DirectLightQuadrature() = default;

  static constexpr int kMaxSpotPieceLevels = 8;

  // Samples on every leaf of `transport` (slot order), `quadrature_points`
  // per leaf or spot piece (1..12), one shadow ray each. A spot's pieces
  // resolve its beam at max(its exponent, spot_exponents[l]) (light order;
  // missing entries: its own exponent), so that an optimiser may narrow it.
  static DirectLightQuadrature ForLeaves(const Scene& scene, const ElementForest& forest,
                                         const TransportOperator& transport,
                                         const RayCaster& caster, int quadrature_points,
                                         int threads,
                                         const std::vector<double>& spot_exponents = {});
  // One sample per calculation point (position, unit normal) and light; the
  // ray starts `surface_offset_m` off the point along its normal.
  static DirectLightQuadrature ForPoints(const Scene& scene, const RayCaster& caster,
                                         const std::vector<Vec3>& positions_m,
                                         const std::vector<Vec3>& normals, double surface_offset_m,
                                         int threads);

  int receivers() const { return receivers_; }
  int lights() const { return static_cast<int>(samples_.size()); }
  const std::vector<DirectLightSample>& samples(int light) const { return samples_[light]; }
  int64_t shadow_rays() const { return shadow_rays_; }
  // Leaf pieces sampled (ForLeaves; a leaf not split is one piece), and
  // those still wider than the beam's angle at kMaxSpotPieceLevels (their
  // light is less accurate: a spot almost touching a surface).
  int64_t pieces() const { return pieces_; }
  int64_t unresolved_pieces() const { return unresolved_pieces_; }

  // `light`'s (the scene's light number `light_index`) pattern at `beam`
  // into `pattern`: DirectLightPattern::Compute's to rounding, receiver runs
  // on up to `threads` threads (bit-identical for any count).
  void Pattern(int light_index, const Light& light, const LightBeam& beam, bool want_axis,
               bool want_exponent, int threads, DirectLightPattern* pattern) const;
  // Runs of one receiver's samples, and those `beam` skips because every
  // sample lies behind it (for tests and counters).
  int runs(int light) const { return static_cast<int>(runs_[light].size()); }
  int RunsBehind(int light, const LightBeam& beam) const;

  // Receivers × 3 (linear RGB) direct illuminance in lux of `scene`'s
  // lights at their own beams with fluxes `flux_lm` (one per light).
  Eigen::MatrixX3d Illuminance(const Scene& scene, const std::vector<double>& flux_lm) const;

 private:
  // Consecutive samples [begin, end) of one receiver, and the cone around
  // `centre` (unit) that holds their directions: sin_spread is the sine of
  // its half-angle when that is below 90°, else 2 (never behind a beam).
  struct SampleRun {
    int begin = 0, end = 0;
    int receiver = -1;
    Vec3 centre = Vec3::Zero();
    double sin_spread = 2.0;
    bool Behind(const Vec3& axis) const;
  };
  void BuildRuns();

  int receivers_ = 0;
  std::vector<std::vector<DirectLightSample>> samples_;  // Per light.
  std::vector<std::vector<SampleRun>> runs_;             // Per light.
  int64_t shadow_rays_ = 0;
  int64_t pieces_ = 0;
  int64_t unresolved_pieces_ = 0;
};

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_DIRECT_LIGHT_H_
