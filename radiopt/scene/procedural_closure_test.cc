// The procedural scenes' rooms are closed (procedural_scene.h): no two
// surfaces lie back to back in one plane, and light leaving the front of any
// surface — through the doors too — never reaches the back of a room's
// shell nor leaves the scene. Checked with rays cast here (brute force, no
// solver), on small buildings and floors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "radiopt/scene/coplanar_overlap.h"
#include "radiopt/scene/procedural_scene.h"

namespace radiopt {
namespace {

// A shell surface of either generator: floor, ceiling, wall or door reveal.
bool IsClosureShell(const std::string& name) {
  const size_t last = name.rfind('_');
  const std::string part = last == std::string::npos ? name : name.substr(last + 1);
  return part == "Floor" || part == "Ceiling" || part.rfind("Wall", 0) == 0 ||
         part.rfind("Door", 0) == 0;
}

// splitmix64 and its uniform [0, 1): the same rays on every standard library.
class ClosureRandom {
 public:
  explicit ClosureRandom(uint64_t seed) : state_(seed) {}
  double Uniform() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  uint64_t state_;
};

struct FlatTriangle {
  Triangle t;
  int surface = -1;
};

std::vector<FlatTriangle> ClosureTriangles(const Scene& scene) {
  std::vector<FlatTriangle> all;
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    for (const Triangle& t : scene.surfaces[s].triangles) all.push_back({t, static_cast<int>(s)});
  }
  return all;
}

// Möller–Trumbore, edges inclusive by 1e-9 (no ray slips between two
// triangles sharing an edge): the ray parameter of the hit, or +inf.
double HitDistance(const Triangle& t, const Vec3& origin, const Vec3& dir) {
  const Vec3 e1 = t.p1 - t.p0, e2 = t.p2 - t.p0;
  const Vec3 p = dir.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-15) return INFINITY;
  const Vec3 s = origin - t.p0;
  const double u = s.dot(p) / det;
  if (u < -1e-9 || u > 1 + 1e-9) return INFINITY;
  const Vec3 q = s.cross(e1);
  const double v = dir.dot(q) / det;
  if (v < -1e-9 || u + v > 1 + 1e-9) return INFINITY;
  const double distance = e2.dot(q) / det;
  return distance > 1e-7 ? distance : INFINITY;
}

struct ClosureCount {
  int rays = 0;
  int escaped = 0;
  int shell_backs = 0;  // First hit on the back of a floor, ceiling, wall or reveal.
  int other_backs = 0;  // On the back of anything else (a luminaire's, seen by the ceiling).
  std::string first_shell_back;
};

// `rays_per_triangle` rays from random points of every triangle's front,
// cosine-distributed, each followed to its first hit.
ClosureCount CastClosureRays(const Scene& scene, int rays_per_triangle) {
  const std::vector<FlatTriangle> all = ClosureTriangles(scene);
  ClosureRandom rng(1);
  ClosureCount count;
  for (const FlatTriangle& from : all) {
    const Vec3 n = from.t.Normal();
    const Vec3 a = (std::abs(n.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)).cross(n).normalized();
    const Vec3 b = n.cross(a);
    for (int r = 0; r < rays_per_triangle; ++r) {
      double u = rng.Uniform(), v = rng.Uniform();
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      const Vec3 origin = from.t.p0 + u * (from.t.p1 - from.t.p0) + v * (from.t.p2 - from.t.p0);
      const double phi = 2 * kPi * rng.Uniform(), r2 = rng.Uniform();
      const Vec3 dir = std::sqrt(r2) * (std::cos(phi) * a + std::sin(phi) * b) +
                       std::sqrt(std::max(0.0, 1 - r2)) * n;
      double nearest = INFINITY;
      const FlatTriangle* hit = nullptr;
      for (const FlatTriangle& to : all) {
        if (&to == &from) continue;
        const double distance = HitDistance(to.t, origin, dir);
        if (distance < nearest) {
          nearest = distance;
          hit = &to;
        }
      }
      ++count.rays;
      if (hit == nullptr) {
        ++count.escaped;
      } else if (dir.dot(hit->t.ScaledNormal()) > 0.0) {
        const std::string& name = scene.surfaces[hit->surface].name;
        if (IsClosureShell(name)) {
          if (count.shell_backs++ == 0)
            count.first_shell_back = name + " (from " + scene.surfaces[from.surface].name + ")";
        } else {
          ++count.other_backs;
        }
      }
    }
  }
  return count;
}

// Total area over which two triangles of different surfaces lie in one
// plane back to back (opposite normals, zero distance).
double BackToBackAreaM2(const Scene& scene, std::string* example) {
  const std::vector<FlatTriangle> all = ClosureTriangles(scene);
  double area = 0.0;
  for (size_t x = 0; x < all.size(); ++x) {
    for (size_t y = x + 1; y < all.size(); ++y) {
      if (all[x].surface == all[y].surface) continue;
      if (all[x].t.Normal().dot(all[y].t.Normal()) > -0.999) continue;
      Triangle flipped = all[y].t;
      std::swap(flipped.p1, flipped.p2);
      const double overlap = CoplanarOverlapAreaM2(all[x].t, flipped);
      if (overlap > 0.0 && area == 0.0) {
        *example =
            scene.surfaces[all[x].surface].name + " and " + scene.surfaces[all[y].surface].name;
      }
      area += overlap;
    }
  }
  return area;
}

void ExpectClosed(const std::string& label, const Scene& scene, int rays_per_triangle) {
  std::string pair;
  EXPECT_EQ(BackToBackAreaM2(scene, &pair), 0.0) << "back to back: " << pair;
  const std::vector<CoplanarOverlap> overlaps = FindCoplanarOverlaps(scene);
  EXPECT_TRUE(overlaps.empty()) << Describe(scene, overlaps.front());
  const ClosureCount count = CastClosureRays(scene, rays_per_triangle);
  std::cout << "[ numbers  ] " << label << ": " << scene.TriangleCount() << " triangles, "
            << count.rays << " rays: " << count.escaped << " escape, " << count.shell_backs
            << " reach the back of a shell surface, " << count.other_backs
            << " the back of another (an emitter's, seen from the ceiling)\n";
  EXPECT_GT(count.rays, 1000);
  EXPECT_EQ(count.escaped, 0);
  EXPECT_EQ(count.shell_backs, 0) << "first: " << count.first_shell_back;
}

// Two storeys of 2 × 2 rooms, light furniture: every room has doors into
// two neighbours, and the storeys stack.
TEST(ProceduralClosure, BuildingIsClosedWithNoWallsBackToBack) {
  ProceduralBuildingOptions o;
  o.storeys = 2;
  o.rooms_x = o.rooms_z = 2;
  o.workstations_per_room = 1;
  o.segments = 3;
  o.cushion_subdivision = 1;
  StatusOr<Scene> scene = MakeFurnishedBuilding(o);
  ASSERT_TRUE(scene.ok()) << scene.status();
  ExpectClosed("building 2 x 2 x 2", *scene, 4);
}

TEST(ProceduralClosure, FloorIsClosedWithNoWallsBackToBack) {
  ProceduralFloorOptions o;
  o.rooms_x = 3;
  o.rooms_z = 2;
  o.chairs_per_room = 2;
  StatusOr<Scene> scene = MakeFurnishedFloor(o);
  ASSERT_TRUE(scene.ok()) << scene.status();
  ExpectClosed("floor 3 x 2", *scene, 16);
}

}  // namespace
}  // namespace radiopt
