// The hierarchical transport operator: leaf radiosity -> leaf irradiance
// (solve/).
//
// One application of the link network (Hanrahan, Salzman & Aupperle 1991):
//   pull   B_e = mean of its four children's B, from the leaves up;
//   gather G_i = Σ_{links i<-j} F_ij V_ij B_j on every level;
//   push   H_leaf = Σ over the leaf and its ancestors of G, times the leaf's
//          row-normalisation factor.
// It is linear in the leaf radiosities, so solve/ hands it to a Krylov
// solver, and objective/ reuses it for influence vectors.
//
// Clusters (hierarchy/links.h): with cluster links, three steps run between
// the element pull and the element push, isotropically (Smits, Arvo &
// Greenberg 1994): a cluster's radiosity is the area-weighted mean of its
// input triangles' (cluster pull, after the element pull); the cluster
// links gather into element or cluster receivers; a cluster's gathered
// irradiance is added to every input triangle in it (cluster push, before
// the element push), so the flux it receives is conserved.
//
// Row normalisation: with exact (contour-integral) point form factors, the
// unoccluded view sum U_p of a leaf, integrated at the leaf's own quadrature
// points over the sources of its own and its ancestors' links (which
// partition everything it sees, at least in part), is exact (1 in a closed,
// unoccluded enclosure). The
// hierarchy instead integrates ancestors' links over the ancestors'
// quadrature points, so the leaf's row sum S_p differs from U_p by
// quadrature error. Scaling the leaf's gathered irradiance by U_p / S_p
// removes it; that error would otherwise be multiplied by 1 / (1 - ρ) in a
// highly reflective room. Cost: one form factor per (leaf, ancestor link).
// Cluster links add their (Monte Carlo, pushed) unoccluded form factor to
// S_p, and to U_p the leaf's exact view of their sources: the sum of its
// form factors to every input triangle of a source cluster, at the leaf's
// own quadrature points (ClusterViewSum). So a leaf's row is exact however
// far its cluster links' estimates and isotropic push are from its own view,
// and a closed box of many triangles reaches E / (1 − ρ) at every leaf. Cost:
// one triangle form factor per (leaf, cluster link above it, source
// triangle), counted in cluster_view_form_factors(), but for the source's
// subclusters whose box lies behind the leaf's plane (exactly 0, skipped).
//
// Column balancing: rows being right makes a uniformly lit room right, but
// energy conservation needs the columns: the light a leaf m sends, Σ_l A_l
// K_lm, must be A_m times what m sees (its row sum R_m, by reciprocity
// A_l F_lm = A_m F_ml; 1 in a closed room). Point form factors integrated
// at the receiver do not give that (a 1 % column error became −2.9 % of
// the energy in a closed box at ρ = 0.999, and −7 % in a room lit by a
// narrow beam onto a small spot). With `balance_columns`, Sinkhorn–Knopp
// scaling finds leaf factors d (rows) and s (sources), K' = D_d K D_s, so
// that K' has both the row sums R of the row-normalised operator and the
// area-weighted column sums A ⊙ R: the distribution of light stays the
// links', its total is exact. Cost: a few transport sweeps at set-up. It
// needs reciprocal visibility; where the estimates are not (a furnished
// room: the default scene's row sums range from 0.1 to 1.9), it does not
// converge within bounded factors and the operator stays row-normalised.
//
// Leaf visibility: a leaf gathers through its ancestors' links with their
// visibility, the average over the ancestor. Where that link is partly
// occluded (0 < V < 1), the leaf's own share can be anything from 0 to 1
// (the wall behind a television 3 cm in front of it inherits the wall's
// average view of the ceiling): light leaks into gaps, and the leaf's row
// describes its ancestor rather than itself, so visibility is not
// reciprocal and column balancing cannot converge. With a ray caster in
// LeafVisibilityOptions, each (leaf, partly occluded ancestor link) pair
// gets the leaf's own visibility toward the link's source, estimated with
// `visibility.samples` rays, and the leaf's row is corrected by
// F_as (V_leaf − V_as) B_s: extra entries F_as (V_c − V_parent) in the rows
// of the link receiver's descendants c, re-estimated level by level where
// the parent is still partly occluded (`max_levels` deep), which the push
// sums to F_as V at the leaves, so the gather is unchanged. Links wholly
// visible or hidden at the ancestor are not re-examined (the probe rays
// found no shadow edge across them), nor links with an end that is not an
// element of the forest (clusters), so the cost is at most 4 + 16 ray sets
// per partly occluded link (two levels). On the default room it takes the
// area-weighted L1 error against the reference from 1.89 % to 1.03 % and
// absorbed/emitted from 1.017 to 1.005 (true 0.999; bench/README.md).
//
// Thread safety: Apply is const and may run concurrently on distinct
// outputs; it parallelises internally over `threads`.
#ifndef RADIOPT_SOLVE_TRANSPORT_H_
#define RADIOPT_SOLVE_TRANSPORT_H_

#include <Eigen/Core>
#include <vector>

#include "radiopt/hierarchy/cluster_tree.h"
#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/links.h"

namespace radiopt {

struct LeafVisibilityOptions {
  // Null: leaves inherit their ancestors' visibility (no correction).
  const RayCaster* caster = nullptr;
  // Rays per (leaf, partly occluded ancestor link) pair.
  VisibilityOptions visibility{/*samples=*/4, /*seed=*/1};
  // Levels below a link's receiver that are re-estimated, >= 1; deeper
  // leaves take the deepest estimate above them. On the default room
  // (radiopt_reference --compare, 2 M photons) 1, 2, 3 and unbounded levels
  // give 1.22 %, 1.03 %, 0.96 % and 0.92 % L1 (1.89 % without) for 0.05,
  // 0.14, 0.25 and 0.45 M estimates: 2 keeps the solve within about 1.3×.
  int max_levels = 2;
};

// Where the links go (radiopt_bench --suite=scaling): links by the kind of
// their ends, receiver-source; element links by the level of their finer end
// (0: both are input triangles); cluster links by the input triangles of
// their larger end, bucket b holding [2^b, 2^(b+1)) (an element end counts 1).
struct LinkCensus {
  int64_t element_element = 0;
  int64_t element_cluster = 0;  // Element receiver, cluster source.
  int64_t cluster_element = 0;
  int64_t cluster_cluster = 0;
  std::vector<int64_t> element_links_by_level;
  std::vector<int64_t> cluster_links_by_size;
};

class TransportOperator {
 public:
  // Builds the compressed link table. With `normalize_rows`, computes the
  // leaves' normalisation factors, integrating with `quadrature_points`
  // (the rule the links were built with); with `balance_columns`, then
  // balances the columns (above); with `leaf_visibility.caster`, corrects
  // leaves' rows for their own visibility first (above).
  TransportOperator(const ElementForest& forest, const std::vector<Link>& links,
                    bool normalize_rows, int quadrature_points, int threads,
                    bool balance_columns = false, const LeafVisibilityOptions& leaf_visibility = {},
                    const ClusterTree* clusters = nullptr,
                    const std::vector<Link>* cluster_links = nullptr);

  int leaf_count() const { return static_cast<int>(leaves_.size()); }
  int element_count() const { return static_cast<int>(leaf_slot_.size()); }
  // Element index of leaf slot k, and the slot of element e (-1 if not a leaf).
  const std::vector<int>& leaves() const { return leaves_; }
  int leaf_slot(int element) const { return leaf_slot_[element]; }
  // Element and cluster links (fully occluded pairs have none; the leaf
  // visibility corrections are not links).
  int64_t link_count() const { return link_count_ + static_cast<int64_t>(cluster_sources_.size()); }
  int64_t cluster_link_count() const { return static_cast<int64_t>(cluster_sources_.size()); }
  int cluster_count() const { return static_cast<int>(cluster_area_.size()); }
  // The links counted by kind and level (LinkCensus).
  LinkCensus Census() const;
  // Triangle form factors the row normalisation spent on cluster links.
  int64_t cluster_view_form_factors() const { return cluster_view_form_factors_; }
  // (Leaf, partly occluded ancestor link) pairs given the leaf's own
  // visibility, and the ray segments that cost (0 without a caster).
  int64_t leaf_visibility_pairs() const { return leaf_visibility_pairs_; }
  int64_t leaf_visibility_rays() const { return leaf_visibility_rays_; }
  // Per-leaf row factor: U/S, times the balancing's d (all 1 without either).
  const Eigen::VectorXd& normalization() const { return normalization_; }
  // Per-leaf source factor s of the column balancing (all 1 without it).
  const Eigen::VectorXd& source_scale() const { return source_scale_; }
  // Whether the columns were balanced (asked for, and converged; else the
  // operator is the row-normalised one), the Sinkhorn iterations run and
  // the worst relative column-sum error they reached (0 if not asked for).
  bool balanced() const { return balanced_; }
  int balance_iterations() const { return balance_iterations_; }
  double balance_error() const { return balance_error_; }

  // Area-weighted column sums of the operator, (K^T A)_m / A_m: the flux a
  // leaf's unit radiosity sends to all leaves, per unit of its own area.
  Eigen::VectorXd ColumnSums() const;

  // H = K B for one colour channel, both indexed by leaf slot.
  void Apply(const Eigen::VectorXd& leaf_radiosity, Eigen::VectorXd* leaf_irradiance) const;

  // H = K B for several right-hand sides at once (columns), sharing one
  // traversal of the links.
  void ApplyMulti(const Eigen::MatrixXd& leaf_radiosity, Eigen::MatrixXd* leaf_irradiance) const;
  // The same into a block of the right shape (leaves × the input's
  // columns), e.g. the first columns of a solver's work blocks in place,
  // on `threads` (-1: the operator's own).
  void ApplyMulti(const Eigen::Ref<const Eigen::MatrixXd>& leaf_radiosity,
                  Eigen::Ref<Eigen::MatrixXd> leaf_irradiance, int threads = -1) const;
  // ApplyMulti takes the columns in tiles of this many (its cost is about
  // a tile's per tile, whatever the tile's columns).
  static constexpr int kColumnTile = 8;

  // Area-weighted means of leaf values on every element (pull).
  Eigen::VectorXd PullToElements(const Eigen::VectorXd& leaf_values) const;
  // Sum of a per-element quantity down each tree (push), read at the leaves.
  Eigen::VectorXd PushToLeaves(const Eigen::VectorXd& element_values) const;

 private:
  // K without the leaf factors: gather of Pull(B), pushed to the leaves.
  Eigen::VectorXd ApplyUnscaled(const Eigen::VectorXd& leaf_radiosity) const;
  // Its transpose: w (per leaf) -> K^T w (per leaf).
  Eigen::VectorXd ApplyUnscaledTranspose(const Eigen::VectorXd& leaf_weights) const;
  struct TableEntry {
    int receiver;
    int source;
    double form_factor;  // Unoccluded; 0 for a leaf-visibility correction.
    double coefficient;  // F V, or the correction F_as (V_leaf - V_as).
  };
  // Fills the compressed rows from `entries`; returns each element's
  // unoccluded row sum.
  Eigen::VectorXd BuildTable(std::vector<TableEntry> entries);
  // The corrections of "Leaf visibility", for the table as it stands.
  std::vector<TableEntry> LeafVisibilityCorrections(const LeafVisibilityOptions& options);
  void NormalizeRows(const Eigen::VectorXd& unoccluded_sum, int quadrature_points,
                     const ClusterTree* clusters);
  // Copies the tree, builds the cluster rows and cluster_row_sum_.
  void SetUpClusters(const ClusterTree* clusters, const std::vector<Link>* cluster_links);
  // Cluster transport (Smits, Arvo & Greenberg 1994), isotropic: on element
  // values with `stride` doubles per element (the first `width` used).
  // Pull: a cluster's radiosity is the area-weighted mean of its roots'.
  void PullClusters(const double* radiosity, int stride, int width,
                    double* cluster_radiosity) const;
  // Gather along the cluster links: into `gathered` for element receivers,
  // `cluster_gathered` for cluster receivers; rows (one per receiver) are
  // shared among `threads`.
  void GatherClusters(const double* radiosity, const double* cluster_radiosity, int stride,
                      int width, int threads, double* gathered, double* cluster_gathered) const;
  // Push: a cluster's irradiance reaches every root in it (added to `gathered`).
  void PushClusters(double* cluster_gathered, int stride, int width, double* gathered) const;
  // The leaf's exact unoccluded view of the sources of the cluster links
  // that reach it (its own, its ancestors' and its clusters'), integrated
  // at its `quadrature_points`; adds the form factors spent to `spent`.
  // `roots` are the clusters' roots' geometry (ClusterTree::root_geometry()).
  double ClusterViewSum(int leaf, const ClusterRoot* roots, int quadrature_points,
                        int64_t* spent) const;
  // The three steps, adding the cluster links' irradiance to `gathered`;
  // the gathering on `threads`.
  void ApplyClusters(const double* radiosity, int stride, int width, int threads,
                     double* gathered) const;
  // Their transpose on element weights (collected) into `scattered`.
  void ApplyClustersTranspose(const Eigen::VectorXd& collected, Eigen::VectorXd* scattered) const;
  void BalanceColumns();

  const ElementForest& forest_;
  int threads_;
  std::vector<int> leaves_;
  std::vector<int> leaf_slot_;
  // The forest's parent and first child per element, packed (ApplyMulti
  // walks them once per column tile; the Element records are 100 bytes).
  std::vector<int> parent_, first_child_;
  // Receivers with links, and their links in compressed rows.
  std::vector<int> receivers_;
  std::vector<int> row_begin_;
  std::vector<int> sources_;
  std::vector<double> form_factors_;  // F, unoccluded.
  std::vector<double> coefficients_;  // F V.
  std::vector<int> row_of_element_;   // Row index of an element, or -1.
  std::vector<int> without_row_;      // Elements that receive no link.
  // Clusters (copied from the ClusterTree) and cluster links in compressed
  // rows; receivers and sources are node ids (links.h).
  std::vector<int> cluster_first_child_, cluster_root_begin_, cluster_root_end_;
  std::vector<int> cluster_parent_, cluster_leaf_of_root_;
  // Row of a receiver in the cluster rows, by element and by cluster (-1: none).
  std::vector<int> cluster_row_of_element_, cluster_row_of_cluster_;
  std::vector<double> cluster_area_;
  std::vector<Vec3> cluster_lower_, cluster_upper_;  // Bounds, for ClusterViewSum.
  std::vector<int> cluster_roots_;
  std::vector<double> cluster_root_area_;
  std::vector<int> cluster_receivers_, cluster_row_begin_, cluster_sources_;
  std::vector<double> cluster_coefficients_;  // F V.
  // Per leaf: the unoccluded cluster-link form factors it receives (pushed),
  // the same on both sides of the row normalisation's U / S.
  Eigen::VectorXd cluster_row_sum_;
  Eigen::VectorXd normalization_;
  Eigen::VectorXd source_scale_;
  int64_t link_count_ = 0;  // Without the leaf-visibility corrections.
  int64_t cluster_view_form_factors_ = 0;
  int64_t leaf_visibility_pairs_ = 0;
  int64_t leaf_visibility_rays_ = 0;
  bool balanced_ = false;
  int balance_iterations_ = 0;
  double balance_error_ = 0.0;
};

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_TRANSPORT_H_
