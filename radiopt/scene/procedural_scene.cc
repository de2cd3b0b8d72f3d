#include "radiopt/scene/procedural_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "radiopt/base/format.h"
#include "radiopt/base/option_check.h"

namespace radiopt {
namespace {

// Gaps that keep furniture off the floor and off each other: surfaces in
// contact would be coplanar, facing pairs at zero distance.
constexpr double kFloorGapM = 0.01;
constexpr double kPanelSizeM = 0.6;
constexpr double kPanelDropM = 0.02;
// Thickness of every wall: each room's shell is its grid cell inset by half
// of it on all four sides, so neighbouring rooms' walls are a partition's
// thickness apart instead of back to back in one plane.
constexpr double kPartitionM = 0.10;
// Upper bound on the triangles a scene may have (about 2 GB of elements
// before any refinement), so a typo in the options fails fast.
constexpr double kMaxTriangles = 2e7;

// A portable generator mapping: std::uniform_real_distribution differs
// between standard libraries, and the scene must be the same everywhere.
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  // splitmix64.
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(Next() >> 11) * 0x1.0p-53;
  }
  // Uniform integer in [0, n).
  int Below(int n) { return static_cast<int>(Next() % static_cast<uint64_t>(n)); }

 private:
  uint64_t state_;
};

// Appends the parallelogram origin + [0, 1] u + [0, 1] v split into k × k
// quads, each two triangles whose front faces along u × v.
void AppendQuad(const Vec3& origin, const Vec3& u, const Vec3& v, int k,
                std::vector<Triangle>* triangles) {
  const Vec3 du = u / k, dv = v / k;
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) {
      const Vec3 o = origin + a * du + b * dv;
      triangles->push_back(Triangle{o, o + du, o + du + dv});
      triangles->push_back(Triangle{o, o + du + dv, o + dv});
    }
  }
}

// Like AppendQuad, but orders the edges so the front faces along `facing`.
void AppendFacingQuad(const Vec3& origin, const Vec3& u, const Vec3& v, const Vec3& facing, int k,
                      std::vector<Triangle>* triangles) {
  if (u.cross(v).dot(facing) >= 0.0) {
    AppendQuad(origin, u, v, k, triangles);
  } else {
    AppendQuad(origin, v, u, k, triangles);
  }
}

// The six faces of the axis-aligned box [lo, hi], facing out.
std::vector<Triangle> BoxTriangles(const Vec3& lo, const Vec3& hi, int k) {
  const Vec3 dx(hi.x() - lo.x(), 0, 0), dy(0, hi.y() - lo.y(), 0), dz(0, 0, hi.z() - lo.z());
  std::vector<Triangle> triangles;
  AppendFacingQuad(lo, dx, dz, Vec3(0, -1, 0), k, &triangles);
  AppendFacingQuad(lo + dy, dx, dz, Vec3(0, 1, 0), k, &triangles);
  AppendFacingQuad(lo, dy, dz, Vec3(-1, 0, 0), k, &triangles);
  AppendFacingQuad(lo + dx, dy, dz, Vec3(1, 0, 0), k, &triangles);
  AppendFacingQuad(lo, dx, dy, Vec3(0, 0, -1), k, &triangles);
  AppendFacingQuad(lo + dz, dx, dy, Vec3(0, 0, 1), k, &triangles);
  return triangles;
}

// A triangle with its vertices ordered so that its front faces along `facing`.
Triangle Facing(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& facing) {
  Triangle t{a, b, c};
  if (t.ScaledNormal().dot(facing) < 0.0) std::swap(t.p1, t.p2);
  return t;
}

// A point on the circle of radius r around (cx, cz) at height y, angle 2π i/n.
Vec3 OnCircle(double cx, double cz, double r, double y, int i, int n) {
  const double a = 2.0 * kPi * i / n;
  return Vec3(cx + r * std::cos(a), y, cz + r * std::sin(a));
}

// An n-gon fan at height y facing `facing` (±y): n − 2 triangles.
void AppendDisc(double cx, double cz, double r, double y, int n, const Vec3& facing,
                std::vector<Triangle>* triangles) {
  const Vec3 first = OnCircle(cx, cz, r, y, 0, n);
  for (int i = 1; i + 1 < n; ++i)
    triangles->push_back(
        Facing(first, OnCircle(cx, cz, r, y, i, n), OnCircle(cx, cz, r, y, i + 1, n), facing));
}

// A closed vertical cylinder of n segments from y0 to y1: 4n − 4 triangles.
void AppendCylinder(double cx, double cz, double r, double y0, double y1, int n,
                    std::vector<Triangle>* triangles) {
  for (int i = 0; i < n; ++i) {
    const Vec3 b0 = OnCircle(cx, cz, r, y0, i, n), b1 = OnCircle(cx, cz, r, y0, i + 1, n);
    const Vec3 t0 = OnCircle(cx, cz, r, y1, i, n), t1 = OnCircle(cx, cz, r, y1, i + 1, n);
    const Vec3 out = 0.5 * (b0 + b1) - Vec3(cx, y0, cz);
    triangles->push_back(Facing(b0, b1, t1, out));
    triangles->push_back(Facing(b0, t1, t0, out));
  }
  AppendDisc(cx, cz, r, y0, n, Vec3(0, -1, 0), triangles);
  AppendDisc(cx, cz, r, y1, n, Vec3(0, 1, 0), triangles);
}

// A closed cone of n segments, base at y0, apex at y1: 2n − 2 triangles.
void AppendCone(double cx, double cz, double r, double y0, double y1, int n,
                std::vector<Triangle>* triangles) {
  const Vec3 apex(cx, y1, cz);
  for (int i = 0; i < n; ++i) {
    const Vec3 b0 = OnCircle(cx, cz, r, y0, i, n), b1 = OnCircle(cx, cz, r, y0, i + 1, n);
    const Vec3 out = 0.5 * (b0 + b1) - Vec3(cx, y0, cz) + Vec3(0, 0.1 * r, 0);
    triangles->push_back(Facing(b0, b1, apex, out));
  }
  AppendDisc(cx, cz, r, y0, n, Vec3(0, -1, 0), triangles);
}

void AppendBox(const Vec3& lo, const Vec3& hi, int k, std::vector<Triangle>* triangles) {
  std::vector<Triangle> box = BoxTriangles(lo, hi, k);
  triangles->insert(triangles->end(), box.begin(), box.end());
}

// A wall of `length` × `height` from `origin` along unit `along` and up +y,
// facing `facing`; with a door, the opening [(length − w)/2, (length + w)/2]
// × [0, door height] is left out as three quads (two jambs and a lintel).
std::vector<Triangle> WallTriangles(const Vec3& origin, const Vec3& along, double length,
                                    double height, const Vec3& facing, bool door,
                                    double door_width_m, double door_height_m, int subdivision) {
  const Vec3 up(0, 1, 0);
  std::vector<Triangle> triangles;
  const int k = subdivision;
  if (!door) {
    AppendFacingQuad(origin, length * along, height * up, facing, k, &triangles);
    return triangles;
  }
  const double s0 = 0.5 * (length - door_width_m), s1 = 0.5 * (length + door_width_m);
  AppendFacingQuad(origin, s0 * along, height * up, facing, k, &triangles);
  AppendFacingQuad(origin + s1 * along, (length - s1) * along, height * up, facing, k, &triangles);
  AppendFacingQuad(origin + s0 * along + door_height_m * up, (s1 - s0) * along,
                   (height - door_height_m) * up, facing, k, &triangles);
  return triangles;
}

// The reveal of a door opening through a partition, closing the wall's
// cavity around the opening: two jambs, the lintel's soffit and the sill,
// each facing into the opening. `bottom_centre` is the opening's centre at
// floor level on the partition's mid-plane, `along` the unit direction
// along the wall, `across` the unit normal through it.
std::vector<Triangle> DoorRevealTriangles(const Vec3& bottom_centre, const Vec3& along,
                                          const Vec3& across, double door_width_m,
                                          double door_height_m, int subdivision) {
  const Vec3 up(0, 1, 0);
  const int k = subdivision;
  const Vec3 low = bottom_centre - 0.5 * door_width_m * along - 0.5 * kPartitionM * across;
  const Vec3 through = kPartitionM * across, height = door_height_m * up;
  const Vec3 width = door_width_m * along;
  std::vector<Triangle> triangles;
  AppendFacingQuad(low, through, height, along, k, &triangles);
  AppendFacingQuad(low + width, through, height, -along, k, &triangles);
  AppendFacingQuad(low + height, width, through, -up, k, &triangles);
  AppendFacingQuad(low, width, through, up, k, &triangles);
  return triangles;
}

// The shell of a room: floor, ceiling and four walls facing in over the
// box `lo` + [0, size], the walls at the high x (z) side with a door if
// door_x1 (door_z1), those at the low side if door_x0 (door_z0), each door
// centred; then the reveals of the high-side doors ("DoorX1", "DoorZ1": a
// door belongs to the room on its low side), centred on the partition half
// a partition's thickness beyond the wall.
struct ShellDoors {
  bool x0 = false, x1 = false, z0 = false, z1 = false;
};

void AddRoomShell(const std::string& prefix, const Vec3& lo, const Vec3& size,
                  const ShellDoors& doors, double door_width_m, double door_height_m, int k,
                  int floor_material, int ceiling_material, int wall_material, SceneBuilder* b) {
  const Vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  const double w = size.x(), h = size.y(), d = size.z();
  const double dw = door_width_m, dh = door_height_m;
  std::vector<Triangle> t;
  AppendFacingQuad(lo, w * ex, d * ez, ey, k, &t);
  b->AddSurface(prefix + "Floor", floor_material, std::move(t));
  t.clear();
  AppendFacingQuad(lo + h * ey, w * ex, d * ez, -ey, k, &t);
  b->AddSurface(prefix + "Ceiling", ceiling_material, std::move(t));
  b->AddSurface(prefix + "WallX0", wall_material,
                WallTriangles(lo, ez, d, h, ex, doors.x0, dw, dh, k));
  b->AddSurface(prefix + "WallX1", wall_material,
                WallTriangles(lo + w * ex, ez, d, h, -ex, doors.x1, dw, dh, k));
  b->AddSurface(prefix + "WallZ0", wall_material,
                WallTriangles(lo, ex, w, h, ez, doors.z0, dw, dh, k));
  b->AddSurface(prefix + "WallZ1", wall_material,
                WallTriangles(lo + d * ez, ex, w, h, -ez, doors.z1, dw, dh, k));
  const double half = 0.5 * kPartitionM;
  if (doors.x1) {
    b->AddSurface(prefix + "DoorX1", wall_material,
                  DoorRevealTriangles(lo + Vec3(w + half, 0, 0.5 * d), ez, ex, dw, dh, k));
  }
  if (doors.z1) {
    b->AddSurface(prefix + "DoorZ1", wall_material,
                  DoorRevealTriangles(lo + Vec3(0.5 * w, 0, d + half), ex, ez, dw, dh, k));
  }
}

struct Materials {
  int carpet, paint, ceiling, wood, fabric, cabinet, panel;
  int leaves = -1, pot = -1;  // The building's plant only.
};

Materials AddMaterials(bool grey, double panel_luminance_cd_per_m2, bool plant, SceneBuilder* b) {
  // The grey variant keeps each material's luminance, so the light levels
  // stay comparable while the solve needs one channel.
  auto colour = [&](double r, double g, double bl) {
    const Rgb rgb(r, g, bl);
    return grey ? Rgb(Rgb::Constant(Luminance(rgb))) : rgb;
  };
  Materials m;
  m.carpet = b->AddMaterial("Carpet", colour(0.30, 0.25, 0.20));
  m.paint = b->AddMaterial("WallPaint", colour(0.70, 0.66, 0.58));
  m.ceiling = b->AddMaterial("CeilingTile", colour(0.80, 0.80, 0.80));
  m.wood = b->AddMaterial("Wood", colour(0.50, 0.38, 0.26));
  m.fabric = b->AddMaterial("Fabric", colour(0.15, 0.22, 0.40));
  m.cabinet = b->AddMaterial("CabinetGrey", colour(0.55, 0.55, 0.52));
  m.panel = b->AddMaterial("PanelDiffuser", colour(0.75, 0.75, 0.75),
                           Rgb::Constant(panel_luminance_cd_per_m2));
  if (plant) {
    m.leaves = b->AddMaterial("PlantLeaves", colour(0.12, 0.30, 0.10));
    m.pot = b->AddMaterial("Terracotta", colour(0.45, 0.25, 0.15));
  }
  return m;
}

void AddRoom(int i, int j, const ProceduralFloorOptions& o, const Materials& m, Random* rng,
             SceneBuilder* b) {
  const double w = o.room_width_m, h = o.room_height_m, d = o.room_depth_m;
  const int k = o.subdivision;
  const Vec3 corner(i * w, 0, j * d);
  const std::string prefix = "Room" + std::to_string(i) + "_" + std::to_string(j) + "_";
  const Vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);

  // Shell, facing in, inset by half a partition from the grid cell.
  const double shell_inset = 0.5 * kPartitionM;
  const ShellDoors doors{i > 0, i + 1 < o.rooms_x, j > 0, j + 1 < o.rooms_z};
  AddRoomShell(prefix, corner + Vec3(shell_inset, 0, shell_inset),
               Vec3(w - kPartitionM, h, d - kPartitionM), doors, o.door_width_m, o.door_height_m, k,
               m.carpet, m.ceiling, m.paint, b);
  std::vector<Triangle> t;

  // Table: a 1.6 × 0.9 m top (0.72..0.76 m) on four 5 cm legs, near the
  // centre. The offsets stay small enough that, for rooms of at least
  // 4 × 3.5 m, chairs never reach the cabinet's corner or a wall.
  const double cx = corner.x() + 0.5 * w + rng->Uniform(-0.3, 0.3);
  const double cz = corner.z() + 0.5 * d + rng->Uniform(-0.15, 0.15);
  const double half_x = 0.8, half_z = 0.45, leg = 0.05, inset = 0.05;
  b->AddSurface(
      prefix + "TableTop", m.wood,
      BoxTriangles({cx - half_x, 0.72, cz - half_z}, {cx + half_x, 0.76, cz + half_z}, k));
  const std::array<std::pair<double, double>, 4> legs = {
      std::make_pair(-1.0, -1.0), std::make_pair(1.0, -1.0), std::make_pair(-1.0, 1.0),
      std::make_pair(1.0, 1.0)};
  for (int l = 0; l < 4; ++l) {
    const double lx = cx + legs[l].first * (half_x - inset - 0.5 * leg);
    const double lz = cz + legs[l].second * (half_z - inset - 0.5 * leg);
    b->AddSurface(prefix + "TableLeg" + std::to_string(l), m.wood,
                  BoxTriangles({lx - 0.5 * leg, kFloorGapM, lz - 0.5 * leg},
                               {lx + 0.5 * leg, 0.71, lz + 0.5 * leg}, k));
  }

  // Chairs: a 0.45 m seat block 10 cm from the table and a full-height
  // backrest 1 cm behind it, so no two boxes touch.
  struct Place {
    double x, z;    // Seat centre relative to the table centre.
    double bx, bz;  // Unit direction from the seat to its backrest.
  };
  const double seat = 0.45, gap = 0.10, back = 0.05;
  const double side = half_z + gap + 0.5 * seat, end = half_x + gap + 0.5 * seat;
  const std::array<Place, 6> places = {Place{-0.4, -side, 0, -1}, Place{0.4, -side, 0, -1},
                                       Place{-0.4, side, 0, 1},   Place{0.4, side, 0, 1},
                                       Place{-end, 0, -1, 0},     Place{end, 0, 1, 0}};
  for (int c = 0; c < o.chairs_per_room; ++c) {
    const Place& p = places[c];
    const Vec3 centre(cx + p.x, 0, cz + p.z);
    const std::string name = prefix + "Chair" + std::to_string(c);
    b->AddSurface(name + "_Seat", m.fabric,
                  BoxTriangles(centre + Vec3(-0.5 * seat, kFloorGapM, -0.5 * seat),
                               centre + Vec3(0.5 * seat, 0.46, 0.5 * seat), k));
    // The backrest spans the seat's width across the backrest direction.
    const Vec3 dir(p.bx, 0, p.bz), across(std::abs(p.bz), 0, std::abs(p.bx));
    const Vec3 near = centre + (0.5 * seat + 0.01) * dir, far = near + back * dir;
    const Vec3 lo = near.cwiseMin(far) - 0.5 * seat * across;
    const Vec3 hi = near.cwiseMax(far) + 0.5 * seat * across;
    b->AddSurface(name + "_Back", m.fabric,
                  BoxTriangles(Vec3(lo.x(), kFloorGapM, lo.z()), Vec3(hi.x(), 0.91, hi.z()), k));
  }

  // Cabinet: 1.0 × 0.45 × 1.8 m, 2 cm off a z wall and 15 cm from an x
  // wall, in a corner drawn from the seed (doors are centred, corners free).
  // Chairs reach 1.21 m from the room's centre along z, the cabinet's front
  // stays 1.23 m from it in a room of 3.5 m (3.4 m inside its walls).
  const int cabinet_corner = rng->Below(4);
  const bool high_x = cabinet_corner & 1, high_z = cabinet_corner & 2;
  const double x0 = high_x ? corner.x() + w - shell_inset - 1.15 : corner.x() + shell_inset + 0.15;
  const double z0 = high_z ? corner.z() + d - shell_inset - 0.47 : corner.z() + shell_inset + 0.02;
  b->AddSurface(prefix + "Cabinet", m.cabinet,
                BoxTriangles({x0, kFloorGapM, z0}, {x0 + 1.0, 1.81, z0 + 0.45}, k));

  // Ceiling panels: 2-4 of the four quarter-point slots, facing down.
  std::array<int, 4> slots = {0, 1, 2, 3};
  for (int s = 3; s > 0; --s) std::swap(slots[s], slots[rng->Below(s + 1)]);
  const int panels = 2 + rng->Below(3);
  for (int p = 0; p < panels; ++p) {
    const double px = corner.x() + ((slots[p] & 1) ? 0.75 : 0.25) * w;
    const double pz = corner.z() + ((slots[p] & 2) ? 0.75 : 0.25) * d;
    t.clear();
    const double half = 0.5 * kPanelSizeM;
    AppendFacingQuad(Vec3(px - half, h - kPanelDropM, pz - half), kPanelSizeM * ex,
                     kPanelSizeM * ez, -ey, k, &t);
    b->AddSurface(prefix + "Panel" + std::to_string(p), m.panel, std::move(t));
  }

  // One spot at the room's centre, 15 cm below the ceiling, onto the table.
  const Vec3 spot(corner.x() + 0.5 * w, h - 0.15, corner.z() + 0.5 * d);
  const Vec3 target(cx, 0.76, cz);
  b->AddSpotLight(prefix + "Spot", spot, (target - spot).normalized(), o.spot_exponent,
                  o.spot_flux_lm);
}

// Per-room randomness from the seed and the room's place, so that any one
// room (BuildingDeskTop) can be laid out without building the others.
Random RoomRandom(uint64_t seed, int s, int i, int j) {
  return Random(seed ^ (0x51ED270B27E2A7ULL * (static_cast<uint64_t>(s) * 4096 + i * 64 + j + 1)));
}

// Where desk w of a room with its low corner at `corner` goes, and the
// plant's corner (0: low z, 1: high z): the room's random draws, in order.
struct RoomLayout {
  std::array<double, 4> desk_jitter_m{};
  int plant_corner = 0;
};

RoomLayout DrawRoomLayout(uint64_t seed, int s, int i, int j) {
  Random rng = RoomRandom(seed, s, i, j);
  RoomLayout layout;
  for (double& jitter : layout.desk_jitter_m) jitter = rng.Uniform(-0.1, 0.1);
  layout.plant_corner = rng.Below(2);
  return layout;
}

constexpr double kDeskHalfX = 0.7, kDeskHalfZ = 0.35, kDeskTopY = 0.74, kDeskTopThick = 0.03;
constexpr double kPieceGap = 0.005;  // Between pieces that would touch.

// The centre of desk w's top relative to the room's corner: two rows
// (z = 0.3 D, 0.65 D) of two (x = 0.3 W, 0.7 W), filled row by row.
Vec3 DeskCentre(const ProceduralBuildingOptions& o, const RoomLayout& layout, int w) {
  const double fx = (w % 2 == 0) ? 0.3 : 0.7, fz = (w / 2 == 0) ? 0.3 : 0.65;
  return Vec3(fx * o.room_width_m + layout.desk_jitter_m[w], kDeskTopY, fz * o.room_depth_m);
}

int64_t CylinderTriangles(int n) { return 4 * n - 4; }
int64_t ChairTriangles(const ProceduralBuildingOptions& o) {
  return 24 * o.cushion_subdivision * o.cushion_subdivision + 4 * CylinderTriangles(o.segments);
}
int64_t DeskTriangles(const ProceduralBuildingOptions& o) {
  return 12 + 4 * CylinderTriangles(o.segments);
}

void AddBuildingRoom(int s, int i, int j, const ProceduralBuildingOptions& o, const Materials& m,
                     SceneBuilder* b) {
  const double w = o.room_width_m, h = o.room_height_m, d = o.room_depth_m;
  const int n = o.segments, kc = o.cushion_subdivision;
  const double y0 = s * (o.room_height_m + o.slab_m);
  const Vec3 corner(i * w, y0, j * d);
  const std::string prefix =
      "S" + std::to_string(s) + "_R" + std::to_string(i) + "_" + std::to_string(j) + "_";
  const Vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  const RoomLayout layout = DrawRoomLayout(o.seed, s, i, j);

  // Shell, facing in, one quad per piece (the element trees subdivide),
  // inset by half a partition from the grid cell; the furniture keeps its
  // place in the cell.
  const double shell_inset = 0.5 * kPartitionM;
  const ShellDoors doors{i > 0, i + 1 < o.rooms_x, j > 0, j + 1 < o.rooms_z};
  AddRoomShell(prefix, corner + Vec3(shell_inset, 0, shell_inset),
               Vec3(w - kPartitionM, h, d - kPartitionM), doors, o.door_width_m, o.door_height_m, 1,
               m.carpet, m.ceiling, m.paint, b);
  std::vector<Triangle> t;

  for (int k = 0; k < o.workstations_per_room; ++k) {
    const std::string desk = prefix + "Desk" + std::to_string(k);
    const Vec3 c = corner + DeskCentre(o, layout, k);
    t.clear();
    AppendBox(Vec3(c.x() - kDeskHalfX, y0 + kDeskTopY - kDeskTopThick, c.z() - kDeskHalfZ),
              Vec3(c.x() + kDeskHalfX, y0 + kDeskTopY, c.z() + kDeskHalfZ), 1, &t);
    b->AddSurface(desk + "_Top", m.wood, std::move(t));
    t.clear();
    const double leg_r = 0.025, leg_inset = 0.06;
    for (int l = 0; l < 4; ++l) {
      const double lx = c.x() + ((l & 1) ? 1 : -1) * (kDeskHalfX - leg_inset);
      const double lz = c.z() + ((l & 2) ? 1 : -1) * (kDeskHalfZ - leg_inset);
      AppendCylinder(lx, lz, leg_r, y0 + kFloorGapM, y0 + kDeskTopY - kDeskTopThick - kPieceGap, n,
                     &t);
    }
    b->AddSurface(desk + "_Legs", m.wood, std::move(t));

    // The chair 10 cm behind the desk (+z), its back further behind.
    const std::string chair = prefix + "Chair" + std::to_string(k);
    const double seat = 0.5, seat_lo = 0.42, seat_hi = 0.47, back = 0.04;
    const double sx = c.x(), sz = c.z() + kDeskHalfZ + 0.1 + 0.5 * seat;
    t.clear();
    AppendBox(Vec3(sx - 0.5 * seat, y0 + seat_lo, sz - 0.5 * seat),
              Vec3(sx + 0.5 * seat, y0 + seat_hi, sz + 0.5 * seat), kc, &t);
    b->AddSurface(chair + "_Seat", m.fabric, std::move(t));
    t.clear();
    const double bz = sz + 0.5 * seat + kPieceGap;
    AppendBox(Vec3(sx - 0.5 * seat, y0 + seat_lo, bz), Vec3(sx + 0.5 * seat, y0 + 0.95, bz + back),
              kc, &t);
    b->AddSurface(chair + "_Back", m.fabric, std::move(t));
    t.clear();
    for (int l = 0; l < 4; ++l) {
      const double lx = sx + ((l & 1) ? 1 : -1) * (0.5 * seat - 0.04);
      const double lz = sz + ((l & 2) ? 1 : -1) * (0.5 * seat - 0.04);
      AppendCylinder(lx, lz, 0.015, y0 + kFloorGapM, y0 + seat_lo - kPieceGap, n, &t);
    }
    b->AddSurface(chair + "_Legs", m.cabinet, std::move(t));
  }

  // Shelf 5 cm from the low-x wall, clear of its door: sides, four boards
  // between them and a back behind, each 5 mm from the next.
  {
    const double x0 = corner.x() + shell_inset + 0.05, x1 = x0 + 0.35;
    const double z0 = corner.z() + shell_inset + 0.2, z1 = z0 + 1.0;
    const double side = 0.02, top = y0 + 1.8;
    t.clear();
    AppendBox(Vec3(x0, y0 + kFloorGapM, z0), Vec3(x1, top, z0 + side), 1, &t);
    AppendBox(Vec3(x0, y0 + kFloorGapM, z1 - side), Vec3(x1, top, z1), 1, &t);
    const double bz0 = z0 + side + kPieceGap, bz1 = z1 - side - kPieceGap;
    for (int l = 0; l < 4; ++l) {
      const double by = y0 + 0.05 + l * 0.55;
      AppendBox(Vec3(x0 + 0.02, by, bz0), Vec3(x1, by + 0.02, bz1), 1, &t);
    }
    AppendBox(Vec3(x0, y0 + kFloorGapM, bz0), Vec3(x0 + 0.02 - kPieceGap, top, bz1), 1, &t);
    b->AddSurface(prefix + "Shelf", m.wood, std::move(t));
  }

  // A plant in a corner of the high-x side, drawn from the seed.
  {
    const double px = corner.x() + w - 0.5;
    const double pz = corner.z() + (layout.plant_corner == 0 ? 0.5 : d - 0.5);
    t.clear();
    AppendCylinder(px, pz, 0.15, y0 + kFloorGapM, y0 + 0.35, n, &t);
    b->AddSurface(prefix + "Plant_Pot", m.pot, std::move(t));
    t.clear();
    AppendCone(px, pz, 0.25, y0 + 0.35 + kPieceGap, y0 + 1.3, n, &t);
    b->AddSurface(prefix + "Plant_Foliage", m.leaves, std::move(t));
  }

  // Luminaires: 0.6 m squares 2 cm below the ceiling, facing down.
  int p = 0;
  for (int lz = 0; lz < o.luminaires_z; ++lz) {
    for (int lx = 0; lx < o.luminaires_x; ++lx) {
      const double cx = corner.x() + (lx + 0.5) / o.luminaires_x * w;
      const double cz = corner.z() + (lz + 0.5) / o.luminaires_z * d;
      const double half = 0.5 * kPanelSizeM;
      t.clear();
      AppendFacingQuad(Vec3(cx - half, y0 + h - kPanelDropM, cz - half), kPanelSizeM * ex,
                       kPanelSizeM * ez, -ey, 1, &t);
      b->AddSurface(prefix + "Luminaire" + std::to_string(p++), m.panel, std::move(t));
    }
  }
}

}  // namespace

Status ProceduralFloorOptions::Validate() const {
  OptionCheck check("ProceduralFloorOptions");
  auto range = [&](const char* field, double value, double lo, double hi) {
    check.InRange(field, value, lo, hi);
  };
  range("rooms_x", rooms_x, 1, 64);
  range("rooms_z", rooms_z, 1, 64);
  range("room_width_m", room_width_m, 4.0, 20.0);
  range("room_height_m", room_height_m, 2.4, 10.0);
  range("room_depth_m", room_depth_m, 3.5, 20.0);
  range("door_width_m", door_width_m, 0.5, 1.5);
  range("door_height_m", door_height_m, 1.5, room_height_m - 0.2);
  range("chairs_per_room", chairs_per_room, 0, 6);
  range("subdivision", subdivision, 1, 64);
  range("panel_luminance_cd_per_m2", panel_luminance_cd_per_m2, 1e-9, 1e9);
  range("spot_flux_lm", spot_flux_lm, 0.0, 1e9);
  range("spot_exponent", spot_exponent, 0.0, 1e6);
  if (check.ok()) {
    const double rooms = static_cast<double>(rooms_x) * rooms_z;
    const double interior =
        static_cast<double>(rooms_x - 1) * rooms_z + static_cast<double>(rooms_x) * (rooms_z - 1);
    const double boxes = 6 + 2 * chairs_per_room;
    const double quads = rooms * (6 + 6 * boxes + 4) + 8 * interior;  // At most 4 panels.
    const double triangles = 2.0 * subdivision * subdivision * quads;
    check.Require(triangles <= kMaxTriangles, "subdivision", subdivision,
                  "small enough for at most " + FormatNumber(kMaxTriangles) +
                      " triangles (rooms_x × rooms_z = " + FormatNumber(rooms_x) + " × " +
                      FormatNumber(rooms_z) + " gives up to " + FormatNumber(triangles) +
                      " triangles)");
  }
  return check.ToStatus();
}

StatusOr<Scene> MakeFurnishedFloor(const ProceduralFloorOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  SceneBuilder builder;
  const Materials materials =
      AddMaterials(options.grey, options.panel_luminance_cd_per_m2, /*plant=*/false, &builder);
  Random rng(options.seed);
  for (int j = 0; j < options.rooms_z; ++j) {
    for (int i = 0; i < options.rooms_x; ++i) {
      AddRoom(i, j, options, materials, &rng, &builder);
    }
  }
  return std::move(builder).Build("procedural floor " + std::to_string(options.rooms_x) + "x" +
                                  std::to_string(options.rooms_z));
}

Status ProceduralBuildingOptions::Validate() const {
  OptionCheck check("ProceduralBuildingOptions");
  auto range = [&](const char* field, double value, double lo, double hi) {
    check.InRange(field, value, lo, hi);
  };
  range("storeys", storeys, 1, 64);
  range("rooms_x", rooms_x, 1, 64);
  range("rooms_z", rooms_z, 1, 64);
  range("room_width_m", room_width_m, 5.0, 20.0);
  range("room_depth_m", room_depth_m, 4.5, 20.0);
  range("room_height_m", room_height_m, 2.4, 10.0);
  range("slab_m", slab_m, 0.05, 2.0);
  range("door_width_m", door_width_m, 0.5, 1.5);
  range("door_height_m", door_height_m, 1.5, room_height_m - 0.2);
  range("workstations_per_room", workstations_per_room, 1, 4);
  range("segments", segments, 3, 64);
  range("cushion_subdivision", cushion_subdivision, 1, 16);
  range("luminaires_x", luminaires_x, 1, 4);
  range("luminaires_z", luminaires_z, 1, 4);
  range("luminaire_luminance_cd_per_m2", luminaire_luminance_cd_per_m2, 1e-9, 1e9);
  if (check.ok()) {
    const double triangles = static_cast<double>(BuildingTriangles(*this));
    check.Require(triangles <= kMaxTriangles, "storeys", storeys,
                  "small enough for at most " + FormatNumber(kMaxTriangles) + " triangles (" +
                      FormatNumber(triangles) + " asked for)");
  }
  return check.ToStatus();
}

int64_t BuildingRoomTriangles(const ProceduralBuildingOptions& o, int i, int j) {
  const int doors = (i > 0) + (i + 1 < o.rooms_x) + (j > 0) + (j + 1 < o.rooms_z);
  const int reveals = (i + 1 < o.rooms_x) + (j + 1 < o.rooms_z);
  const int64_t shell = 4 + 4 * 2 + 4 * doors + 8 * reveals;
  const int64_t shelf = 7 * 12, plant = 6 * o.segments - 6;
  return shell + o.workstations_per_room * (ChairTriangles(o) + DeskTriangles(o)) + shelf + plant +
         2 * o.luminaires_x * o.luminaires_z;
}

int64_t BuildingTriangles(const ProceduralBuildingOptions& o) {
  int64_t per_storey = 0;
  for (int j = 0; j < o.rooms_z; ++j) {
    for (int i = 0; i < o.rooms_x; ++i) per_storey += BuildingRoomTriangles(o, i, j);
  }
  return per_storey * o.storeys;
}

ProceduralBuildingOptions BuildingForTriangles(int64_t triangles) {
  ProceduralBuildingOptions o;
  o.storeys = o.rooms_x = o.rooms_z = 1;
  // Rooms at the smallest per-room count (all four walls with doors costs
  // more, so this never undershoots by more than the rounding below).
  const int64_t per_room = BuildingRoomTriangles(o, 0, 0);
  const int64_t rooms = std::max<int64_t>(1, (triangles + per_room - 1) / per_room);
  constexpr int64_t kMaxRoomsPerStorey = 48;
  o.storeys = static_cast<int>(
      std::min<int64_t>(64, (rooms + kMaxRoomsPerStorey - 1) / kMaxRoomsPerStorey));
  const int64_t per_storey = (rooms + o.storeys - 1) / o.storeys;
  o.rooms_x = static_cast<int>(std::min<int64_t>(
      per_storey,
      static_cast<int64_t>(std::ceil(std::sqrt(1.5 * static_cast<double>(per_storey))))));
  o.rooms_z = static_cast<int>(std::min<int64_t>(64, (per_storey + o.rooms_x - 1) / o.rooms_x));
  return o;
}

DeskTop BuildingDeskTop(const ProceduralBuildingOptions& o, int s, int i, int j, int w) {
  const Vec3 c = DeskCentre(o, DrawRoomLayout(o.seed, s, i, j), w);
  const double y0 = s * (o.room_height_m + o.slab_m);
  const double x = i * o.room_width_m + c.x(), z = j * o.room_depth_m + c.z();
  return DeskTop{x - kDeskHalfX, z - kDeskHalfZ, x + kDeskHalfX, z + kDeskHalfZ, y0 + kDeskTopY};
}

StatusOr<Scene> MakeFurnishedBuilding(const ProceduralBuildingOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  SceneBuilder builder;
  const Materials materials =
      AddMaterials(options.grey, options.luminaire_luminance_cd_per_m2, /*plant=*/true, &builder);
  for (int s = 0; s < options.storeys; ++s) {
    for (int j = 0; j < options.rooms_z; ++j) {
      for (int i = 0; i < options.rooms_x; ++i)
        AddBuildingRoom(s, i, j, options, materials, &builder);
    }
  }
  return std::move(builder).Build("procedural building " + std::to_string(options.storeys) + "x" +
                                  std::to_string(options.rooms_x) + "x" +
                                  std::to_string(options.rooms_z));
}

}  // namespace radiopt
