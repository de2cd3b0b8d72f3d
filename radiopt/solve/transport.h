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
//
// Thread safety: Apply is const and may run concurrently on distinct
// outputs; it parallelises internally over `threads`.
#ifndef RADIOPT_SOLVE_TRANSPORT_H_
#define RADIOPT_SOLVE_TRANSPORT_H_

#include <vector>

#include <Eigen/Core>

#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/links.h"

namespace radiopt {

class TransportOperator {
 public:
  // Builds the compressed link table. With `normalize_rows`, computes the
  // leaves' normalisation factors, integrating with `quadrature_points`
  // (the rule the links were built with).
  TransportOperator(const ElementForest& forest, const std::vector<Link>& links,
                    bool normalize_rows, int quadrature_points, int threads);

  int leaf_count() const { return static_cast<int>(leaves_.size()); }
  int element_count() const { return static_cast<int>(leaf_slot_.size()); }
  // Element index of leaf slot k, and the slot of element e (-1 if not a leaf).
  const std::vector<int>& leaves() const { return leaves_; }
  int leaf_slot(int element) const { return leaf_slot_[element]; }
  // Element links (fully occluded pairs have none).
  int64_t link_count() const { return static_cast<int64_t>(sources_.size()); }
  // Per-leaf factor U/S (all 1 without normalisation).
  const Eigen::VectorXd& normalization() const { return normalization_; }

  // H = K B for one colour channel, both indexed by leaf slot.
  void Apply(const Eigen::VectorXd& leaf_radiosity, Eigen::VectorXd* leaf_irradiance) const;

  // H = K B for several right-hand sides at once (columns), sharing one
  // traversal of the links.
  void ApplyMulti(const Eigen::MatrixXd& leaf_radiosity, Eigen::MatrixXd* leaf_irradiance) const;

  // Area-weighted means of leaf values on every element (pull).
  Eigen::VectorXd PullToElements(const Eigen::VectorXd& leaf_values) const;
  // Sum of a per-element quantity down each tree (push), read at the leaves.
  Eigen::VectorXd PushToLeaves(const Eigen::VectorXd& element_values) const;

 private:
  const ElementForest& forest_;
  int threads_;
  std::vector<int> leaves_;
  std::vector<int> leaf_slot_;
  // Receivers with links, and their links in compressed rows.
  std::vector<int> receivers_;
  std::vector<int> row_begin_;
  std::vector<int> sources_;
  std::vector<double> form_factors_;  // F, unoccluded.
  std::vector<double> coefficients_;  // F V.
  std::vector<int> row_of_element_;   // Row index of an element, or -1.
  Eigen::VectorXd normalization_;
};

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_TRANSPORT_H_
