#include "radiopt/hierarchy/cluster_tree.h"

#include <algorithm>
#include <limits>

namespace radiopt {

ClusterTree::ClusterTree(const ElementForest& forest) {
  const int n = forest.root_count();
  roots_.resize(n);
  leaf_of_root_.assign(n, -1);
  if (n == 0) {
    cumulative_area_.assign(1, 0.0);
    return;
  }
  std::vector<Vec3> centroid(n);
  for (int r = 0; r < n; ++r) {
    roots_[r] = r;
    centroid[r] = forest[r].triangle.Centroid();
  }
  clusters_.reserve(n);
  clusters_.emplace_back();
  clusters_[0].root_begin = 0;
  clusters_[0].root_end = n;
  // Clusters in creation order; children are created (and split) after
  // their parent, so indices grow downwards.
  for (int c = 0; c < static_cast<int>(clusters_.size()); ++c) {
    const int begin = clusters_[c].root_begin, end = clusters_[c].root_end;
    Vec3 lower = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 upper = -lower;
    Vec3 centre_lower = lower, centre_upper = upper;
    double area = 0.0;
    for (int k = begin; k < end; ++k) {
      const Element& e = forest[roots_[k]];
      for (int v = 0; v < 3; ++v) {
        lower = lower.cwiseMin(e.triangle.vertex(v));
        upper = upper.cwiseMax(e.triangle.vertex(v));
      }
      centre_lower = centre_lower.cwiseMin(centroid[roots_[k]]);
      centre_upper = centre_upper.cwiseMax(centroid[roots_[k]]);
      area += e.area_m2;
    }
    Vec3 normal = Vec3::Zero();
    for (int k = begin; k < end; ++k)
      normal += forest[roots_[k]].area_m2 * forest[roots_[k]].unit_normal;
    double normal_cos = -1.0;
    if (normal.norm() > 0.0) {
      normal.normalize();
      normal_cos = 1.0;
      for (int k = begin; k < end; ++k)
        normal_cos = std::min(normal_cos, normal.dot(forest[roots_[k]].unit_normal));
    }
    clusters_[c].normal_cos = normal_cos;
    if (normal_cos > -1.0) clusters_[c].normal = normal;
    clusters_[c].lower = lower;
    clusters_[c].upper = upper;
    clusters_[c].area_m2 = area;
    if (end - begin <= kLeafSize) {
      for (int k = begin; k < end; ++k) leaf_of_root_[roots_[k]] = c;
      continue;
    }
    int axis = 0;
    (centre_upper - centre_lower).maxCoeff(&axis);
    const int middle = begin + (end - begin) / 2;
    std::nth_element(
        roots_.begin() + begin, roots_.begin() + middle, roots_.begin() + end, [&](int a, int b) {
          return centroid[a][axis] != centroid[b][axis] ? centroid[a][axis] < centroid[b][axis]
                                                        : a < b;
        });
    const int first = static_cast<int>(clusters_.size());
    clusters_[c].first_child = first;
    Cluster left, right;
    left.parent = right.parent = c;
    left.root_begin = begin;
    left.root_end = right.root_begin = middle;
    right.root_end = end;
    clusters_.push_back(left);
    clusters_.push_back(right);
  }
  cumulative_area_.assign(n + 1, 0.0);
  for (int k = 0; k < n; ++k)
    cumulative_area_[k + 1] = cumulative_area_[k] + forest[roots_[k]].area_m2;
  root_geometry_.reserve(n);
  for (int root : roots_) {
    const Element& e = forest[root];
    root_geometry_.push_back({e.triangle, e.unit_normal, e.input_triangle});
  }
}

double BoxDistanceSquared(const Vec3& lower_a, const Vec3& upper_a, const Vec3& lower_b,
                          const Vec3& upper_b) {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::max({0.0, lower_b[i] - upper_a[i], lower_a[i] - upper_b[i]});
    d2 += gap * gap;
  }
  return d2;
}

double ClusterTransferBound(const Vec3& receiver_lower, const Vec3& receiver_upper,
                            double receiver_area_m2, const Vec3& source_lower,
                            const Vec3& source_upper, double source_area_m2,
                            double source_radiosity) {
  const double d2 = BoxDistanceSquared(receiver_lower, receiver_upper, source_lower, source_upper);
  if (!(d2 > 0.0)) return std::numeric_limits<double>::infinity();
  return source_radiosity * source_area_m2 * std::min(1.0, receiver_area_m2 / (kPi * d2));
}

namespace {

// Largest cosine between a front normal within `cone_cos` of `normal` and a
// direction within `beta` of unit `axis`.
double MaxCosine(const Vec3& normal, double cone_cos, const Vec3& axis, double beta) {
  if (!(cone_cos > -1.0) || normal.squaredNorm() == 0.0) return 1.0;
  const double gamma = std::acos(std::clamp(normal.dot(axis), -1.0, 1.0));
  const double alpha = std::acos(std::clamp(cone_cos, -1.0, 1.0));
  const double gap = gamma - alpha - beta;
  if (gap <= 0.0) return 1.0;
  if (gap >= 0.5 * kPi) return 0.0;
  return std::cos(gap);
}

}  // namespace

double OrientedClusterTransferBound(const BoundedNode& receiver, const BoundedNode& source,
                                    double source_radiosity) {
  const double d2 = BoxDistanceSquared(receiver.lower, receiver.upper, source.lower, source.upper);
  if (!(d2 > 0.0)) return std::numeric_limits<double>::infinity();
  const Vec3 centre_r = 0.5 * (receiver.lower + receiver.upper);
  const Vec3 centre_s = 0.5 * (source.lower + source.upper);
  const double radii =
      0.5 * ((receiver.upper - receiver.lower).norm() + (source.upper - source.lower).norm());
  const Vec3 between = centre_r - centre_s;
  const double length = between.norm();
  double cos_s = 1.0, cos_r = 1.0;
  if (length > radii) {
    const Vec3 axis = between / length;
    const double beta = std::asin(std::min(1.0, radii / length));
    cos_s = MaxCosine(source.normal, source.normal_cos, axis, beta);
    cos_r = MaxCosine(receiver.normal, receiver.normal_cos, -axis, beta);
  }
  return source_radiosity * source.area_m2 *
         std::min(1.0, receiver.area_m2 * cos_s * cos_r / (kPi * d2));
}

}  // namespace radiopt
