// Coplanar overlaps: a poster on a wall and a rug on a floor are found with
// their exact overlap areas; a poster 1 cm off the wall, a sheet's two sides
// and two walls meeting at a corner are not overlaps.
#include "radiopt/scene/coplanar_overlap.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace radiopt {
namespace {

TEST(CoplanarOverlap, TriangleOverlapAreaIsExact) {
  const Triangle a{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};  // Faces +z, area 2.
  EXPECT_NEAR(CoplanarOverlapAreaM2(a, a), 2.0, 1e-12);
  // The unit square's lower triangle lies inside a: area 0.5.
  const Triangle b{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)};
  EXPECT_NEAR(CoplanarOverlapAreaM2(a, b), 0.5, 1e-12);
  EXPECT_NEAR(CoplanarOverlapAreaM2(b, a), 0.5, 1e-12);
  // Half of a shifted copy: the common part of two right triangles.
  const Triangle c{Vec3(1, 0, 0), Vec3(3, 0, 0), Vec3(1, 2, 0)};
  EXPECT_NEAR(CoplanarOverlapAreaM2(a, c), 0.5, 1e-12);
  // Reversed (the other side of a sheet), lifted 1 cm, tilted: none.
  const Triangle reversed{a.p0, a.p2, a.p1};
  EXPECT_EQ(CoplanarOverlapAreaM2(a, reversed), 0.0);
  const Triangle lifted{Vec3(0, 0, 0.01), Vec3(1, 0, 0.01), Vec3(1, 1, 0.01)};
  EXPECT_EQ(CoplanarOverlapAreaM2(a, lifted), 0.0);
  const Triangle tilted{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0.1)};
  EXPECT_EQ(CoplanarOverlapAreaM2(a, tilted), 0.0);
  // Touching along an edge only: no area.
  const Triangle beside{Vec3(0, 0, 0), Vec3(0, 2, 0), Vec3(-1, 0, 0)};
  EXPECT_NEAR(CoplanarOverlapAreaM2(a, beside), 0.0, 1e-12);
}

// A 4 × 3 × 5 m room (inward, materials 0 white and 1 red) with a 1 × 0.5 m
// poster on the wall x = 0 (front +x, like the wall) and a 2 × 1.5 m rug on
// the floor (front +y).
SceneBuilder RoomWithPosterAndRug() {
  SceneBuilder b;
  const int white = b.AddMaterial("white", Rgb::Constant(0.7));
  const int red = b.AddMaterial("red", Rgb(0.6, 0.1, 0.1));
  b.AddBox("Room", white, Vec3(0, 0, 0), Vec3(4, 3, 5), /*inward=*/true);
  b.AddQuad("Poster", red, Vec3(0, 1, 2), Vec3(0, 0.5, 0), Vec3(0, 0, 1));
  b.AddQuad("Rug", red, Vec3(1, 0, 1), Vec3(0, 0, 1.5), Vec3(2, 0, 0));
  b.AddPointLight("Lamp", Vec3(2, 2.5, 2.5), 1000.0);
  return b;
}

TEST(CoplanarOverlap, PosterAndRugInARoomAreFound) {
  SceneBuilder b = RoomWithPosterAndRug();
  // A poster 1 cm off the wall z = 0: not an overlap.
  b.AddQuad("Hanging", 1, Vec3(1, 1, 0.01), Vec3(1, 0, 0), Vec3(0, 1, 0));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  const int poster = scene->FindSurface("Poster"), rug = scene->FindSurface("Rug");
  ASSERT_GT(scene->surfaces[poster].triangles[0].Normal().x(), 0.99);
  ASSERT_GT(scene->surfaces[rug].triangles[0].Normal().y(), 0.99);
  ASSERT_GT(scene->surfaces[scene->FindSurface("Hanging")].triangles[0].Normal().z(), 0.99);

  const std::vector<CoplanarOverlap> overlaps = FindCoplanarOverlaps(*scene);
  ASSERT_EQ(overlaps.size(), 2u);
  EXPECT_EQ(overlaps[0].cover, rug);
  EXPECT_EQ(overlaps[0].covered, scene->FindSurface("Room_floor"));
  EXPECT_NEAR(overlaps[0].area_m2, 3.0, 1e-9);
  EXPECT_EQ(overlaps[1].cover, poster);
  EXPECT_EQ(overlaps[1].covered, scene->FindSurface("Room_wall_x0"));
  EXPECT_NEAR(overlaps[1].area_m2, 0.5, 1e-9);
  EXPECT_NE(Describe(*scene, overlaps[1]).find("'Poster' lies in the plane of 'Room_wall_x0'"),
            std::string::npos)
      << Describe(*scene, overlaps[1]);
}

// After clipping the floor and the wall keep exactly their uncovered area,
// still facing the room, and nothing overlaps any more; a double-sided
// covered surface is left whole and said so.
TEST(CoplanarOverlap, ClippingRemovesExactlyTheCoveredPart) {
  SceneBuilder b = RoomWithPosterAndRug();
  const int white = 0, red = 1;
  // 1 m², a quarter of a square metre of it on the rug.
  b.AddQuad("Mat", red, Vec3(2.5, 0, 2), Vec3(0, 0, 1), Vec3(1, 0, 0));
  b.AddDoubleSidedSurface("Sheet", white,
                          {Triangle{Vec3(1, 1, 4.9), Vec3(3, 1, 4.9), Vec3(1, 2, 4.9)}});
  b.AddQuad("Label", red, Vec3(1.2, 1.1, 4.9), Vec3(0.2, 0, 0), Vec3(0, 0.2, 0));
  StatusOr<Scene> built = std::move(b).Build();
  ASSERT_TRUE(built.ok()) << built.status();
  Scene scene = *built;
  const int floor = scene.FindSurface("Room_floor"), wall = scene.FindSurface("Room_wall_x0");
  const int rug = scene.FindSurface("Rug");
  const int label = scene.FindSurface("Label");
  ASSERT_GT(scene.surfaces[label].triangles[0].Normal().dot(
                scene.surfaces[scene.FindSurface("Sheet")].triangles[0].Normal()),
            0.99);

  const std::vector<std::string> notes = ClipCoplanarOverlaps(&scene);
  // Rug/floor, mat/floor, poster/wall, mat/rug, label/sheet.
  ASSERT_EQ(notes.size(), 5u);
  // The floor loses the union of rug and mat, the rug the mat's quarter.
  EXPECT_NEAR(scene.surfaces[floor].AreaM2(), 20.0 - (3.0 + 1.0 - 0.25), 1e-9);
  EXPECT_NEAR(scene.surfaces[rug].AreaM2(), 3.0 - 0.25, 1e-9);
  EXPECT_NEAR(scene.surfaces[wall].AreaM2(), 15.0 - 0.5, 1e-9);
  for (const int s : {floor, wall, rug}) {
    const Vec3 n = s == wall ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    for (const Triangle& t : scene.surfaces[s].triangles)
      EXPECT_GT(t.Normal().dot(n), 1.0 - 1e-9) << scene.surfaces[s].name;
  }
  // Only the double-sided sheet and its label still overlap.
  const std::vector<CoplanarOverlap> left = FindCoplanarOverlaps(scene);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].cover, label);
  bool said = false;
  for (const std::string& note : notes)
    said |= note.find("not clipped ('Sheet' is double-sided)") != std::string::npos;
  EXPECT_TRUE(said);
}

// A floor of 3 200 triangles in one plane (the case the sort and sweep is
// for), under a long strip across it, a square rug in its middle and a mat
// 4e-5 m above it, within the tolerance but in the next plane bucket: each
// is found with its whole area, so no pair is lost to the sweep.
TEST(CoplanarOverlap, EveryPairOfAFinelyMeshedFloorIsFound) {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  constexpr int kCells = 40;
  constexpr double kCell = 0.2, kFloorY = 0.005 - 2e-5;  // A bucket step is 0.01 m.
  std::vector<Triangle> floor;
  for (int i = 0; i < kCells; ++i) {
    for (int j = 0; j < kCells; ++j) {
      const Vec3 a(i * kCell, kFloorY, j * kCell), du(kCell, 0, 0), dv(0, 0, kCell);
      // Front +y: (dv) × (du) points up.
      floor.push_back({a, a + dv, a + du + dv});
      floor.push_back({a, a + du + dv, a + du});
    }
  }
  b.AddSurface("Floor", grey, std::move(floor));
  b.AddQuad("Strip", grey, Vec3(0.3, kFloorY, 3.05), Vec3(0, 0, 0.2), Vec3(7.0, 0, 0));
  b.AddQuad("Rug", grey, Vec3(3.1, kFloorY, 3.9), Vec3(0, 0, 1.3), Vec3(1.3, 0, 0));
  b.AddQuad("Mat", grey, Vec3(1.05, kFloorY + 4e-5, 5.5), Vec3(0, 0, 0.5), Vec3(0.5, 0, 0));
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  for (const char* name : {"Floor", "Strip", "Mat"})
    ASSERT_GT(scene->surfaces[scene->FindSurface(name)].triangles[0].Normal().y(), 0.99) << name;
  const std::vector<CoplanarOverlap> overlaps = FindCoplanarOverlaps(*scene);
  std::map<std::string, double> area;
  for (const CoplanarOverlap& o : overlaps) {
    EXPECT_EQ(scene->surfaces[o.covered].name, "Floor");
    area[scene->surfaces[o.cover].name] = o.area_m2;
  }
  ASSERT_EQ(area.size(), 3u);
  EXPECT_NEAR(area["Strip"], 1.4, 1e-9);
  EXPECT_NEAR(area["Rug"], 1.69, 1e-9);
  EXPECT_NEAR(area["Mat"], 0.25, 1e-9);
}

}  // namespace
}  // namespace radiopt
