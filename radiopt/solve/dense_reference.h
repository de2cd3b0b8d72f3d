// A dense, uniformly meshed radiosity solver for small scenes (solve/): the
// reference against which the hierarchical solver (radiosity.h) is measured.
//
// Every input triangle is split uniformly `subdivision_levels` times with
// the same midpoint 4-way split as ElementForest::Subdivide, giving
// n = triangles × 4^levels leaves. Then, per colour channel,
//   B_i = E_i + ρ_i H_i,   H_i = Σ_j F_ij V_ij B_j + H_i^lights         (1)
// with every leaf × leaf pair present (no hierarchy, no BF oracle):
//   F_ij    the unoccluded form factor, integrated by quadrature on the
//           receiver over the exact point-to-triangle contour integral
//           (form_factor.h), so rows of a closed enclosure sum to 1;
//   V_ij    fractional visibility from stratified ray samples
//           (visibility.h; V_ij = V_ji, so each pair is cast once);
//   H^lights = 1/A_i ∫ I(θ) cos θ_r / r² V dA, the same quadrature on a
//           finer uniform split of the leaf, one shadow ray per point
//           (point and spot lights, scene.h's I(θ)).
// (1) is solved directly: (I - diag(ρ) F V) B = E + ρ H^lights by Eigen's
// partial-pivoting LU, so the answer carries no iteration error and no
// refinement error, only the uniform mesh's discretisation error (which
// shrinks with `subdivision_levels`) and the visibility sampling noise.
//
// Cost: n² form factors and up to n²/2 × samples rays; memory about
// 16 n² bytes (the matrix and its in-place LU), so `max_leaves` (default
// 6000, ~0.6 GB) bounds n. A room of 26 input triangles at 3 levels has
// 1664 leaves and solves in seconds.
//
// Example:
//   DenseReferenceOptions options;
//   options.subdivision_levels = 3;
//   DenseReferenceSummary summary;
//   StatusOr<DenseReferenceSolution> dense = SolveDenseReference(scene, options, &summary);
//   if (!dense.ok()) return dense.status();
//   std::vector<SurfaceStatistics> reference = DenseSurfaceStatistics(scene, *dense);
//
// Units: radiosity in lm/m² (exitance), irradiance in lux, per channel of
// linear RGB; statistics are photometric (Y). Times in seconds.
// Thread safety: SolveDenseReference is reentrant (it parallelises
// internally over `threads`); a DenseReferenceSolution is a value.
#ifndef RADIOPT_SOLVE_DENSE_REFERENCE_H_
#define RADIOPT_SOLVE_DENSE_REFERENCE_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/surface_statistics.h"

namespace radiopt {

struct DenseReferenceOptions {
  // Uniform 4-way splits of every input triangle, in 0..10: each becomes
  // 4^subdivision_levels leaves.
  int subdivision_levels = 2;
  // Receiver quadrature points for form factors and direct light (1..12,
  // see TriangleQuadrature).
  int quadrature_points = 7;
  // Extra uniform splits of each leaf for the direct-light integral only,
  // in 0..6: the shadows of point and spot lights are hard, and sampling
  // them at one leaf's quadrature points converges slowly (about 1 % of a
  // floor's flux at 3 levels without it). Costs only shadow rays:
  // 4^light_sublevels × quadrature_points per leaf and light.
  int light_sublevels = 3;
  // Ray samples per leaf pair (>= 1) and the pattern's seed.
  VisibilityOptions visibility;
  // Worker threads for the matrix fill, in 1..1024 (results do not depend
  // on it).
  int threads = 1;
  // Refuse scenes whose leaf count exceeds this (memory grows as n²), >= 1.
  int64_t max_leaves = 6000;

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

struct DenseReferenceSummary {
  int leaves = -1;
  int channels = -1;                 // 1 for a grey scene, else 3.
  int64_t visibility_tests = -1;     // Ray segments cast (pairs and lights).
  double form_factor_time_s = -1.0;  // Unoccluded F for all pairs.
  double visibility_time_s = -1.0;   // V for all facing pairs.
  double direct_time_s = -1.0;       // Point and spot lights.
  double solve_time_s = -1.0;        // LU factorisations and solves.
  double total_time_s = -1.0;
  // Largest row sum Σ_j F_ij V_ij: 1 in a closed, unoccluded enclosure and
  // below 1 where light escapes. With occluders it may exceed 1 by the
  // pair-visibility sampling error (a pair's V multiplies its whole F), a
  // few 1e-3 in a furnished room; much more flags a broken mesh.
  double max_row_sum = -1.0;

  // One line: "1664 leaves: form factors 0.9 s, visibility 4.1 s, ...".
  std::string BriefReport() const;
};

struct DenseReferenceSolution {
  int channels = 3;  // 1 for a grey scene (columns 1, 2 copy column 0).
  // The uniform leaves, in ElementForest::Leaves() order (all leaves of an
  // input triangle are consecutive), and the Scene surface each lies on.
  std::vector<Triangle> leaves;
  std::vector<int> leaf_surface;
  // Per leaf, per channel: radiosity (lm/m²), total incident illuminance
  // (lux) and its direct part from point and spot lights (lux).
  Eigen::MatrixX3d radiosity;
  Eigen::MatrixX3d irradiance;
  Eigen::MatrixX3d direct_irradiance;
};

// Meshes, fills and solves (1) for `scene`. `summary` may be null.
// Errors: InvalidArgument for bad options, an invalid scene, or a leaf count
// above options.max_leaves; Unavailable when the ray caster cannot be built;
// Internal if the solve is not finite.
StatusOr<DenseReferenceSolution> SolveDenseReference(const Scene& scene,
                                                     const DenseReferenceOptions& options,
                                                     DenseReferenceSummary* summary);

// One entry per scene surface, in scene order, with the fields and
// conventions of ComputeSurfaceStatistics (area-weighted means, Y) so the
// two solvers compare surface by surface.
std::vector<SurfaceStatistics> DenseSurfaceStatistics(const Scene& scene,
                                                      const DenseReferenceSolution& solution);

// Σ over leaves A (1 - ρ) H in lm (Y): the flux the surfaces absorb, which
// equals the emitted flux in a closed room.
double DenseAbsorbedFluxLm(const Scene& scene, const DenseReferenceSolution& solution);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_DENSE_REFERENCE_H_
