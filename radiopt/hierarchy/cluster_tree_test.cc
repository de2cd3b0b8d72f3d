#include "radiopt/hierarchy/cluster_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <utility>

#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/hierarchy/visibility.h"

namespace radiopt {
namespace {

// A square plate of k × k quads (2k² triangles) at height y, facing up or
// down, with its corner at (x0, y, 0) and side `side`.
std::vector<Triangle> Plate(int k, double x0, double y, double side, bool up) {
  std::vector<Triangle> triangles;
  const double h = side / k;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      const Vec3 a(x0 + i * h, y, j * h), b(x0 + (i + 1) * h, y, j * h),
          c(x0 + (i + 1) * h, y, (j + 1) * h), d(x0 + i * h, y, (j + 1) * h);
      // Counter-clockwise seen from +y is (a, d, c): normal +y.
      if (up) {
        triangles.push_back({a, d, c});
        triangles.push_back({a, c, b});
      } else {
        triangles.push_back({a, c, d});
        triangles.push_back({a, b, c});
      }
    }
  }
  return triangles;
}

// Two parallel plates of side 1 m, 1 m apart, facing each other.
Scene FacingPlates(int k) {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddSurface("Floor", m, Plate(k, 0, 0, 1, /*up=*/true));
  b.AddSurface("Ceiling", m, Plate(k, 0, 1, 1, /*up=*/false));
  return *std::move(b).Build();
}

TEST(ClusterTree, EveryRootInOneLeafBoundsContainAreasAddUp) {
  const ElementForest forest(FacingPlates(7));
  const ClusterTree tree(forest);
  ASSERT_GT(tree.size(), 1);
  EXPECT_EQ(tree[0].parent, -1);
  EXPECT_EQ(tree[0].root_begin, 0);
  EXPECT_EQ(tree[0].root_end, forest.root_count());
  // Every root appears exactly once in the permutation and in one leaf.
  std::vector<int> seen(forest.root_count(), 0);
  for (int r : tree.roots()) ++seen[r];
  for (int r = 0; r < forest.root_count(); ++r) EXPECT_EQ(seen[r], 1) << "root " << r;
  std::vector<int> in_leaves(forest.root_count(), 0);
  for (int c = 0; c < tree.size(); ++c) {
    const Cluster& cluster = tree[c];
    double area = 0.0;
    for (int k = cluster.root_begin; k < cluster.root_end; ++k) {
      const Element& e = forest[tree.roots()[k]];
      area += e.area_m2;
      for (int v = 0; v < 3; ++v) {
        const Vec3& p = e.triangle.vertex(v);
        EXPECT_TRUE((p.array() >= cluster.lower.array()).all() &&
                    (p.array() <= cluster.upper.array()).all())
            << "cluster " << c;
      }
      if (cluster.is_leaf()) {
        ++in_leaves[tree.roots()[k]];
        EXPECT_EQ(tree.LeafClusterOf(tree.roots()[k]), c);
      }
    }
    EXPECT_NEAR(cluster.area_m2, area, 1e-12) << "cluster " << c;
    if (cluster.is_leaf()) {
      EXPECT_LE(cluster.root_end - cluster.root_begin, ClusterTree::kLeafSize);
      EXPECT_GT(cluster.root_end, cluster.root_begin);
      continue;
    }
    // Children come after the parent and split its range and area.
    const Cluster& left = tree[cluster.first_child];
    const Cluster& right = tree[cluster.first_child + 1];
    EXPECT_GT(cluster.first_child, c);
    EXPECT_EQ(left.parent, c);
    EXPECT_EQ(right.parent, c);
    EXPECT_EQ(left.root_begin, cluster.root_begin);
    EXPECT_EQ(left.root_end, right.root_begin);
    EXPECT_EQ(right.root_end, cluster.root_end);
    EXPECT_NEAR(left.area_m2 + right.area_m2, cluster.area_m2, 1e-12);
  }
  for (int r = 0; r < forest.root_count(); ++r) EXPECT_EQ(in_leaves[r], 1) << "root " << r;
  EXPECT_NEAR(tree[0].area_m2, 2.0, 1e-12);
}

TEST(ClusterTree, RootGeometryIsTheRootsInClusterOrder) {
  const ElementForest forest(FacingPlates(5));
  const ClusterTree tree(forest);
  ASSERT_EQ(tree.root_geometry().size(), tree.roots().size());
  for (size_t k = 0; k < tree.roots().size(); ++k) {
    const Element& e = forest[tree.roots()[k]];
    const ClusterRoot& g = tree.root_geometry()[k];
    for (int v = 0; v < 3; ++v) EXPECT_EQ(g.triangle.vertex(v), e.triangle.vertex(v)) << k;
    EXPECT_EQ(g.unit_normal, e.unit_normal) << k;
    EXPECT_EQ(g.input_triangle, e.input_triangle) << k;
  }
}

TEST(ClusterTree, EmptyForestHasNoClusters) {
  SceneBuilder b;
  b.AddMaterial("grey", Rgb::Constant(0.5));
  StatusOr<Scene> scene = std::move(b).Build();
  if (!scene.ok()) GTEST_SKIP() << "an empty scene is refused: " << scene.status();
  const ElementForest forest(*scene);
  EXPECT_EQ(ClusterTree(forest).size(), 0);
}

// The bound against a brute-force transfer Σ_t Σ_u A_t F_tu (B = 1; exact
// form factors at 7 quadrature points) between every pair of disjoint
// clusters of two facing plates: the bound must never be below it.
TEST(ClusterTree, TransferBoundNeverUnderestimates) {
  const ElementForest forest(FacingPlates(4));
  const ClusterTree tree(forest);
  int compared = 0;
  double tightest = 0.0;
  for (int a = 0; a < tree.size(); ++a) {
    for (int c = 0; c < tree.size(); ++c) {
      const Cluster& r = tree[a];
      const Cluster& s = tree[c];
      const double bound =
          ClusterTransferBound(r.lower, r.upper, r.area_m2, s.lower, s.upper, s.area_m2, 1.0);
      if (std::isinf(bound)) continue;
      double transfer = 0.0;
      for (int i = r.root_begin; i < r.root_end; ++i) {
        for (int j = s.root_begin; j < s.root_end; ++j) {
          const Element& ri = forest[tree.roots()[i]];
          const Element& sj = forest[tree.roots()[j]];
          if (!TrianglesFaceEachOther(ri.triangle, sj.triangle)) continue;
          // Flux from sj onto ri: B A_r F_rs (reciprocity).
          transfer += ri.area_m2 * TriangleToTriangleFormFactor(ri.triangle, sj.triangle, 7);
        }
      }
      EXPECT_GE(bound, transfer) << "clusters " << a << " <- " << c;
      if (transfer > 0.0) {
        ++compared;
        tightest = std::max(tightest, transfer / bound);
      }
    }
  }
  EXPECT_GT(compared, 100);
  // Facing plates 1 m apart: the bound is tight for the closest pairs.
  EXPECT_GT(tightest, 0.3);
}

// Links of the refinement for n and 4n input triangles.
struct LinkCounts {
  int64_t links = 0;
  int64_t cluster_links = 0;
  bool budget_reached = false;
};

LinkCounts CountLinks(const Scene& scene, bool clustering, int64_t max_links = 0) {
  ElementForest forest(scene);
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(FlattenTriangles(scene));
  EXPECT_TRUE(caster.ok()) << caster.status();
  RefinementOptions options;
  options.clustering = clustering;
  options.max_links = max_links;
  // Coarse elements: the count then follows the input, not the threshold.
  options.min_element_area_m2 = 1.0;
  Refiner refiner(scene, &forest, caster->get(), options);
  refiner.LinkElements(std::vector<double>(forest.size(), 1.0));
  return {static_cast<int64_t>(refiner.links().size() + refiner.cluster_links().size()),
          static_cast<int64_t>(refiner.cluster_links().size()),
          refiner.summary().link_budget_reached};
}

// Two plates of n/2 triangles each: unclustered linking pairs every facing
// pair, (n/2)² links; clustered, a pair of clusters is linked once its
// bound falls below the threshold, so links grow like n log n. From n to 4n
// a quadratic count grows 16×; n log n grows 4 (1 + log 4 / log n) ≈ 6× at
// these sizes, so 9× leaves room for the constant without admitting n².
TEST(ClusterLinks, GrowSubQuadratically) {
  const LinkCounts clustered_n = CountLinks(FacingPlates(8), true);
  const LinkCounts clustered_4n = CountLinks(FacingPlates(16), true);
  const LinkCounts unclustered_n = CountLinks(FacingPlates(8), false);
  std::cout << "links: clustered " << clustered_n.links << " -> " << clustered_4n.links
            << ", unclustered " << unclustered_n.links << " at n\n";
  EXPECT_GT(clustered_4n.cluster_links, 0);
  // Every facing pair of the 2 × 128 triangles, both ways.
  EXPECT_EQ(unclustered_n.links, 2 * 128 * 128);
  EXPECT_LT(clustered_n.links, unclustered_n.links);
  EXPECT_LT(static_cast<double>(clustered_4n.links), 9.0 * clustered_n.links)
      << clustered_n.links << " -> " << clustered_4n.links << " links";
  EXPECT_FALSE(clustered_4n.budget_reached);
}

// A cluster link's coefficients are reciprocal with the link the other way
// (A_R F_RS = A_S F_SR, the same visibility), and the flux it carries at
// B = 1, A_R F_RS, is never above the (oriented) bound that accepted it.
TEST(ClusterLinks, CoefficientsAreReciprocalAndWithinTheirBound) {
  const Scene scene = FacingPlates(16);
  ElementForest forest(scene);
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(FlattenTriangles(scene));
  ASSERT_TRUE(caster.ok()) << caster.status();
  RefinementOptions options;
  options.clustering = true;
  options.min_element_area_m2 = 1.0;
  Refiner refiner(scene, &forest, caster->get(), options);
  refiner.LinkElements(std::vector<double>(forest.size(), 1.0));
  const ClusterTree& tree = *refiner.cluster_tree();
  std::map<std::pair<int, int>, const Link*> by_pair;
  for (const Link& link : refiner.cluster_links()) by_pair[{link.receiver, link.source}] = &link;
  int pairs = 0;
  for (const Link& link : refiner.cluster_links()) {
    const BoundedNode r = NodeBounds(forest, tree, link.receiver);
    const BoundedNode s = NodeBounds(forest, tree, link.source);
    const double bound = OrientedClusterTransferBound(r, s, 1.0);
    EXPECT_LE(bound,
              ClusterTransferBound(r.lower, r.upper, r.area_m2, s.lower, s.upper, s.area_m2, 1.0));
    EXPECT_LE(r.area_m2 * link.form_factor, bound * (1.0 + 1e-12))
        << link.receiver << " <- " << link.source;
    const auto back = by_pair.find({link.source, link.receiver});
    if (back == by_pair.end()) continue;
    ++pairs;
    EXPECT_NEAR(r.area_m2 * link.form_factor, s.area_m2 * back->second->form_factor,
                1e-12 * r.area_m2 * link.form_factor)
        << link.receiver << " <- " << link.source;
    EXPECT_EQ(link.visibility, back->second->visibility);
  }
  EXPECT_GT(pairs, 20);
}

TEST(ClusterLinks, MaxLinksIsRespectedAndReported) {
  const Scene scene = FacingPlates(16);
  const LinkCounts free = CountLinks(scene, true);
  const int64_t budget = free.links / 2;
  const LinkCounts capped = CountLinks(scene, true, budget);
  EXPECT_TRUE(capped.budget_reached);
  EXPECT_LE(capped.links, budget);
  EXPECT_GT(capped.links, 0);
}

}  // namespace
}  // namespace radiopt
