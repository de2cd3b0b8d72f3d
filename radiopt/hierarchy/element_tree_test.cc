#include "radiopt/hierarchy/element_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "radiopt/hierarchy/analytic_form_factors.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/hierarchy/visibility.h"

namespace radiopt {
namespace {

Scene UnitQuadScene() {
  SceneBuilder b;
  const int m = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddQuad("Floor", m, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  return *std::move(b).Build();
}

TEST(ElementForest, SubdivisionKeepsAreaOrientationAndOrder) {
  ElementForest forest(UnitQuadScene());
  ASSERT_EQ(forest.root_count(), 2);
  const int first = forest.Subdivide(0);
  EXPECT_EQ(forest.Subdivide(0), first) << "subdividing twice must not add children";
  double area = 0.0;
  for (int c = 0; c < 4; ++c) {
    const Element& child = forest[first + c];
    EXPECT_EQ(child.parent, 0);
    EXPECT_EQ(child.level, 1);
    EXPECT_GT(first + c, child.parent) << "children come after their parent";
    EXPECT_NEAR(child.triangle.AreaM2(), forest[0].area_m2 / 4, 1e-15);
    EXPECT_GT(child.triangle.Normal().dot(forest[0].unit_normal), 0.999999) << "child " << c;
    area += child.area_m2;
  }
  EXPECT_NEAR(area, forest[0].area_m2, 1e-15);
  EXPECT_EQ(forest.LeafCount(), 5);
  EXPECT_EQ(forest.RootOf(first + 3), 0);
}

TEST(ElementForest, LeafNeighboursFollowSharedEdgesAcrossLevels) {
  ElementForest forest(UnitQuadScene());
  // Split root 0 twice on one corner so neighbours differ in level
  // (T-junctions along the diagonal shared with root 1).
  const int first = forest.Subdivide(0);
  forest.Subdivide(first + 1);
  const std::vector<std::vector<int>> neighbours = forest.LeafNeighbours();
  // Root 1 is a leaf sharing the diagonal with every child of root 0 that
  // touches it along a segment.
  const std::vector<int>& of_root1 = neighbours[1];
  EXPECT_FALSE(of_root1.empty());
  for (int n : of_root1) EXPECT_EQ(forest.RootOf(n), 0);
  // Symmetry, and only leaves take part.
  for (int i = 0; i < forest.size(); ++i) {
    if (!forest[i].is_leaf()) {
      EXPECT_TRUE(neighbours[i].empty());
      continue;
    }
    for (int n : neighbours[i]) {
      EXPECT_TRUE(forest[n].is_leaf());
      EXPECT_NE(std::find(neighbours[n].begin(), neighbours[n].end(), i), neighbours[n].end());
    }
  }
  // The central child of a split triangle touches its three siblings.
  const int centre = first + 3;
  int sibling_neighbours = 0;
  for (int n : neighbours[centre]) sibling_neighbours += forest[n].parent == 0 ? 1 : 0;
  EXPECT_EQ(sibling_neighbours, 2) << "two leaf siblings; the third sibling was split";
}

TEST(Refiner, NarrowBeamIsFoundAndResolved) {
  // A n = 1000 spot (≈ 4° wide) above one big floor triangle pair: the
  // quadrature points of the roots all miss the beam, the angle bound must
  // still find it, and the receivers under it must end small.
  SceneBuilder b;
  const int black = b.AddMaterial("black", Rgb::Zero());
  b.AddQuad("Floor", black, Vec3(-5, 0, -5), Vec3(0, 0, 10), Vec3(10, 0, 0));
  b.AddSpotLight("Spot", Vec3(1.3, 2, 0.7), Vec3(0, -1, 0), 1000.0, 1000.0);
  Scene scene = *std::move(b).Build();
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(FlattenTriangles(scene));
  ASSERT_TRUE(caster.ok());
  ElementForest forest(scene);
  Refiner refiner(scene, &forest, caster->get(), RefinementOptions());
  refiner.LinkLights();
  double flux = 0.0, smallest_lit_area = 1e9;
  for (const LightLink& link : refiner.light_links()) {
    flux += link.illuminance_lux_per_lm * 1000.0 * forest[link.receiver].area_m2;
    smallest_lit_area = std::min(smallest_lit_area, forest[link.receiver].area_m2);
  }
  EXPECT_NEAR(flux, 1000.0, 5.0) << "all of a narrow beam lands on the floor";
  // Beam radius at 2 m ≈ 2 tan(2°) ≈ 7 cm: elements must be a few cm across.
  EXPECT_LT(smallest_lit_area, 1e-3);
}

TEST(RefinementOptions, ValidateNamesTheField) {
  RefinementOptions options;
  options.visibility.samples = 0;
  Status s = options.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("visibility.samples"), std::string::npos) << s.message();
  options = RefinementOptions();
  options.bf_threshold_relative = 0.0;
  EXPECT_NE(options.Validate().message().find("bf_threshold_relative"), std::string::npos);
  options = RefinementOptions();
  options.partial_visibility_bf_factor = 0.0;
  EXPECT_NE(options.Validate().message().find("partial_visibility_bf_factor"), std::string::npos);
  options = RefinementOptions();
  options.near_occluder_bf_factor = 1.5;
  EXPECT_NE(options.Validate().message().find("near_occluder_bf_factor"), std::string::npos);
  options = RefinementOptions();
  options.near_occluder_distance_m = 0.0;
  EXPECT_NE(options.Validate().message().find("near_occluder_distance_m"), std::string::npos);
}

// A luminous ceiling over a floor with a table-sized blocker between: links
// the blocker half hides are split further with partial_visibility_bf_factor
// < 1, so fewer partly occluded links carry a large transfer; unoccluded
// links are refined exactly as before.
TEST(Refiner, PartlyOccludedLinksAreSplitFurther) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  const int lamp = b.AddMaterial("lamp", Rgb::Constant(0.5), Rgb::Constant(100.0));
  b.AddQuad("Floor", grey, Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(4, 0, 0));
  b.AddQuad("Ceiling", lamp, Vec3(0, 3, 0), Vec3(4, 0, 0), Vec3(0, 0, 4));
  b.AddQuad("Table", grey, Vec3(1.5, 0.75, 1.5), Vec3(1, 0, 0), Vec3(0, 0, 1));  // Faces down.
  Scene scene = *std::move(b).Build();
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(FlattenTriangles(scene));
  ASSERT_TRUE(caster.ok());
  auto partial_transfer_lm = [&](double factor, size_t* links) {
    ElementForest forest(scene);
    RefinementOptions options;
    options.partial_visibility_bf_factor = factor;
    Refiner refiner(scene, &forest, caster->get(), options);
    // Radiosity estimate per root: the ceiling's exitance, nothing elsewhere.
    std::vector<double> radiosity(forest.root_count(), 0.0);
    for (int r = 0; r < forest.root_count(); ++r)
      if (forest[r].triangle.Normal().y() < -0.5 && forest[r].triangle.p0.y() > 2.9)
        radiosity[r] = kPi * 100.0;
    refiner.LinkElements(radiosity);
    double largest = 0.0;
    for (const Link& link : refiner.links()) {
      if (!(link.visibility < 1.0f)) continue;
      int source = link.source;
      while (source >= forest.root_count()) source = forest[source].parent;
      largest =
          std::max(largest, radiosity[source] * link.form_factor * forest[link.receiver].area_m2);
    }
    *links = refiner.links().size();
    return largest;
  };
  size_t links_off = 0, links_on = 0;
  const double off = partial_transfer_lm(1.0, &links_off);
  const double on = partial_transfer_lm(0.1, &links_on);
  EXPECT_GT(off, 0.0) << "the table must half-hide some links";
  EXPECT_LT(on, 0.5 * off) << "partly occluded links were not split further";
  EXPECT_GT(links_on, links_off);
}

// A 0.7 × 1.2 m panel 2 cm in front of a 2.6 × 3 m wall (a television, a
// painting): the panel's back fills most of the view of the wall behind it.
// By reciprocity the links carry the same unoccluded transfer both ways,
// Σ A_wall F_wall,back = Σ A_back F_back,wall, and the back sees at least
// the opposed rectangle of the wall (Howell C-11). Judged by the wall's
// quadrature points alone, the pair was accepted at the input triangles with
// F near 0 (the back's light never reached the wall behind it, and the row
// normalisation filled the gap with the room's light): Σ A F was 0.001 m²
// against a bound of 0.78 m².
TEST(Refiner, WallBehindANearPanelIsLinkedToItsBack) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddQuad("Wall", grey, Vec3(0, 0, 0), Vec3(0, 2.6, 0), Vec3(0, 0, 3));           // Faces +x.
  b.AddQuad("Back", grey, Vec3(0.02, 1.0, 0.9), Vec3(0, 0, 1.2), Vec3(0, 0.7, 0));  // Faces -x.
  Scene scene = *std::move(b).Build();
  StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(FlattenTriangles(scene));
  ASSERT_TRUE(caster.ok());
  ElementForest forest(scene);
  Refiner refiner(scene, &forest, caster->get(), RefinementOptions());
  // Both lit alike: the oracle's threshold is 1e-4 of their radiated flux.
  refiner.LinkElements(std::vector<double>(forest.root_count(), 100.0));
  const int wall = scene.FindSurface("Wall"), back = scene.FindSurface("Back");
  double wall_from_back = 0.0, back_from_wall = 0.0;
  for (const Link& link : refiner.links()) {
    const Element& r = forest[link.receiver];
    const double af = r.area_m2 * link.form_factor;
    if (r.surface == wall && forest[link.source].surface == back) wall_from_back += af;
    if (r.surface == back && forest[link.source].surface == wall) back_from_wall += af;
  }
  const double back_area = 0.7 * 1.2;
  const double bound = back_area * ParallelRectanglesFormFactor(0.7, 1.2, 0.02);
  std::printf(
      "[ numbers  ] panel 2 cm from a wall: sum A F wall<-back %.4f, back<-wall %.4f, "
      "bound %.4f m2\n",
      wall_from_back, back_from_wall, bound);
  // The quadrature of near elements (3 points each, to the threshold)
  // stays within a tenth of the bound.
  EXPECT_GT(back_from_wall, 0.9 * bound);
  EXPECT_GT(wall_from_back, 0.9 * bound);
  EXPECT_LT(wall_from_back, 1.05 * back_area);
}

}  // namespace
}  // namespace radiopt
