// MakeFurnishedBuilding (procedural_scene.h): triangle counts by the
// header's formula, closed rooms a partition apart with revealed doors,
// furniture inside its room, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "radiopt/scene/procedural_scene.h"

namespace radiopt {
namespace {

struct ParsedBuildingName {
  int s = -1, i = -1, j = -1;
  std::string part;  // "Floor", "Chair1_Seat", ...
};

ParsedBuildingName ParseBuildingName(const std::string& name) {
  ParsedBuildingName p;
  int consumed = 0;
  if (std::sscanf(name.c_str(), "S%d_R%d_%d_%n", &p.s, &p.i, &p.j, &consumed) == 3 && consumed > 0)
    p.part = name.substr(consumed);
  return p;
}

bool IsBuildingShell(const std::string& part) {
  return part == "Floor" || part == "Ceiling" || part.rfind("Wall", 0) == 0;
}
bool IsBuildingReveal(const std::string& part) { return part == "DoorX1" || part == "DoorZ1"; }

// The walls' thickness (the header's 0.10 m partitions): each room's shell
// is its grid cell inset by half of it.
constexpr double kBuildingPartitionM = 0.10;

// Room (s, i, j)'s shell box: its grid cell inset by half a partition.
void BuildingRoomBox(const ProceduralBuildingOptions& o, int s, int i, int j, Vec3* lo, Vec3* hi) {
  const double half = 0.5 * kBuildingPartitionM;
  *lo =
      Vec3(i * o.room_width_m + half, s * (o.room_height_m + o.slab_m), j * o.room_depth_m + half);
  *hi = *lo + Vec3(o.room_width_m - kBuildingPartitionM, o.room_height_m,
                   o.room_depth_m - kBuildingPartitionM);
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The header's counts, written out again: n segments, k cushion quads.
int ExpectedPartTriangles(const std::string& part, const ProceduralBuildingOptions& o, int i,
                          int j) {
  const int n = o.segments, k = o.cushion_subdivision;
  const int cylinder = 2 * n + 2 * (n - 2), cone = n + (n - 2);
  if (part == "Floor" || part == "Ceiling") return 2;
  const std::map<std::string, bool> door = {{"WallX0", i > 0},
                                            {"WallX1", i + 1 < o.rooms_x},
                                            {"WallZ0", j > 0},
                                            {"WallZ1", j + 1 < o.rooms_z}};
  if (door.count(part)) return door.at(part) ? 6 : 2;
  if (IsBuildingReveal(part)) return 8;
  if (EndsWith(part, "_Top")) return 12;
  if (EndsWith(part, "_Legs")) return 4 * cylinder;
  if (EndsWith(part, "_Seat") || EndsWith(part, "_Back")) return 6 * 2 * k * k;
  if (part == "Shelf") return 7 * 12;
  if (part == "Plant_Pot") return cylinder;
  if (part == "Plant_Foliage") return cone;
  if (part.rfind("Luminaire", 0) == 0) return 2;
  return -1;
}

void BuildingSurfaceBounds(const Surface& s, Vec3* lo, Vec3* hi) {
  *lo = Vec3::Constant(1e300);
  *hi = Vec3::Constant(-1e300);
  for (const Triangle& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      *lo = lo->cwiseMin(t.vertex(k));
      *hi = hi->cwiseMax(t.vertex(k));
    }
  }
}

std::vector<ProceduralBuildingOptions> Variants() {
  std::vector<ProceduralBuildingOptions> variants(4);
  variants[1].storeys = 2;
  variants[1].rooms_x = 3;
  variants[1].rooms_z = 1;
  variants[1].segments = 5;
  variants[1].cushion_subdivision = 1;
  variants[2].rooms_x = variants[2].rooms_z = 1;
  variants[2].workstations_per_room = 4;
  variants[2].luminaires_x = 3;
  variants[2].luminaires_z = 1;
  variants[2].segments = 32;
  variants[3].rooms_x = 2;
  variants[3].rooms_z = 3;
  variants[3].room_width_m = 5.0;
  variants[3].room_depth_m = 4.5;
  variants[3].workstations_per_room = 3;
  variants[3].seed = 7;
  return variants;
}

TEST(MakeFurnishedBuilding, TriangleCountsFollowTheHeaderFormula) {
  for (const ProceduralBuildingOptions& o : Variants()) {
    StatusOr<Scene> scene = MakeFurnishedBuilding(o);
    ASSERT_TRUE(scene.ok()) << scene.status();
    EXPECT_TRUE(ValidateScene(*scene, "test").ok()) << ValidateScene(*scene, "test");
    std::map<std::string, int> parts_per_room;
    int64_t total = 0;
    for (const Surface& s : scene->surfaces) {
      const ParsedBuildingName p = ParseBuildingName(s.name);
      ASSERT_FALSE(p.part.empty()) << s.name;
      EXPECT_EQ(static_cast<int>(s.triangles.size()), ExpectedPartTriangles(p.part, o, p.i, p.j))
          << s.name;
      total += static_cast<int64_t>(s.triangles.size());
      ++parts_per_room[std::to_string(p.s) + "/" + std::to_string(p.i) + "/" + std::to_string(p.j)];
    }
    EXPECT_EQ(total, BuildingTriangles(o));
    EXPECT_EQ(scene->TriangleCount(), BuildingTriangles(o));
    // 6 shell + the reveals of the doors at high x and z + 5 per
    // workstation + shelf + 2 plant + luminaires.
    const int parts = 6 + 5 * o.workstations_per_room + 3 + o.luminaires_x * o.luminaires_z;
    ASSERT_EQ(static_cast<int>(parts_per_room.size()), o.storeys * o.rooms_x * o.rooms_z);
    for (const auto& [room, count] : parts_per_room) {
      int s = 0, i = 0, j = 0;
      std::sscanf(room.c_str(), "%d/%d/%d", &s, &i, &j);
      EXPECT_EQ(count, parts + (i + 1 < o.rooms_x) + (j + 1 < o.rooms_z)) << room;
    }
  }
  // A default chair is "hundreds of triangles": 24 · 9 + 16 · 12 − 16.
  ProceduralBuildingOptions o;
  EXPECT_EQ(ExpectedPartTriangles("Chair0_Seat", o, 0, 0) * 2 +
                ExpectedPartTriangles("Chair0_Legs", o, 0, 0),
            392);
}

// Each room's shell is the boundary of its box (the grid cell inset by half
// a partition) less the door openings, faces in, and only interior walls
// have doors: with the doors' reveals, every storey is closed.
TEST(MakeFurnishedBuilding, RoomShellsAreClosedBoxesFacingIn) {
  for (const ProceduralBuildingOptions& o : Variants()) {
    StatusOr<Scene> scene = MakeFurnishedBuilding(o);
    ASSERT_TRUE(scene.ok()) << scene.status();
    const double w = o.room_width_m - kBuildingPartitionM, h = o.room_height_m;
    const double d = o.room_depth_m - kBuildingPartitionM;
    std::map<std::string, double> shell_area;
    std::map<std::string, int> doors;
    for (const Surface& s : scene->surfaces) {
      const ParsedBuildingName p = ParseBuildingName(s.name);
      if (!IsBuildingShell(p.part)) continue;
      Vec3 lo, hi;
      BuildingRoomBox(o, p.s, p.i, p.j, &lo, &hi);
      const Vec3 centre = 0.5 * (lo + hi);
      const std::string room =
          std::to_string(p.s) + "/" + std::to_string(p.i) + "/" + std::to_string(p.j);
      for (const Triangle& t : s.triangles) {
        shell_area[room] += t.AreaM2();
        // On the box's boundary: every vertex on one face plane shared by all three.
        const Vec3 rel = (t.Centroid() - lo).cwiseQuotient(Vec3(w, h, d));
        const double boundary =
            std::min({std::abs(rel.x()), std::abs(rel.x() - 1), std::abs(rel.y()),
                      std::abs(rel.y() - 1), std::abs(rel.z()), std::abs(rel.z() - 1)});
        EXPECT_LT(boundary, 1e-12) << s.name;
        EXPECT_GT(t.Normal().dot(centre - t.Centroid()), 0.0) << s.name << " faces out";
      }
      if (s.triangles.size() == 6) ++doors[room];
    }
    for (const auto& [room, area] : shell_area) {
      int s = 0, i = 0, j = 0;
      std::sscanf(room.c_str(), "%d/%d/%d", &s, &i, &j);
      const int interior = (i > 0) + (i + 1 < o.rooms_x) + (j > 0) + (j + 1 < o.rooms_z);
      EXPECT_EQ(doors[room], interior) << room;
      const double expected =
          2 * (w * d + w * h + d * h) - interior * o.door_width_m * o.door_height_m;
      EXPECT_NEAR(area, expected, 1e-9 * expected) << room;
    }
  }
}

TEST(MakeFurnishedBuilding, FurnitureStaysInsideItsRoomAndLuminairesFaceDown) {
  for (const ProceduralBuildingOptions& o : Variants()) {
    StatusOr<Scene> scene = MakeFurnishedBuilding(o);
    ASSERT_TRUE(scene.ok()) << scene.status();
    for (const Surface& s : scene->surfaces) {
      const ParsedBuildingName p = ParseBuildingName(s.name);
      if (IsBuildingShell(p.part) || IsBuildingReveal(p.part)) continue;
      Vec3 room_lo, room_hi;
      BuildingRoomBox(o, p.s, p.i, p.j, &room_lo, &room_hi);
      Vec3 lo, hi;
      BuildingSurfaceBounds(s, &lo, &hi);
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(lo[c], room_lo[c] + 0.005) << s.name << " axis " << c;
        EXPECT_LE(hi[c], room_hi[c] - 0.005) << s.name << " axis " << c;
      }
      EXPECT_GE(lo.y(), room_lo.y() + 0.01) << s.name << " rests on the floor";
      if (p.part.rfind("Luminaire", 0) == 0) {
        EXPECT_TRUE(scene->materials[s.material].IsEmitter()) << s.name;
        for (const Triangle& t : s.triangles) EXPECT_LT(t.Normal().y(), -0.999) << s.name;
      } else {
        EXPECT_FALSE(scene->materials[s.material].IsEmitter()) << s.name;
      }
    }
  }
}

// Neighbouring rooms' shells are a partition apart (never in one plane),
// storeys a slab apart, and each interior door has one reveal: two jambs,
// soffit and sill through the partition, facing into the opening.
TEST(MakeFurnishedBuilding, RoomsArePartitionsApartAndDoorsHaveReveals) {
  for (const ProceduralBuildingOptions& o : Variants()) {
    StatusOr<Scene> scene = MakeFurnishedBuilding(o);
    ASSERT_TRUE(scene.ok()) << scene.status();
    std::map<std::string, std::pair<Vec3, Vec3>> shell_bounds;
    std::map<std::string, int> reveals;
    for (const Surface& s : scene->surfaces) {
      const ParsedBuildingName p = ParseBuildingName(s.name);
      const std::string room =
          std::to_string(p.s) + "/" + std::to_string(p.i) + "/" + std::to_string(p.j);
      if (IsBuildingShell(p.part)) {
        Vec3 lo, hi;
        BuildingSurfaceBounds(s, &lo, &hi);
        auto [it, fresh] = shell_bounds.emplace(room, std::make_pair(lo, hi));
        if (!fresh) {
          it->second.first = it->second.first.cwiseMin(lo);
          it->second.second = it->second.second.cwiseMax(hi);
        }
      }
      if (!IsBuildingReveal(p.part)) continue;
      ++reveals[room];
      // The opening: centred on the grid line between room (i, j) and its
      // neighbour at high x (DoorX1) or high z (DoorZ1).
      const bool x = p.part == "DoorX1";
      const double y0 = p.s * (o.room_height_m + o.slab_m);
      const Vec3 centre = x ? Vec3((p.i + 1) * o.room_width_m, y0 + 0.5 * o.door_height_m,
                                   (p.j + 0.5) * o.room_depth_m)
                            : Vec3((p.i + 0.5) * o.room_width_m, y0 + 0.5 * o.door_height_m,
                                   (p.j + 1) * o.room_depth_m);
      const Vec3 half_size = 0.5 * (x ? Vec3(kBuildingPartitionM, o.door_height_m, o.door_width_m)
                                      : Vec3(o.door_width_m, o.door_height_m, kBuildingPartitionM));
      double area = 0.0;
      for (const Triangle& t : s.triangles) {
        area += t.AreaM2();
        EXPECT_GT(t.Normal().dot(centre - t.Centroid()), 0.0) << s.name << " faces away";
        for (int k = 0; k < 3; ++k) {
          const Vec3 off = (t.vertex(k) - centre).cwiseAbs() - half_size;
          EXPECT_LT(off.maxCoeff(), 1e-12) << s.name << " leaves the opening";
        }
      }
      const double expected =
          2 * kBuildingPartitionM * (o.door_width_m + o.door_height_m);  // Jambs, soffit, sill.
      EXPECT_NEAR(area, expected, 1e-9) << s.name;
    }
    for (const auto& [room, bounds] : shell_bounds) {
      int s = 0, i = 0, j = 0;
      std::sscanf(room.c_str(), "%d/%d/%d", &s, &i, &j);
      EXPECT_EQ(reveals[room], (i + 1 < o.rooms_x) + (j + 1 < o.rooms_z)) << room;
      Vec3 lo, hi;
      BuildingRoomBox(o, s, i, j, &lo, &hi);
      EXPECT_LT((bounds.first - lo).norm() + (bounds.second - hi).norm(), 1e-12) << room;
    }
    for (auto a = shell_bounds.begin(); a != shell_bounds.end(); ++a) {
      for (auto b = std::next(a); b != shell_bounds.end(); ++b) {
        const Vec3 gap =
            (a->second.first - b->second.second).cwiseMax(b->second.first - a->second.second);
        const bool apart =
            std::max(gap.x(), gap.z()) > kBuildingPartitionM - 1e-9 || gap.y() > o.slab_m - 1e-9;
        EXPECT_TRUE(apart) << "rooms " << a->first << " and " << b->first << " are closer than a "
                           << "partition: gap " << gap.transpose();
      }
    }
  }
}

TEST(MakeFurnishedBuilding, SameOptionsSameSceneAndDeskTopsWhereTheHeaderSays) {
  ProceduralBuildingOptions o;
  o.rooms_x = 3;
  StatusOr<Scene> a = MakeFurnishedBuilding(o), b = MakeFurnishedBuilding(o);
  o.seed = 2;
  StatusOr<Scene> c = MakeFurnishedBuilding(o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->surfaces.size(), b->surfaces.size());
  bool seed_matters = false;
  for (size_t k = 0; k < a->surfaces.size(); ++k) {
    const Surface &sa = a->surfaces[k], &sb = b->surfaces[k], &sc = c->surfaces[k];
    ASSERT_EQ(sa.name, sb.name);
    ASSERT_EQ(sa.triangles.size(), sb.triangles.size());
    for (size_t t = 0; t < sa.triangles.size(); ++t) {
      for (int v = 0; v < 3; ++v) {
        EXPECT_EQ(sa.triangles[t].vertex(v), sb.triangles[t].vertex(v)) << sa.name;
        if (sa.triangles[t].vertex(v) != sc.triangles[t].vertex(v)) seed_matters = true;
      }
    }
  }
  EXPECT_TRUE(seed_matters);
  for (const Scene* scene : {&*a, &*c}) {
    const ProceduralBuildingOptions& used = scene == &*a ? ProceduralBuildingOptions() : o;
    ProceduralBuildingOptions layout = used;
    layout.rooms_x = 3;
    for (int i = 0; i < 3; ++i) {
      for (int w = 0; w < layout.workstations_per_room; ++w) {
        const std::string name =
            "S0_R" + std::to_string(i) + "_1_Desk" + std::to_string(w) + "_Top";
        const int index = scene->FindSurface(name);
        ASSERT_GE(index, 0) << name;
        Vec3 lo, hi;
        BuildingSurfaceBounds(scene->surfaces[index], &lo, &hi);
        const DeskTop top = BuildingDeskTop(layout, 0, i, 1, w);
        EXPECT_NEAR(lo.x(), top.x0, 1e-12) << name;
        EXPECT_NEAR(hi.x(), top.x1, 1e-12) << name;
        EXPECT_NEAR(lo.z(), top.z0, 1e-12) << name;
        EXPECT_NEAR(hi.z(), top.z1, 1e-12) << name;
        EXPECT_NEAR(hi.y(), top.y, 1e-12) << name;
      }
    }
  }
}

TEST(BuildingForTriangles, ReachesEachSizeOfTheLadderWithoutOvershootingMuch) {
  for (int64_t target :
       {int64_t{1}, int64_t{1000}, int64_t{10000}, int64_t{100000}, int64_t{1000000}}) {
    const ProceduralBuildingOptions o = BuildingForTriangles(target);
    EXPECT_TRUE(o.Validate().ok()) << o.Validate();
    const int64_t triangles = BuildingTriangles(o);
    EXPECT_GE(triangles, target);
    // One room at least; beyond that, rounding up to whole rows of rooms.
    EXPECT_LE(triangles, std::max<int64_t>(1400, target + target / 4)) << target;
    EXPECT_LE(o.rooms_x * o.rooms_z, 64) << target;
  }
}

TEST(ProceduralBuildingOptions, RejectsOutOfRangeFieldsNamingThem) {
  ProceduralBuildingOptions o;
  o.segments = 2;
  ASSERT_FALSE(o.Validate().ok());
  EXPECT_NE(o.Validate().message().find("segments"), std::string::npos) << o.Validate();
  o = ProceduralBuildingOptions();
  o.workstations_per_room = 5;
  EXPECT_NE(o.Validate().message().find("workstations_per_room"), std::string::npos);
  o = ProceduralBuildingOptions();
  o.storeys = o.rooms_x = o.rooms_z = 64;
  EXPECT_NE(o.Validate().message().find("triangles"), std::string::npos) << o.Validate();
  EXPECT_FALSE(MakeFurnishedBuilding(o).ok());
}

}  // namespace
}  // namespace radiopt
