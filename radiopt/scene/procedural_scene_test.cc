#include "radiopt/scene/procedural_scene.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace radiopt {
namespace {

struct Parsed {
  int i = -1, j = -1;
  std::string part;  // "Floor", "Chair2_Seat", ...
};

Parsed ParseName(const std::string& name) {
  Parsed p;
  int consumed = 0;
  if (std::sscanf(name.c_str(), "Room%d_%d_%n", &p.i, &p.j, &consumed) == 2 && consumed > 0) {
    p.part = name.substr(consumed);
  }
  return p;
}

bool IsShell(const std::string& part) {
  return part == "Floor" || part == "Ceiling" || part.rfind("Wall", 0) == 0;
}
bool IsPanel(const std::string& part) { return part.rfind("Panel", 0) == 0; }
bool IsReveal(const std::string& part) { return part == "DoorX1" || part == "DoorZ1"; }
bool IsBox(const std::string& part) { return !IsShell(part) && !IsPanel(part) && !IsReveal(part); }

// The header's wall thickness: each room's shell is its grid cell inset by
// half of it on all four sides.
constexpr double kPartitionM = 0.10;

void Bounds(const Surface& s, Vec3* lo, Vec3* hi) {
  *lo = Vec3::Constant(1e300);
  *hi = Vec3::Constant(-1e300);
  for (const Triangle& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      *lo = lo->cwiseMin(t.vertex(k));
      *hi = hi->cwiseMax(t.vertex(k));
    }
  }
}

// Closed-form quad and triangle counts from the header's formula, written
// out independently of the generator.
int ExpectedQuads(const ProceduralFloorOptions& o, int panels) {
  const int rooms = o.rooms_x * o.rooms_z;
  const int interior = (o.rooms_x - 1) * o.rooms_z + o.rooms_x * (o.rooms_z - 1);
  const int boxes = 1 + 4 + 2 * o.chairs_per_room + 1;  // top, legs, chairs, cabinet.
  // Two more quads on each side of an interior wall, four in its door's reveal.
  return rooms * 6 + (2 * 2 + 4) * interior + rooms * boxes * 6 + panels;
}

double BoxArea(double a, double b, double c) { return 2.0 * (a * b + b * c + c * a); }

TEST(MakeFurnishedFloor, DefaultValidatesWithUniqueNamesAndOneSpotPerRoom) {
  StatusOr<Scene> scene = MakeFurnishedFloor(ProceduralFloorOptions());
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_TRUE(ValidateScene(*scene, "test").ok()) << ValidateScene(*scene, "test");
  EXPECT_EQ(scene->lights.size(), 12u);
  EXPECT_GE(scene->FindSurface("Room2_1_Floor"), 0);
  EXPECT_GE(scene->FindSurface("Room3_2_Chair3_Back"), 0);
  EXPECT_LT(scene->FindSurface("Room4_0_Floor"), 0) << "only rooms 0..3 along x";
  for (const Light& light : scene->lights) {
    EXPECT_EQ(light.type, LightType::kSpot) << light.name;
    EXPECT_LT(light.direction.y(), -0.9) << light.name << " should aim down at its table";
  }
}

TEST(MakeFurnishedFloor, CountsFollowTheOptions) {
  std::vector<ProceduralFloorOptions> cases(4);
  cases[1].rooms_x = 1;
  cases[1].rooms_z = 1;
  cases[2].rooms_x = 2;
  cases[2].rooms_z = 1;
  cases[2].subdivision = 3;
  cases[2].chairs_per_room = 6;
  cases[3].rooms_x = 3;
  cases[3].rooms_z = 2;
  cases[3].chairs_per_room = 0;
  cases[3].subdivision = 2;
  for (const ProceduralFloorOptions& o : cases) {
    SCOPED_TRACE(std::to_string(o.rooms_x) + "x" + std::to_string(o.rooms_z) + " k=" +
                 std::to_string(o.subdivision) + " chairs=" + std::to_string(o.chairs_per_room));
    StatusOr<Scene> scene = MakeFurnishedFloor(o);
    ASSERT_TRUE(scene.ok()) << scene.status();
    const int rooms = o.rooms_x * o.rooms_z;
    std::map<std::pair<int, int>, int> panels_per_room;
    int panels = 0, emitters = 0;
    for (const Surface& s : scene->surfaces) {
      const Parsed p = ParseName(s.name);
      ASSERT_GE(p.i, 0) << s.name;
      ASSERT_LT(p.i, o.rooms_x) << s.name;
      ASSERT_LT(p.j, o.rooms_z) << s.name;
      if (IsPanel(p.part)) {
        ++panels_per_room[{p.i, p.j}];
        ++panels;
      }
      if (scene->materials[s.material].IsEmitter()) ++emitters;
      const int k2 = o.subdivision * o.subdivision;
      EXPECT_EQ(s.triangles.size() % (2 * k2), 0u) << s.name << " is not made of k × k quads";
    }
    EXPECT_EQ(emitters, panels) << "only the panels emit";
    EXPECT_EQ(static_cast<int>(panels_per_room.size()), rooms) << "every room has panels";
    for (const auto& [room, n] : panels_per_room) {
      EXPECT_GE(n, 2) << "room " << room.first << "_" << room.second;
      EXPECT_LE(n, 4) << "room " << room.first << "_" << room.second;
    }
    const int boxes = 6 + 2 * o.chairs_per_room;
    const int interior = (o.rooms_x - 1) * o.rooms_z + o.rooms_x * (o.rooms_z - 1);
    EXPECT_EQ(static_cast<int>(scene->surfaces.size()), rooms * (6 + boxes) + interior + panels);
    EXPECT_EQ(scene->TriangleCount(), 2 * o.subdivision * o.subdivision * ExpectedQuads(o, panels));
    EXPECT_EQ(static_cast<int>(scene->lights.size()), rooms);
    EXPECT_NEAR(scene->EmittedFluxLm(),
                panels * kPi * o.panel_luminance_cd_per_m2 * 0.36 + rooms * o.spot_flux_lm,
                1e-9 * scene->EmittedFluxLm());
  }
}

TEST(MakeFurnishedFloor, AreasFollowTheOptions) {
  ProceduralFloorOptions o;
  o.rooms_x = 3;
  o.rooms_z = 2;
  o.room_width_m = 6.0;
  o.room_depth_m = 4.5;
  o.room_height_m = 2.8;
  o.door_width_m = 0.9;
  o.door_height_m = 2.0;
  o.subdivision = 2;
  StatusOr<Scene> scene = MakeFurnishedFloor(o);
  ASSERT_TRUE(scene.ok()) << scene.status();
  // The shell inside the walls, a partition less than the grid cell.
  const double w = o.room_width_m - kPartitionM, d = o.room_depth_m - kPartitionM;
  const double h = o.room_height_m;
  const double door = o.door_width_m * o.door_height_m;
  const double tol = 1e-9;
  for (const Surface& s : scene->surfaces) {
    const Parsed p = ParseName(s.name);
    double expected = -1.0;
    if (p.part == "Floor" || p.part == "Ceiling") expected = w * d;
    if (p.part == "WallX0") expected = d * h - (p.i > 0 ? door : 0.0);
    if (p.part == "WallX1") expected = d * h - (p.i + 1 < o.rooms_x ? door : 0.0);
    if (p.part == "WallZ0") expected = w * h - (p.j > 0 ? door : 0.0);
    if (p.part == "WallZ1") expected = w * h - (p.j + 1 < o.rooms_z ? door : 0.0);
    if (IsReveal(p.part)) expected = 2 * kPartitionM * (o.door_width_m + o.door_height_m);
    if (p.part == "TableTop") expected = BoxArea(1.6, 0.9, 0.04);
    if (p.part.rfind("TableLeg", 0) == 0) expected = BoxArea(0.05, 0.05, 0.70);
    if (p.part.size() > 5 && p.part.substr(p.part.size() - 5) == "_Seat")
      expected = BoxArea(0.45, 0.45, 0.45);
    if (p.part.size() > 5 && p.part.substr(p.part.size() - 5) == "_Back")
      expected = BoxArea(0.45, 0.05, 0.90);
    if (p.part == "Cabinet") expected = BoxArea(1.0, 0.45, 1.80);
    if (IsPanel(p.part)) expected = 0.36;
    ASSERT_GT(expected, 0.0) << "unexpected surface " << s.name;
    EXPECT_NEAR(s.AreaM2(), expected, tol * expected) << s.name;
  }
}

TEST(MakeFurnishedFloor, RoomSurfacesFaceTheirRoomCentre) {
  ProceduralFloorOptions o;
  o.subdivision = 2;
  StatusOr<Scene> scene = MakeFurnishedFloor(o);
  ASSERT_TRUE(scene.ok()) << scene.status();
  int checked = 0;
  for (const Surface& s : scene->surfaces) {
    const Parsed p = ParseName(s.name);
    if (IsBox(p.part) || IsReveal(p.part)) continue;
    const Vec3 centre((p.i + 0.5) * o.room_width_m, 0.5 * o.room_height_m,
                      (p.j + 0.5) * o.room_depth_m);
    for (const Triangle& t : s.triangles) {
      const Vec3 to_centre = (centre - t.Centroid()).normalized();
      EXPECT_GT(t.Normal().dot(to_centre), 0.05) << s.name << " has a triangle facing away";
      ++checked;
    }
    // A flat surface: Σ area × normal has the surface's full area.
    Vec3 weighted = Vec3::Zero();
    for (const Triangle& t : s.triangles) weighted += t.AreaM2() * t.Normal();
    EXPECT_NEAR(weighted.norm(), s.AreaM2(), 1e-9 * s.AreaM2()) << s.name << " is not flat";
  }
  EXPECT_GT(checked, 0);
}

TEST(MakeFurnishedFloor, BoxesAreClosedFaceOutwardAndStayApart) {
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
    ProceduralFloorOptions o;
    o.rooms_x = 2;
    o.rooms_z = 2;
    o.room_width_m = 4.0;  // The smallest room the layout allows.
    o.room_depth_m = 3.5;
    o.chairs_per_room = 6;
    o.seed = seed;
    StatusOr<Scene> scene = MakeFurnishedFloor(o);
    ASSERT_TRUE(scene.ok()) << scene.status();
    std::map<std::pair<int, int>, std::vector<std::pair<Vec3, Vec3>>> boxes;
    for (const Surface& s : scene->surfaces) {
      const Parsed p = ParseName(s.name);
      if (!IsBox(p.part)) continue;
      Vec3 lo, hi;
      Bounds(s, &lo, &hi);
      const Vec3 centre = 0.5 * (lo + hi);
      Vec3 weighted = Vec3::Zero();
      for (const Triangle& t : s.triangles) {
        EXPECT_GT(t.Normal().dot(t.Centroid() - centre), 0.0)
            << s.name << " (seed " << seed << ") has a triangle facing into its box";
        weighted += t.AreaM2() * t.Normal();
      }
      EXPECT_LT(weighted.norm(), 1e-9 * s.AreaM2()) << s.name << " is not a closed box";
      // Inside its room's walls (5 mm at least), off the floor, below the
      // ceiling panels.
      const double wall = 0.5 * kPartitionM + 0.005;
      EXPECT_GT(lo.x(), p.i * o.room_width_m + wall) << s.name << " seed " << seed;
      EXPECT_LT(hi.x(), (p.i + 1) * o.room_width_m - wall) << s.name << " seed " << seed;
      EXPECT_GT(lo.z(), p.j * o.room_depth_m + wall) << s.name << " seed " << seed;
      EXPECT_LT(hi.z(), (p.j + 1) * o.room_depth_m - wall) << s.name << " seed " << seed;
      EXPECT_GE(lo.y(), 0.01 - 1e-12) << s.name;
      EXPECT_LT(hi.y(), o.room_height_m - 0.1) << s.name;
      boxes[{p.i, p.j}].push_back({lo, hi});
    }
    for (const auto& [room, list] : boxes) {
      for (size_t a = 0; a < list.size(); ++a) {
        for (size_t b = a + 1; b < list.size(); ++b) {
          // Disjoint boxes are separated by a gap along at least one axis.
          const Vec3 gap =
              (list[a].first - list[b].second).cwiseMax(list[b].first - list[a].second);
          EXPECT_GT(gap.maxCoeff(), 0.005)
              << "room " << room.first << "_" << room.second << " seed " << seed << ": boxes " << a
              << " and " << b << " touch or overlap";
        }
      }
    }
  }
}

// True if `point` (in the triangle's plane) lies inside triangle t.
bool Covers(const Triangle& t, const Vec3& point) {
  const Vec3 n = t.ScaledNormal();
  const double a = (t.p1 - t.p0).cross(point - t.p0).dot(n);
  const double b = (t.p2 - t.p1).cross(point - t.p1).dot(n);
  const double c = (t.p0 - t.p2).cross(point - t.p2).dot(n);
  return a >= 0 && b >= 0 && c >= 0;
}

// The two walls between rooms (0, 0) and (1, 0) are a partition apart,
// each with the door opening, and the opening's reveal (Room0_0_DoorX1)
// spans the partition between them, facing into the opening.
TEST(MakeFurnishedFloor, InteriorWallsAreAPartitionApartWithARevealedDoor) {
  ProceduralFloorOptions o;
  o.rooms_x = 2;
  o.rooms_z = 2;
  o.subdivision = 2;
  StatusOr<Scene> scene = MakeFurnishedFloor(o);
  ASSERT_TRUE(scene.ok()) << scene.status();
  const Surface& east = scene->surfaces[scene->FindSurface("Room0_0_WallX1")];
  const Surface& west = scene->surfaces[scene->FindSurface("Room1_0_WallX0")];
  const Surface& outer = scene->surfaces[scene->FindSurface("Room0_0_WallX0")];
  const double x = o.room_width_m, half = 0.5 * kPartitionM;
  for (const Triangle& t : east.triangles) {
    EXPECT_NEAR(t.Normal().x(), -1.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(t.vertex(k).x(), x - half, 1e-12);
  }
  for (const Triangle& t : west.triangles) {
    EXPECT_NEAR(t.Normal().x(), 1.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(t.vertex(k).x(), x + half, 1e-12);
  }
  const Vec3 door_centre(x, 0.5 * o.door_height_m, 0.5 * o.room_depth_m);
  const Vec3 above_door(x - half, 0.5 * (o.door_height_m + o.room_height_m), 0.5 * o.room_depth_m);
  bool east_covers_door = false, west_covers_door = false, covers_lintel = false;
  for (const Triangle& t : east.triangles) {
    east_covers_door |= Covers(t, door_centre - Vec3(half, 0, 0));
    covers_lintel |= Covers(t, above_door);
  }
  for (const Triangle& t : west.triangles)
    west_covers_door |= Covers(t, door_centre + Vec3(half, 0, 0));
  EXPECT_FALSE(east_covers_door) << "Room0_0_WallX1 closes its door";
  EXPECT_FALSE(west_covers_door) << "Room1_0_WallX0 closes its door";
  EXPECT_TRUE(covers_lintel) << "the wall above the door is missing";
  bool outer_covers = false;
  const Vec3 outer_point(half, 0.5 * o.door_height_m, 0.5 * o.room_depth_m);
  for (const Triangle& t : outer.triangles) outer_covers |= Covers(t, outer_point);
  EXPECT_TRUE(outer_covers) << "an outside wall must have no door";

  // The reveal: jambs at the opening's sides, soffit at its top, sill at
  // the floor, all inside the partition and facing the opening's centre.
  const int reveal = scene->FindSurface("Room0_0_DoorX1");
  ASSERT_GE(reveal, 0);
  EXPECT_LT(scene->FindSurface("Room1_0_DoorX1"), 0) << "no door to the outside";
  EXPECT_GE(scene->FindSurface("Room0_0_DoorZ1"), 0);
  EXPECT_LT(scene->FindSurface("Room0_1_DoorZ1"), 0) << "no door to the outside";
  Vec3 lo, hi;
  Bounds(scene->surfaces[reveal], &lo, &hi);
  const Vec3 half_opening(half, 0.5 * o.door_height_m, 0.5 * o.door_width_m);
  EXPECT_LT((lo - (door_centre - half_opening)).norm(), 1e-12) << lo.transpose();
  EXPECT_LT((hi - (door_centre + half_opening)).norm(), 1e-12) << hi.transpose();
  std::map<std::string, double> area_by_side;
  for (const Triangle& t : scene->surfaces[reveal].triangles) {
    EXPECT_GT(t.Normal().dot(door_centre - t.Centroid()), 0.0) << "a reveal quad faces away";
    const Vec3 n = t.Normal();
    const std::string side = std::abs(n.z()) > 0.999 ? "jamb" : (n.y() < 0 ? "soffit" : "sill");
    area_by_side[side] += t.AreaM2();
  }
  EXPECT_NEAR(area_by_side["jamb"], 2 * kPartitionM * o.door_height_m, 1e-12);
  EXPECT_NEAR(area_by_side["soffit"], kPartitionM * o.door_width_m, 1e-12);
  EXPECT_NEAR(area_by_side["sill"], kPartitionM * o.door_width_m, 1e-12);
}

TEST(MakeFurnishedFloor, SameSeedSameSceneOtherSeedOtherLayout) {
  ProceduralFloorOptions o;
  o.rooms_x = 2;
  o.rooms_z = 2;
  StatusOr<Scene> a = MakeFurnishedFloor(o);
  StatusOr<Scene> b = MakeFurnishedFloor(o);
  o.seed = 99;
  StatusOr<Scene> c = MakeFurnishedFloor(o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  auto fingerprint = [](const Scene& s) {
    std::vector<double> f;
    for (const Surface& surface : s.surfaces) {
      for (const Triangle& t : surface.triangles) {
        for (int k = 0; k < 3; ++k) {
          for (int d = 0; d < 3; ++d) f.push_back(t.vertex(k)[d]);
        }
      }
    }
    return f;
  };
  EXPECT_EQ(fingerprint(*a), fingerprint(*b)) << "the same options must give the same scene";
  EXPECT_NE(fingerprint(*a), fingerprint(*c)) << "the seed must change the layout";
}

TEST(MakeFurnishedFloor, GreyOptionKeepsLuminanceOfEveryMaterial) {
  ProceduralFloorOptions o;
  o.rooms_x = 1;
  o.rooms_z = 1;
  StatusOr<Scene> colour = MakeFurnishedFloor(o);
  o.grey = true;
  StatusOr<Scene> grey = MakeFurnishedFloor(o);
  ASSERT_TRUE(colour.ok() && grey.ok());
  ASSERT_EQ(colour->materials.size(), grey->materials.size());
  for (size_t m = 0; m < grey->materials.size(); ++m) {
    const Rgb& r = grey->materials[m].reflectance;
    EXPECT_EQ(r[0], r[1]) << grey->materials[m].name;
    EXPECT_EQ(r[1], r[2]) << grey->materials[m].name;
    EXPECT_NEAR(r[0], Luminance(colour->materials[m].reflectance), 1e-12)
        << grey->materials[m].name;
  }
}

TEST(MakeFurnishedFloor, BadOptionsNameTheField) {
  struct Case {
    const char* field;
    ProceduralFloorOptions options;
  };
  std::vector<Case> cases(6);
  cases[0] = {"rooms_x", {}};
  cases[0].options.rooms_x = 0;
  cases[1] = {"room_width_m", {}};
  cases[1].options.room_width_m = 3.0;
  cases[2] = {"door_height_m", {}};
  cases[2].options.door_height_m = 2.95;
  cases[3] = {"subdivision", {}};
  cases[3].options.subdivision = 0;
  cases[4] = {"chairs_per_room", {}};
  cases[4].options.chairs_per_room = 7;
  cases[5] = {"triangles", {}};
  cases[5].options.rooms_x = 64;
  cases[5].options.rooms_z = 64;
  cases[5].options.subdivision = 16;
  for (const Case& c : cases) {
    StatusOr<Scene> scene = MakeFurnishedFloor(c.options);
    ASSERT_FALSE(scene.ok()) << c.field;
    EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument) << c.field;
    EXPECT_NE(scene.status().message().find(c.field), std::string::npos)
        << "message '" << scene.status().message() << "' should name " << c.field;
  }
}

}  // namespace
}  // namespace radiopt
