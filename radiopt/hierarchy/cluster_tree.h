// One cluster hierarchy over all input triangles (hierarchy/).
//
// Smits, Arvo & Greenberg (1994) and Sillion (1995): links between groups of
// triangles ("clusters") replace the links between every facing pair of input
// triangles, so the initial linking costs O(n log n) instead of O(n²).
// The tree is a binary bounding-volume hierarchy over the roots of an
// ElementForest (the input triangles): each cluster splits its triangles at
// the median centroid along the longest axis of their centroids' box, down
// to at most kLeafSize triangles. The element trees below the roots (4-way
// subdivision) are unchanged; a cluster's contents are roots only.
//
// Storage: clusters in one vector, a parent before its children (a forward
// loop visits parents first: push; a backward loop children first: pull).
// `roots()` permutes the root elements so that every cluster's contents are
// the contiguous range [root_begin, root_end) of it; a leaf cluster's
// children are that range, an interior cluster's are the clusters
// first_child and first_child + 1.
//
// Memory: sizeof(Cluster) = 80 bytes (the box's six doubles dominate),
// about n/2 clusters for n input triangles, plus 16 bytes per root
// (permutation, cumulative area, leaf cluster) and 104 for its geometry.
//
// Thread safety: immutable after construction; const access from any thread.
#ifndef RADIOPT_HIERARCHY_CLUSTER_TREE_H_
#define RADIOPT_HIERARCHY_CLUSTER_TREE_H_

#include <vector>

#include "radiopt/base/types.h"
#include "radiopt/hierarchy/element_tree.h"

namespace radiopt {

struct Cluster {
  Vec3 lower = Vec3::Zero();  // Axis-aligned bounds of its triangles.
  Vec3 upper = Vec3::Zero();
  double area_m2 = 0.0;  // Total area of its triangles.
  // Smallest cosine between a triangle's normal and the area-weighted mean
  // normal (1: all parallel; -1 when the mean is zero).
  double normal_cos = -1.0;
  Vec3 normal = Vec3::Zero();  // Area-weighted mean unit normal (0 if none).
  int parent = -1;             // -1 for the root cluster.
  int first_child = -1;        // -1 for a leaf cluster; else clusters first_child, +1.
  int root_begin = 0;          // Its triangles: roots()[root_begin .. root_end).
  int root_end = 0;

  bool is_leaf() const { return first_child < 0; }
};

// A root's geometry, as the cluster links' samples and the rows' exact
// views read it.
struct ClusterRoot {
  Triangle triangle;
  Vec3 unit_normal = Vec3::Zero();
  int input_triangle = -1;
};

class ClusterTree {
 public:
  // Most input triangles in a leaf cluster.
  static constexpr int kLeafSize = 4;

  // Over the roots of `forest` (reads them only; later subdivision of the
  // forest does not change the tree). No clusters when there are no roots.
  explicit ClusterTree(const ElementForest& forest);

  int size() const { return static_cast<int>(clusters_.size()); }
  // Cluster 0 is the root cluster (when size() > 0).
  const Cluster& operator[](int c) const { return clusters_[c]; }
  // Root element ids, permuted so that each cluster's are contiguous.
  const std::vector<int>& roots() const { return roots_; }
  // Cumulative area: cumulative_area()[k] = Σ area of roots()[0 .. k), so
  // sampling a cluster's triangles by area is a binary search.
  const std::vector<double>& cumulative_area() const { return cumulative_area_; }
  // The roots' geometry in roots() order: a cluster's triangles are read
  // one after another, not a cache miss each across the forest (README,
  // Scaling: "The partitioned 100k building in 49 s").
  const std::vector<ClusterRoot>& root_geometry() const { return root_geometry_; }
  // The leaf cluster holding root element `root`.
  int LeafClusterOf(int root) const { return leaf_of_root_[root]; }

 private:
  std::vector<Cluster> clusters_;
  std::vector<int> roots_;
  std::vector<double> cumulative_area_;
  std::vector<ClusterRoot> root_geometry_;
  std::vector<int> leaf_of_root_;
};

// Squared distance between two axis-aligned boxes (0 when they overlap).
double BoxDistanceSquared(const Vec3& lower_a, const Vec3& upper_a, const Vec3& lower_b,
                          const Vec3& upper_b);

// Upper bound on the flux (lm) that surfaces of total area `source_area_m2`
// and mean radiosity `source_radiosity` (lm/m²) inside box S send to
// surfaces of total area `receiver_area_m2` inside box R, whatever their
// orientations and occluders: every source point y sends B(y) dA_y F(y, R)
// with the point form factor F <= min(1, A_R / (π d²)) (both cosines <= 1,
// every distance >= d, the distance between the boxes), so the transfer is
// at most B A_S min(1, A_R / (π d²)); infinite when the boxes touch.
double ClusterTransferBound(const Vec3& receiver_lower, const Vec3& receiver_upper,
                            double receiver_area_m2, const Vec3& source_lower,
                            const Vec3& source_upper, double source_area_m2,
                            double source_radiosity);

// A link end for OrientedClusterTransferBound: its box, area and normal
// cone (every front normal within the angle acos(normal_cos) of the unit
// `normal`; normal_cos <= -1: any orientation).
struct BoundedNode {
  Vec3 lower, upper;
  double area_m2 = 0.0;
  Vec3 normal = Vec3::Zero();
  double normal_cos = -1.0;
};

// ClusterTransferBound with the cosines bounded too (Sillion 1995; Gibson &
// Hubbold 1996): every direction from a source point to a receiver point is
// within β of the axis between the boxes' centres, sin β = (r_R + r_S) / L
// (bounding-sphere radii, centre distance L), so the source cosine is at
// most cos(max(0, γ_S − α_S − β)), γ_S the angle between the source's mean
// normal and the axis, α_S its cone's half-angle; the same at the receiver.
// Then F(y, R) <= A_R c_S c_R / (π d²) and the transfer is at most
// B A_S min(1, A_R c_S c_R / (π d²)): never below the true transfer, 0 when
// either end faces wholly away, never above ClusterTransferBound.
double OrientedClusterTransferBound(const BoundedNode& receiver, const BoundedNode& source,
                                    double source_radiosity);

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_CLUSTER_TREE_H_
