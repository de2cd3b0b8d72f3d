#include "radiopt/scene/crop.h"

#include <gtest/gtest.h>

#include <limits>

namespace radiopt {
namespace {

// Two 4 x 3 x 4 m rooms side by side along x, sharing one floor slab
// (0..8 m) and the wall at x = 4; a spot in each room.
Scene TwoRooms() {
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddQuad("Slab", grey, Vec3(0, 0, 0), Vec3(8, 0, 0), Vec3(0, 0, -4));  // Faces +y.
  b.AddQuad("WallWest", grey, Vec3(0, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, -4));
  b.AddQuad("Shared", grey, Vec3(4, 0, -4), Vec3(0, 3, 0), Vec3(0, 0, 4));
  b.AddQuad("WallEast", grey, Vec3(8, 0, -4), Vec3(0, 3, 0), Vec3(0, 0, 4));
  b.AddSpotLight("SpotA", Vec3(2, 2.9, -2), Vec3(0, -1, 0), 10, 1000);
  b.AddSpotLight("SpotB", Vec3(6, 2.9, -2), Vec3(0, -1, 0), 10, 1000);
  StatusOr<Scene> scene = std::move(b).Build();
  EXPECT_TRUE(scene.ok()) << scene.status();
  return *scene;
}

const AxisAlignedBox kRoomA{Vec3(0, 0, -4), Vec3(4, 3, 0)};

TEST(CropScene, ClipsTheSlabAtTheBoxAndKeepsWallsOnItsFaces) {
  const Scene building = TwoRooms();
  CropSummary summary;
  StatusOr<Scene> room = CropScene(building, kRoomA, "two_rooms", &summary);
  ASSERT_TRUE(room.ok()) << room.status();
  // The slab keeps room A's half (16 m² of 32); the walls at x = 0 and x = 4
  // lie on the box faces and stay whole; the east wall is dropped.
  ASSERT_EQ(room->surfaces.size(), 3u);
  const int slab = room->FindSurface("Slab");
  ASSERT_GE(slab, 0);
  EXPECT_NEAR(room->surfaces[slab].AreaM2(), 16.0, 1e-9);
  EXPECT_NEAR(room->surfaces[room->FindSurface("WallWest")].AreaM2(), 12.0, 1e-9);
  EXPECT_NEAR(room->surfaces[room->FindSurface("Shared")].AreaM2(), 12.0, 1e-9);
  EXPECT_EQ(room->FindSurface("WallEast"), -1);
  // Clipped pieces face where the original did and lie inside the box.
  for (const Triangle& t : room->surfaces[slab].triangles) {
    EXPECT_GT(t.Normal().y(), 0.999);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(t.vertex(k).x(), 0.0);
      EXPECT_LE(t.vertex(k).x(), 4.0);
    }
  }
  // The light of room B is gone, room A's is kept as it was.
  ASSERT_EQ(room->lights.size(), 1u);
  EXPECT_EQ(room->lights[0].name, "SpotA");
  EXPECT_EQ(room->lights[0].flux_lm, 1000);
  EXPECT_EQ(summary.surfaces_kept, 3);
  EXPECT_EQ(summary.surfaces_dropped, 1);
  EXPECT_EQ(summary.triangles_kept_whole, 4);
  EXPECT_EQ(summary.triangles_clipped, 2);
  EXPECT_EQ(summary.triangles_dropped, 2);
  EXPECT_EQ(summary.lights_kept, 1);
  EXPECT_EQ(summary.lights_dropped, 1);
  EXPECT_EQ(room->materials.size(), building.materials.size());
}

TEST(CropScene, ABoxAroundEverythingChangesNothing) {
  const Scene building = TwoRooms();
  StatusOr<Scene> same = CropScene(building, {Vec3(-1, -1, -5), Vec3(9, 4, 1)}, "two_rooms");
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_EQ(same->TriangleCount(), building.TriangleCount());
  EXPECT_DOUBLE_EQ(same->TotalAreaM2(), building.TotalAreaM2());
  EXPECT_EQ(same->lights.size(), 2u);
}

TEST(CropScene, AnObliqueCutKeepsTheAreaInsideTheBox) {
  // A unit right triangle cut by x <= 0.5 keeps 1/2 - 1/8 = 0.375 m²
  // (a quadrilateral, fanned into two triangles).
  SceneBuilder b;
  const int grey = b.AddMaterial("grey", Rgb::Constant(0.5));
  b.AddSurface("Tri", grey, {Triangle{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}});
  StatusOr<Scene> scene = std::move(b).Build();
  ASSERT_TRUE(scene.ok()) << scene.status();
  StatusOr<Scene> cut = CropScene(*scene, {Vec3(-1, -1, -1), Vec3(0.5, 2, 1)}, "tri");
  ASSERT_TRUE(cut.ok()) << cut.status();
  EXPECT_NEAR(cut->TotalAreaM2(), 0.375, 1e-12);
  EXPECT_EQ(cut->TriangleCount(), 2);
}

TEST(CropScene, RejectsBadBoxesAndEmptyCropsNamingTheContext) {
  const Scene building = TwoRooms();
  StatusOr<Scene> flat = CropScene(building, {Vec3(0, 0, 0), Vec3(4, 0, 4)}, "batch.json task 3");
  ASSERT_FALSE(flat.ok());
  EXPECT_EQ(flat.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(flat.status().message().find("batch.json task 3"), std::string::npos);
  EXPECT_NE(flat.status().message().find("min < max"), std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(CropScene(building, {Vec3(nan, 0, 0), Vec3(1, 1, 1)}, "x").ok());
  StatusOr<Scene> empty = CropScene(building, {Vec3(20, 20, 20), Vec3(21, 21, 21)}, "far");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("no part of any surface"), std::string::npos);
}

}  // namespace
}  // namespace radiopt
