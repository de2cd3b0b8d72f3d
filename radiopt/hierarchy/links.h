// Links between elements and from lights to elements, refined with the BF
// oracle (hierarchy/).
//
// Hanrahan, Salzman & Aupperle (1991): a link i <- j lets receiver element i
// gather B_j F_ij V_ij from source element j. Starting from every pair of
// input triangles that face each other, a link is kept at the coarsest level
// where its BF estimate
//     B_j F_ij A_i   [lm]
// is below `bf_threshold_relative` × (the scene's total radiated flux
// Σ B A, at least the emitted flux); otherwise the
// larger of the two elements (by area, if above the minimum element area) is
// split and its children are linked instead. The oracle reads the current
// radiosity estimate, so refinement iterates with the solve (solve/).
//
// Light links carry the direct illuminance of point and spot lights,
//     H_i = 1/A_i ∫_{A_i} I(θ) cos θ_r / r² V dA       [lux],
// per lumen of the light, integrated with a quadrature rule and one
// visibility ray per quadrature point. A receiver is split while the beam
// could vary across it by more than `light_threshold_relative` × (emitted
// flux): the bound uses the smallest and largest angle between the spot axis
// and the element, so even a narrow beam (n = 1000, ~4° wide) that falls
// between quadrature points is found and resolved.
//
// Thread safety: a Refiner is used from one thread; it parallelises
// internally over `threads`.
#ifndef RADIOPT_HIERARCHY_LINKS_H_
#define RADIOPT_HIERARCHY_LINKS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

struct RefinementOptions {
  // BF oracle threshold as a fraction of the scene's radiated flux, > 0.
  // Smaller refines more; 1e-4 resolves typical rooms to about 2 % of a
  // dense reference (area-weighted surface means), 1e-5 to about 0.1 %.
  double bf_threshold_relative = 1e-4;
  // A partly occluded link (0 < V < 1) is split while its BF exceeds this
  // fraction of the threshold, in (0, 1]; 1 (the default) treats it like any
  // other link. Measured against the reference light tracer (radiopt_bench
  // --suite=truth): 0.1 takes the privacy design from 5.8 % to 2.0 % error
  // and its absorbed/emitted from 0.940 to 0.996 (true 0.997), the default
  // room from 1.89 % to 1.81 % (Television +39 % -> +24 %), but the SPLASH-2
  // room from 1.38 % to 1.79 %, and it costs the default room 1.7x the links
  // and about 2x the time on one thread (over the 1.5x budget), hence off.
  double partial_visibility_bf_factor = 1.0;
  // Elements smaller than this are not split, > 0.
  double min_element_area_m2 = 1e-3;
  // Quadrature points on the receiver for element form factors (1..12).
  int form_factor_quadrature_points = 3;
  // Ray samples per element link.
  VisibilityOptions visibility;
  // Light-link oracle threshold as a fraction of the emitted flux, > 0.
  double light_threshold_relative = 2e-5;
  // Receivers of light links are not split below this area, > 0.
  double min_light_element_area_m2 = 1e-5;
  // Quadrature points per light link (1..12); one shadow ray each.
  int light_quadrature_points = 7;
  // Worker threads, >= 1.
  int threads = 1;
  // Link from one cluster hierarchy over all input triangles
  // (hierarchy/cluster_tree.h) instead of first pairing every facing pair
  // of input triangles; false is the unclustered algorithm.
  bool clustering = true;
  // Budget on element and cluster links, >= 0 (0: none): when reached,
  // refinement keeps links at the level where they are instead of splitting
  // them further, and the summary says so.
  int64_t max_links = 0;

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

struct Link {
  int receiver = -1;
  int source = -1;
  // Unoccluded form factor F_ij from receiver to source.
  double form_factor = 0.0;
  // Unoccluded fraction of the pair, in [0, 1].
  float visibility = 1.0f;
};

struct LightLink {
  int light = -1;
  int receiver = -1;
  // Direct illuminance on the receiver per lumen of the light's flux, with
  // visibility: lux / lm.
  double illuminance_lux_per_lm = 0.0;
};

struct RefinementSummary {
  int passes = 0;
  int64_t links_refined = 0;
  int64_t form_factors_computed = 0;
  int64_t visibility_tests = 0;
  double form_factor_time_s = 0.0;
  double visibility_time_s = 0.0;
  double light_time_s = 0.0;
};

class Refiner {
 public:
  // `scene`, `forest` and `caster` must outlive the refiner; the refiner
  // splits elements of `forest`.
  Refiner(const Scene& scene, ElementForest* forest, const RayCaster* caster,
          const RefinementOptions& options);

  // Links every light to the elements it reaches, splitting receivers where
  // the beam varies. Call once, before LinkElements.
  void LinkLights();

  // First call: links every facing pair of input triangles, refined against
  // `radiosity_y` (one photometric radiosity per element, lm/m²; elements
  // past its end take their nearest listed ancestor's value). The oracle's
  // threshold scales with Σ B A over the roots, so a highly reflective room
  // (B ≫ E) is not refined more than a dark one. Later calls re-examine existing links against
  // the new estimate and refine those that fail the oracle. Returns the
  // number of links replaced by finer ones.
  int64_t LinkElements(const std::vector<double>& radiosity_y);

  const std::vector<Link>& links() const { return links_; }
  const std::vector<LightLink>& light_links() const { return light_links_; }
  const RefinementSummary& summary() const { return summary_; }

 private:
  struct Candidate {
    int receiver;
    int source;
  };
  // Breadth-first refinement of `pending` pairs; accepted links are appended.
  void RefinePairs(std::vector<Candidate> pending, const std::vector<double>& radiosity_y);
  void RefineLight(int light, std::vector<int> receivers);

  const Scene& scene_;
  ElementForest* forest_;
  const RayCaster* caster_;
  RefinementOptions options_;
  double threshold_lm_ = 0.0;
  std::vector<Link> links_;
  std::vector<LightLink> light_links_;
  RefinementSummary summary_;
  bool linked_ = false;
};

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_LINKS_H_
