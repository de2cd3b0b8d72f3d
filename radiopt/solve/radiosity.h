// Hierarchical radiosity: refine, solve, report (solve/).
//
// Solves, per colour channel and for every leaf element i,
//   B_i = E_i + ρ_i H_i,   H_i = Σ_j K_ij B_j + H_i^lights          (1)
// where K is the hierarchical link network (TransportOperator) and H^lights
// the direct illuminance of point, spot and photometric lights. Units:
// B in lm/m² (exitance), H in lux, per channel of linear RGB; photometric
// results are the luminance Y of a channel triple.
//
// The lighting kernel that the optimiser's model (objective/) shares:
//   * SolveChannel: one colour channel of (1) on a fixed hierarchy;
//   * DirectLightQuadrature (direct_light.h): H^lights at fixed quadrature
//     points whose shadow rays are cast once, on the final leaves, and kept
//     in the solution (direct_light()), so a re-solve or the optimiser
//     re-weights them instead of casting again.
// The refiner's light links only steer the refinement (and the intermediate
// passes' solves); the final solve's direct light is the kernel's.
//
// Refinement iterates with the solve (Hanrahan, Salzman & Aupperle 1991):
// link with the current estimate, solve, re-examine the links with the new
// radiosities, until no link is refined or `max_refinement_passes` is hit.
//
// The linear system (I - diag(ρ) K) B = E + ρ H^lights is solved with
// BiCGSTAB (Eigen's, matrix-free on the transport operator) rather than
// Jacobi or Gauss-Seidel sweeps: those contract the error by about ρ per
// sweep, so a closed box with ρ = 0.999 would need thousands of sweeps,
// while the Krylov method isolates the slow, nearly uniform mode in a few
// iterations. One BiCGSTAB iteration costs two operator applications
// ("sweeps" in the summary).
//
//   RadiosityOptions options;
//   RadiositySummary summary;
//   StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, &summary);
//   std::cout << summary.BriefReport() << "\n";
//
// Thread safety: SolveRadiosity is reentrant; a RadiositySolution is a value.
#ifndef RADIOPT_SOLVE_RADIOSITY_H_
#define RADIOPT_SOLVE_RADIOSITY_H_

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "radiopt/base/progress.h"
#include "radiopt/base/status.h"
#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/direct_light.h"
#include "radiopt/solve/transport.h"

namespace radiopt {

struct RadiosityOptions {
  RefinementOptions refinement;
  // Stop when ||residual|| <= tolerance_relative × ||right-hand side||, in
  // (0, 1): the true residual, not only BiCGSTAB's recursive one (see
  // SolveTransportSystem).
  double tolerance_relative = 1e-7;
  // Upper bound on BiCGSTAB iterations per solve, >= 1.
  int max_solver_iterations = 1000;
  // Refinement passes after the first linking, >= 0.
  int max_refinement_passes = 6;
  // Scale each leaf's gathered light to its exact unoccluded row sum
  // (TransportOperator); keeps highly reflective rooms accurate.
  bool normalize_rows = true;
  // Then scale rows and sources so that every leaf also sends exactly what
  // it sees (TransportOperator, "Column balancing"): energy is conserved to
  // the linear solve's tolerance whatever the refinement, where visibility
  // is reciprocal (summary.columns_balanced says whether it was applied).
  bool balance_columns = true;
  // Rays per (leaf, partly occluded ancestor link) for the leaves' own
  // visibility in the final operator (TransportOperator, "Leaf
  // visibility"), 0..1024; 0 leaves them the ancestors' average.
  int leaf_visibility_samples = 4;
  // Per light (scene order; empty or shorter: none), the narrowest beam, as
  // a cos^n exponent >= 0, that a spot's direct light on the leaves must
  // resolve besides its own (DirectLightQuadrature::ForLeaves): an optimiser
  // that may narrow a beam passes its bound.
  std::vector<double> spot_exponents;
  // Worker threads for refinement and gathering, >= 1 (results do not
  // depend on it).
  int threads = 1;
  // Called by SolveRadiosity after the first linking and each refinement
  // pass (phase "refinement", steps = 1 + max_refinement_passes, an upper
  // bound; detail: leaves, links, links refined), at most about once a
  // second during a long linking (same phase and step, done false), and
  // around the final solve
  // (phase "solve"), on the calling thread. Empty: no progress.
  ProgressCallback progress;

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

enum class SolveOutcome { kConverged, kNotConverged };
const char* ToString(SolveOutcome outcome);

struct RadiositySummary {
  SolveOutcome outcome = SolveOutcome::kNotConverged;
  int channels = 0;  // 1 for a grey scene, else 3.
  int refinement_passes = 0;
  int elements = 0;  // All tree nodes.
  int leaves = 0;
  int64_t links = 0;  // Element and cluster links with non-zero transport.
  int64_t light_links = 0;
  int clusters = 0;                  // Cluster nodes above the input triangles.
  int64_t cluster_links = 0;         // Links with a cluster at one end (in `links`).
  bool link_budget_reached = false;  // max_links stopped refinement somewhere.
  int64_t visibility_tests = 0;      // Ray segments cast (links, light links, direct light).
  // Leaf pieces of the direct light (direct_light.h) and those a spot's beam
  // could not resolve within its level cap (less accurate; 0 expected).
  int64_t direct_light_pieces = 0;
  int64_t unresolved_direct_light_pieces = 0;
  int solver_iterations = 0;        // BiCGSTAB iterations, all channels, all passes.
  int sweeps = 0;                   // Transport applications, all channels, all passes.
  double relative_residual = -1.0;  // Final solve, worst channel.
  bool rows_normalized = false;
  bool columns_balanced = false;      // Asked for and converged (TransportOperator).
  int64_t leaf_visibility_pairs = 0;  // (Leaf, partial ancestor link) pairs re-cast.
  int balance_iterations = 0;         // Sinkhorn iterations of the final operator.
  double balance_error = 0.0;         // Worst relative column-sum error they reached.
  double setup_time_s = -1.0;         // Ray-caster build.
  double light_time_s = -1.0;         // Light links.
  double refine_time_s = -1.0;        // Element links (form factors + visibility).
  double solve_time_s = -1.0;         // Linear solves.
  double total_time_s = -1.0;

  // One line: "converged: 1234 leaves, 56789 links, 42 sweeps, residual 3e-8, 0.41 s".
  std::string BriefReport() const;
  // Every field, one per line.
  std::string FullReport() const;
};

// Per-surface and per-light parameters that the optimiser changes without
// touching the geometry. `FromScene` reads them from a scene.
struct LightingParameters {
  std::vector<Rgb> surface_reflectance;         // Per surface.
  std::vector<Rgb> surface_exitance_lm_per_m2;  // Per surface, emitted.
  std::vector<double> light_flux_lm;            // Per light.
  static LightingParameters FromScene(const Scene& scene);
};

// The refined hierarchy and its solution.
class RadiositySolution {
 public:
  const Scene& scene() const { return scene_; }
  const ElementForest& forest() const { return *forest_; }
  const TransportOperator& transport() const { return *transport_; }
  const RayCaster& ray_caster() const { return *caster_; }
  const std::vector<LightLink>& light_links() const { return light_links_; }
  // The direct-light samples on the leaves (slot order), shadow rays cast once.
  const DirectLightQuadrature& direct_light() const { return *direct_light_; }
  int channels() const { return channels_; }

  // Per leaf slot (TransportOperator::leaves()), per channel (3 columns;
  // a grey solve copies channel 0): radiosity (lm/m²), total incident
  // illuminance (lux) and its direct part from point/spot lights.
  const Eigen::MatrixX3d& leaf_radiosity() const { return leaf_radiosity_; }
  const Eigen::MatrixX3d& leaf_irradiance() const { return leaf_irradiance_; }
  const Eigen::MatrixX3d& leaf_direct_irradiance() const { return leaf_direct_irradiance_; }
  // Photometric (Y) radiosity of every element (tree nodes too): pulled means.
  Eigen::VectorXd ElementRadiosityY() const;
  // Σ over leaves A (1 - ρ) H in lm (Y): the flux absorbed by surfaces.
  double AbsorbedFluxLm() const;
  const LightingParameters& parameters() const { return parameters_; }

  // Re-solves (1) on the same hierarchy with new parameters, starting from
  // the current solution. Fills `summary`'s solver fields.
  Status Resolve(const LightingParameters& parameters, const RadiosityOptions& options,
                 RadiositySummary* summary);

 private:
  friend StatusOr<RadiositySolution> SolveRadiosity(const Scene&, const RadiosityOptions&,
                                                    RadiositySummary*);
  Status SolveChannels(const RadiosityOptions& options, RadiositySummary* summary);

  Scene scene_;
  std::shared_ptr<RayCaster> caster_;
  std::shared_ptr<ElementForest> forest_;
  std::shared_ptr<TransportOperator> transport_;
  std::vector<LightLink> light_links_;
  // Null during the intermediate refinement passes (light links serve).
  std::shared_ptr<const DirectLightQuadrature> direct_light_;
  LightingParameters parameters_;
  int channels_ = 3;
  Eigen::MatrixX3d leaf_radiosity_;
  Eigen::MatrixX3d leaf_irradiance_;
  Eigen::MatrixX3d leaf_direct_irradiance_;
};

// Builds the hierarchy for `scene`, refines it and solves. `summary` may be
// null. Errors: InvalidArgument for bad options, Unavailable when the ray
// caster cannot be built. Not converging is not an error (summary.outcome).
StatusOr<RadiositySolution> SolveRadiosity(const Scene& scene, const RadiosityOptions& options,
                                           RadiositySummary* summary);

// Solves (I - diag(rho) K) x = rhs for one channel with BiCGSTAB, starting
// from `x` (its size must be the leaf count). Returns the iteration count
// and writes the relative residual: the true one, ‖rhs − A x‖ / ‖rhs‖. When
// BiCGSTAB's recursive residual has met the tolerance and the true one has
// not, it restarts from the true residual, within max_iterations in all
// (as SolveTransportSystems, block_solver.h).
[[nodiscard]] int SolveTransportSystem(const TransportOperator& transport,
                                       const Eigen::VectorXd& rho, const Eigen::VectorXd& rhs,
                                       double tolerance_relative, int max_iterations,
                                       Eigen::VectorXd* x, double* relative_residual);

struct ChannelSolveResult {
  int iterations = 0;  // BiCGSTAB iterations (two transport applications each).
  double relative_residual = 0.0;
  bool converged = false;  // relative_residual <= the tolerance asked for.
};

// One colour channel of (1) on the leaves, the kernel of SolveRadiosity and
// of the optimiser's LightingModel: solves
//   (I - diag ρ K) B = E + ρ H^lights
// starting from *radiosity (warm start; resized to zero if its size is not
// the leaf count), then writes *irradiance = K B + H^lights. Internal if the
// solve produced non-finite values.
[[nodiscard]] StatusOr<ChannelSolveResult> SolveChannel(
    const TransportOperator& transport, const Eigen::VectorXd& rho,
    const Eigen::VectorXd& emission_lm_per_m2, const Eigen::VectorXd& direct_lux,
    double tolerance_relative, int max_iterations, Eigen::VectorXd* radiosity,
    Eigen::VectorXd* irradiance);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_RADIOSITY_H_
