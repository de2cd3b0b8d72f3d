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
// Clustering (Smits, Arvo & Greenberg 1994; Sillion 1995), on by default
// (`clustering`; see "Accuracy" below and the README's "Scaling"):
// instead of first pairing every facing pair of input triangles (O(n²)
// links), refinement starts from one self-link of the root cluster of a
// ClusterTree (cluster_tree.h) over the input triangles. A cluster's
// self-link is always split into the pairs of its children; any other link
// with a cluster end is accepted while the conservative bound
//     B_S,max A_S min(1, A_R c_S c_R / (π d²))       [lm]
// (OrientedClusterTransferBound; B_S,max the brightest estimate in the
// source, so the bound also covers the error of sending the source's mean;
// d the distance between the bounding boxes, infinite when they touch;
// c_S, c_R bounds on the cosines from the normal cones; 0 when an element
// end faces away from the other box) is below the same threshold as the BF oracle and its cluster
// ends are flat (every triangle's normal within ~2.6° of their mean: transport through a cluster is
// isotropic, so a cluster of a chair's bright seat and dark underside must not send their mean to
// the ceiling; a non-flat source or receiver may where its mean's error is bounded, "Non-flat
// sources" below);
// else a cluster end is split (of two clusters, one that is not flat, else the
// larger). Pairs of two elements go to the triangle code above (form factor, facing test,
// visibility, the partial-visibility split). An accepted cluster link's coefficient is a Monte
// Carlo estimate: 16 point pairs, stratified by area over both ends, cos θ_R cos θ_S / (π r²) with
// one visibility ray each; the samples and rays depend on the unordered pair only, so the links R
// <- S and S <- R are exactly reciprocal (A_R F_RS = A_S F_SR, equal visibility), and the estimate
// is clamped into the bound (A_R F_RS <= A_S min(1, A_R / (π d²))). A pair is dropped for a zero
// bound only when it is zero at unit radiosity (the ends cannot face): a dark source is still
// seen, and every leaf's row normalisation needs all it sees (solve/transport.h).
// Re-examination passes apply the bound with the new estimate and split cluster links that fail
// it. Transport through clusters is isotropic (solve/transport.h).
//
// Non-flat sources (`cluster_source_error_factor`, 0.01 by default): a
// cluster S sends its area-weighted mean B̄ over a link to R, where the true
// transfer is Σ_c A_c F_cR B_c over its input triangles c. The error is
// Σ_c A_c F_cR (B_c − B̄); as Σ_c A_c (B_c − B̄) = 0 and 0 <= F_cR <= F̂ (the
// oriented point form factor bound of OrientedClusterTransferBound, per unit
// source area, with visibility <= 1), it is at most F̂ D_S / 2 with
// D_S = Σ_c A_c |B_c − B̄| (the estimate's spread over the cluster; 0 when
// it is uniform, whatever the orientations). Where that fails, the same
// over its two child clusters, whose narrower cones may face away from R:
// F̂_1 D_1 / 2 + F̂_2 D_2 / 2 + |δ| max(F̂_1, F̂_2), δ = A_1 (B̄_1 − B̄) (the
// error within each child plus that of the children's means). A non-flat
// source is accepted when either is at most the factor times the
// threshold, besides the flux bound; else it is split.
//
// Non-flat receivers (the same factor): a cluster R that takes a link from
// S gathers its mean irradiance Ē and pushes it to every input triangle c
// alike, where c's own is E_c = F_cS V_c B_S. The pushed flux is right in
// total, Σ_c A_c Ē = Σ_c A_c E_c; its error per triangle sums to
// Σ_c A_c |E_c − Ē|, at most A_R Ê / 2 for values in [0, Ê] (half at Ê,
// half at 0), Ê the oriented bound per unit area with the source's
// brightest estimate: half the link's flux bound. No estimate of the
// triangles' views makes it smaller (visibility can take any of them to
// 0), so a non-flat receiver is accepted when half the flux bound is at
// most the factor times the threshold (a link 2F times below the
// threshold: far and dim), else split like a non-flat source. A link with
// non-flat clusters at both ends may err by F × the threshold at each.
//
// Accuracy: the estimates' sampling error and the isotropic push (a leaf
// receives its cluster's mean view of a source, not its own) do not reach
// the leaves' row sums: the row normalisation in solve/transport.h gives
// every leaf its exact view of its cluster links' sources, so a closed
// furnace of 768 triangles reaches E / (1 − ρ) at every leaf within 1e-3 at
// ρ = 0.5 and 0.99 (solve/clustered_radiosity_test.cc; the estimates alone
// gave −3.7 % .. +5.2 % at ρ = 0.5), and reciprocity lets column balancing
// converge (the box absorbs what it emits). What remains is the
// distribution of each row among its sources, bounded per link by the
// oracle like the element links' (on the default room the clustered answer
// is within 0.13 % of the unclustered one per surface mean, 0.024 %
// area-weighted, well inside the unclustered answer's own noise of 1.1 %
// between two visibility seeds).
//
// max_links: a link that would be split is kept where it is when the links
// accepted and queued would pass the budget. Two things are never coarsened:
// a cluster's self-link (it carries no light; its children pairs do), and
// the unclustered algorithm's initial pairing of facing input triangles
// (the budget then binds only on later splits).
//
// Near field: the BF oracle judges an element pair by both ends' quadrature,
// B_j max(A_i F_ij, A_j F_ji). The receiver's few points alone miss a small
// source a centimetre in front of part of a large receiver (a wall behind a
// television or a painting): at the wall's points the set is seen edge-on
// or from afar, F_ij is near 0, and the pair was accepted at the input
// triangles, so the wall's leaves behind the set had almost no link to the
// surface that fills their view; the row normalisation then scaled their
// other links (the room, seen through the set with their ancestors'
// visibility) up to the missing view, and the dark gap shone. The source's
// points see the wall filling its view, so the pair is split until both
// estimates are below the threshold. Cost: one more form factor per pair.
//
// Near occluders (`near_occluder_bf_factor`, off by default): a lamp 2 cm
// below the ceiling, a painting 1 cm in front of a wall cover part of the
// element behind them. Every link to such an element is partly occluded
// the same way (the covered part sees almost nothing), and a leaf takes its
// ancestor's visibility both as a receiver and, uncorrected, as a source: a
// bright leaf beside the lamp sends with the mean over the dark part above
// it (ceiling leaves of the privacy design sent 0.66 of what they see, and
// the design lost 3.5 % of its light). With the option, an end of an
// accepted link that rays along its normal find covered in part (a
// fraction f of 15 points have an occluder within reach, 0 < f < 1) is
// split while the link's BF, with the source's brightest estimate and
// weighed by 4 f (1 - f), exceeds the fraction of the threshold, whatever
// the probes' visibility (all probes blocked by the lamp does not make the
// sliver beside it dark). The weight is the share of the BF that inherited
// visibility misplaces (2 f (1 - f): the covered part takes the bare part's
// view and the other way round), 1 at f = 1/2, so an element covered or
// bare over a sliver only is not split down to the sliver's edge: on the
// default room it cuts the option's extra links by 37 % (README, "Truth
// suite"). CoveredProbes costs 15 short rays per element, once.
//
// Memory: sizeof(Link) = 24 bytes (its form factor double dominates), in
// the refiner; the transport keeps 20 bytes per link (source id, F, F V).
// sizeof(Element) = 128 bytes (the triangle's nine doubles and the normal
// dominate), plus 16 bytes per element in the transport. Clusters: see
// cluster_tree.h (72 bytes each, about one per two input triangles).
//
// Thread safety: a Refiner is used from one thread; it parallelises
// internally over `threads`.
#ifndef RADIOPT_HIERARCHY_LINKS_H_
#define RADIOPT_HIERARCHY_LINKS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/hierarchy/cluster_tree.h"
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
  // Near occluders (above): a link with an end that something covers in
  // part within `near_occluder_distance_m` in front of it has that end split
  // while its BF, taken with the source's brightest estimate and weighed by
  // the covered fraction, exceeds this fraction of the threshold, in [0, 1];
  // 0 is off (the default: on, at 0.1, 0.2 or 0.3, the default goals'
  // optimisation stops after 29 iterations at energy 0.0187, the local
  // minimum of earlier builds, where off it goes on to 0.0054 by 250).
  // Measured with clustering on (README, "The covered-fraction weight"),
  // off -> 0.2: default room L1 0.87 % -> 0.68 % (Television
  // +15.5 % -> +2.1 %, Painting +5.7 % -> +2.0 %, absorbed/emitted
  // 0.9992 -> 0.9968, true 0.9990), SPLASH-2 1.81 % -> 1.73 %
  // (absorbed/emitted 0.962 -> 0.969, true 0.973), for 1.26x the default
  // room's links and about 1.2x its solve time on one thread; the privacy
  // design (unclustered) 3.1 % -> 2.5 %. 0.1 is closer to the truth
  // (unclustered 0.67 %, 0.9987; privacy 2.1 %) but about 1.5x the time.
  double near_occluder_bf_factor = 0.0;
  // How far in front of an element (along its normal, at most its size
  // sqrt(A)) an occluder counts as covering it, > 0.
  double near_occluder_distance_m = 0.1;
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
  // Non-flat cluster sources ("Non-flat sources" above), in [0, 1]: a
  // cluster whose triangles face different ways may send its mean radiosity
  // over a link when, besides the link's flux bound, the bound on the error
  // of sending that mean is at most this fraction of the threshold, and
  // receive one when half the flux bound is ("Non-flat receivers"). 0: only
  // flat clusters send; 1 bounds the flux alone (the bound on the error
  // never exceeds it), the mean's error unchecked.
  double cluster_source_error_factor = 0.01;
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
  // The form factor the BF oracle judged the link by (element links):
  // max(F_ij, F_ji A_j / A_i), the receiver's and the source's quadrature
  // (hierarchy/links.cc, RefinePairs). Fits the record's padding.
  float oracle_form_factor = 0.0f;
};

// Node ids of cluster links: an id >= 0 is an element of the forest, an id
// <= -2 is cluster ClusterOfNode(id) of the refiner's ClusterTree (-1 stays
// "none"). Element links (both ends elements) are in Refiner::links();
// links with a cluster at one end or both are in Refiner::cluster_links(),
// as Link records whose form_factor is the area-averaged unoccluded form
// factor from the receiver (its whole area) to the source and whose
// visibility is the visible fraction of it, both estimated by Monte Carlo.
inline bool IsClusterNode(int node) { return node <= -2; }
inline int ClusterNode(int cluster) { return -2 - cluster; }
inline int ClusterOfNode(int node) { return -2 - node; }

// Box, area and normal cone of node `node` (an element of `forest` or a
// cluster of `clusters`).
BoundedNode NodeBounds(const ElementForest& forest, const ClusterTree& clusters, int node);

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
  int64_t cluster_bounds = 0;        // Cluster transfer bounds evaluated.
  bool link_budget_reached = false;  // max_links kept a link from being split.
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

  // First call: links every facing pair of input triangles (with
  // clustering: refines the root cluster's self-link instead), refined against
  // `radiosity_y` (one photometric radiosity per element, lm/m²; elements
  // past its end take their nearest listed ancestor's value). The oracle's
  // threshold scales with Σ B A over the roots, so a highly reflective room
  // (B ≫ E) is not refined more than a dark one. Later calls re-examine existing links against
  // the new estimate and refine those that fail the oracle. Returns the
  // number of links replaced by finer ones.
  int64_t LinkElements(const std::vector<double>& radiosity_y);

  const std::vector<Link>& links() const { return links_; }
  // Links with a cluster at one end (empty without clustering).
  const std::vector<Link>& cluster_links() const { return cluster_links_; }
  // The cluster hierarchy (null without clustering).
  const ClusterTree* cluster_tree() const { return clusters_.get(); }
  const std::vector<LightLink>& light_links() const { return light_links_; }
  const RefinementSummary& summary() const { return summary_; }
  // Called (on the calling thread) after each refinement batch, so a long
  // linking can report progress; keep it cheap. Empty: none.
  void SetBatchCallback(std::function<void()> callback) { batch_callback_ = std::move(callback); }

 private:
  struct Candidate {
    int receiver;
    int source;
  };
  // Breadth-first refinement of `pending` pairs; accepted links are appended.
  void RefinePairs(std::vector<Candidate> pending, const std::vector<double>& radiosity_y);
  void RefineLight(int light, std::vector<int> receivers);
  // Breadth-first refinement of pairs with a cluster at one end or both;
  // pairs of elements they split into go to RefinePairs.
  void RefineClusterPairs(std::vector<Candidate> pending, const std::vector<double>& radiosity_y);
  // Upper bound on the flux (lm) `source` sends to `receiver`; with
  // `unit_radiosity`, were the source's radiosity 1 (0: they cannot face).
  double TransferBound(int receiver, int source, bool unit_radiosity = false) const;
  // Whether cluster or element `source` may send its mean to `receiver`:
  // flat, or (cluster_source_error_factor > 0) its mean's error bound
  // within the factor times the threshold ("Non-flat sources").
  bool SourceMayTakePart(int receiver, int source) const;
  // Whether cluster or element `receiver` may take a link whose flux bound
  // is `bound` and push its mean irradiance to its triangles: flat, or
  // (cluster_source_error_factor > 0) half the bound within the factor
  // times the threshold ("Non-flat receivers").
  bool ReceiverMayTakePart(int receiver, double bound) const;
  // Monte Carlo estimates of accepted cluster links, appended when non-zero.
  void EstimateClusterLinks(const std::vector<Candidate>& accepted);
  // How many of kCoverProbes rays along element `e`'s normal, from points
  // spread over it, find something within reach in front of it.
  int CoveredProbes(int e) const;
  // Whether splitting one more link into `children` would pass max_links,
  // with `committed` links already accepted or queued.
  bool OverBudget(int64_t committed, int children);

  const Scene& scene_;
  ElementForest* forest_;
  const RayCaster* caster_;
  RefinementOptions options_;
  double threshold_lm_ = 0.0;
  std::vector<Link> links_;
  std::unique_ptr<ClusterTree> clusters_;
  std::vector<Link> cluster_links_;
  // Area-weighted mean of the roots' estimates per cluster (this call's).
  std::vector<double> cluster_estimate_;
  // The largest estimate below each root and in each cluster (this call's).
  std::vector<double> root_brightest_, cluster_brightest_;
  // Per cluster, D_S = Σ_roots A |B − B̄| of this call's estimates ("Non-flat sources").
  std::vector<double> cluster_spread_;
  // Links queued by RefineClusterPairs while RefinePairs runs (budget).
  int64_t queued_links_ = 0;
  std::vector<LightLink> light_links_;
  // The largest estimate below each element listed in this call's estimate.
  std::vector<double> brightest_below_;
  // CoveredProbes per element: -1 not yet known.
  std::vector<int8_t> covered_probes_;
  RefinementSummary summary_;
  bool linked_ = false;
  std::function<void()> batch_callback_;
};

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_LINKS_H_
