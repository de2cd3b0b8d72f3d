// The lighting at a design point and its influence factors (objective/).
//
// For a design vector x (DesignSpace) the model holds, per leaf element of a
// fixed refined hierarchy (a RadiositySolution's), the photometric radiosity
// B (lm/m²) and illuminance H (lux), and — when a gradient is asked for —
// their derivatives with respect to every design-vector entry, the
// influence vectors of Kawai, Painter & Cohen (1993):
//   (I - diag ρ K) ∂B/∂x_j = s_j,    ∂H/∂x_j = K ∂B/∂x_j + ∂H^lights/∂x_j,
// where the "delta shot" s_j is, per colour channel,
//   emission of surface S:     c_S on S's leaves                (× scale)
//   reflectance of surface S:  c_S H on S's leaves              (× scale)
//   flux of light L:           ρ ∂H^L/∂Φ                          (× scale)
//   direction / exponent of L: ρ ∂H^L/∂V, ρ ∂H^L/∂n               (analytic)
// All influence systems are solved together (one traversal of the links per
// sweep for all right-hand sides, solve/block_solver.h), warm-started from
// the least-residual combination of the last three points' vectors
// (WarmStartHistory; the radiosity block likewise, except in a cost-only
// evaluation, which starts from the last solution alone). When only emissions and fluxes are free
// the lighting is affine in x: the vectors are computed once and each later evaluation is a
// weighted sum with no solve at all. A cost-only evaluation computes no influence vectors.
//
// The lighting kernel is solve/'s, shared with SolveRadiosity: each colour
// channel's system is SolveChannel's (radiosity.h), the channels solved as
// one block (solve/block_solver.h), and direct light is the
// solution's DirectLightQuadrature (direct_light.h) on the same leaves —
// quadrature points whose shadow rays were cast once by SolveRadiosity (the
// lights do not move) — so a spot's direction and exponent change H^lights
// analytically:
//   H_i = Σ_k g_k I(θ_k) V_k,   I(θ) = Φ (n+1)/(2π) cos^n θ,  cos θ = V·d_k / |V|.
// At the initial design the model therefore equals SolveRadiosity on the
// same hierarchy, leaf by leaf (lighting_model_test.cc, "KernelMatches").
// The leaves stay those refined for the initial design; radiopt_optimize
// re-solves the final design on a freshly refined hierarchy, and the two
// agree within the refinement's own error (measured in the same test file).
//
// Receivers (calculation points, e.g. EN 12464-1 grid points) are followed
// too: their indirect part is a fixed linear map M of the leaf radiosities
// (solve/calculation_points.h, elements opened at the initial design) and
// their direct part the same analytic function of the light variables as a
// leaf's, with one shadow ray per light cast once:
//   E_p = (M B)_p + Σ_l I_l(θ_p) cos θ_r,p / r_p² V_p   (DirectLightQuadrature::ForPoints),
//   ∂E/∂x_j = M ∂B/∂x_j + ∂E^lights/∂x_j.
//
// Evaluate is memoised on x, for the last two points: the terms of an
// objective all read one state, and an optimiser often goes back one point
// (a line search's best trial before its last, the end of a run after an
// evaluation elsewhere).
// Thread safety: not thread-safe (it caches); use one model per thread.
#ifndef RADIOPT_OBJECTIVE_LIGHTING_MODEL_H_
#define RADIOPT_OBJECTIVE_LIGHTING_MODEL_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "radiopt/base/progress.h"
#include "radiopt/base/status.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct LightingState {
  // Per leaf (TransportOperator slot order), photometric (Y).
  Eigen::VectorXd radiosity_lm_per_m2;
  Eigen::VectorXd illuminance_lux;
  // Leaves × 3: radiosity per linear-RGB channel, lm/m² (a grey model's
  // one channel copied to all three), for rendering the design at x.
  Eigen::MatrixX3d radiosity_rgb_lm_per_m2;
  // Leaves × design entries: column j is ∂/∂x_j. Empty without a gradient.
  Eigen::MatrixXd d_radiosity;
  Eigen::MatrixXd d_illuminance;
  // Per receiver (LightingModel::Create's order): illuminance in lux (Y)
  // and, with a gradient, receivers × design entries ∂E/∂x_j.
  Eigen::VectorXd receiver_illuminance_lux;
  Eigen::MatrixXd d_receiver_illuminance;
  bool has_gradient = false;
  // With has_gradient: whether d_radiosity and d_illuminance were computed
  // (Evaluate's leaf_gradient); without them they are empty.
  bool has_leaf_gradient = false;
};

struct LightingModelOptions {
  // Relative residual of the radiosity solves, in (0, 1). Tight, because
  // line searches compare costs of nearby points.
  double tolerance_relative = 1e-8;
  // Relative residual of the influence solves, in (0, 1). 1e-7 keeps the
  // gradient within central differences' own resolution on the default
  // problem (radiopt_bench --suite=gradient: 3.7e-5 against 2.2e-5 for an
  // exact one; 1e-6 gives 4.4e-4) with about 12 % fewer iterations than 1e-8.
  double influence_tolerance_relative = 1e-7;
  int max_solver_iterations = 1000;
  int threads = 1;
  // Called by Create during set-up: phase "influence factors" once per
  // colour channel solved (detail: the right-hand sides). Empty: no progress.
  ProgressCallback progress;

  Status Validate() const;
};

// What the model did: measured, not hoped for.
struct LightingCounters {
  int64_t evaluations = 0;            // Evaluate calls that computed a state.
  int64_t cost_only_evaluations = 0;  // ... of which without gradient.
  int64_t radiosity_solves = 0;       // Linear solves for B (per channel).
  int64_t influence_solves = 0;       // Influence right-hand sides solved.
  // BiCGSTAB iterations (two transport applications each): lockstep
  // iterations of the channels' radiosity blocks and of the influence blocks.
  int64_t radiosity_iterations = 0;
  int64_t influence_iterations = 0;
  int64_t setup_radiosity_solves = 0;  // During Create (also in the above).
  int64_t setup_influence_solves = 0;
  // Solves that stopped at max_solver_iterations above their tolerance: the
  // state is used (it is finite) but is less accurate than asked for. An
  // influence block counts all its right-hand sides when its worst column
  // missed the tolerance (the block solver reports the worst residual only).
  int64_t unconverged_radiosity_solves = 0;
  int64_t unconverged_influence_solves = 0;
};

class LightingModel {
 public:
  // Reuses `solution`'s refined hierarchy and ray caster. Solves the
  // lighting at space.InitialPoint(). `receivers` are evaluated as
  // ComputePointIlluminance would (InvalidArgument naming a bad point).
  static StatusOr<std::unique_ptr<LightingModel>> Create(
      RadiositySolution solution, DesignSpace space, const LightingModelOptions& options,
      const std::vector<CalculationPoint>& receivers = {});

  // The state at x (size space().size()); recomputed only when x changed
  // or a gradient is newly needed. Without `leaf_gradient` a gradient
  // covers the receivers only (terms that read no leaf: the grid goals),
  // which skips forming the leaves' ∂B/∂x and ∂H/∂x. InvalidArgument if x
  // is infeasible; Internal if the solve produced non-finite values.
  StatusOr<const LightingState*> Evaluate(const double* x, bool with_gradient,
                                          bool leaf_gradient = true);

  const DesignSpace& space() const { return space_; }
  const RadiositySolution& solution() const { return solution_; }
  const LightingCounters& counters() const { return counters_; }
  int leaf_count() const { return static_cast<int>(leaf_area_m2_.size()); }
  int receiver_count() const { return receiver_count_; }
  // Per leaf: area, scene surface, unit normal, and the leaves that share an
  // edge with it on the same surface (for non-uniformity).
  const Eigen::VectorXd& leaf_area_m2() const { return leaf_area_m2_; }
  const std::vector<int>& leaf_surface() const { return leaf_surface_; }
  const std::vector<Vec3>& leaf_normal() const { return leaf_normal_; }
  const std::vector<std::vector<int>>& leaf_neighbours() const { return leaf_neighbours_; }

  ~LightingModel();

 private:
  struct Impl;
  LightingModel(RadiositySolution solution, DesignSpace space, const LightingModelOptions& options);
  Status Compute(const double* x, bool with_gradient, bool leaf_gradient);

  RadiositySolution solution_;
  DesignSpace space_;
  LightingModelOptions options_;
  LightingCounters counters_;
  Eigen::VectorXd leaf_area_m2_;
  std::vector<int> leaf_surface_;
  std::vector<Vec3> leaf_normal_;
  std::vector<std::vector<int>> leaf_neighbours_;
  int receiver_count_ = 0;
  std::unique_ptr<Impl> impl_;
  LightingState state_;
  Eigen::VectorXd state_x_;
  bool state_valid_ = false;
  // The state computed before state_ (kept by Evaluate, see there).
  LightingState earlier_;
  Eigen::VectorXd earlier_x_;
  bool earlier_valid_ = false;
};

}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_LIGHTING_MODEL_H_
