#include "radiopt/scene/procedural_scene.h"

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

// A wall of `length` × `height` from `origin` along unit `along` and up +y,
// facing `facing`; with a door, the opening [(length − w)/2, (length + w)/2]
// × [0, door height] is left out as three quads (two jambs and a lintel).
std::vector<Triangle> WallTriangles(const Vec3& origin, const Vec3& along, double length,
                                    double height, const Vec3& facing, bool door,
                                    const ProceduralFloorOptions& o) {
  const Vec3 up(0, 1, 0);
  std::vector<Triangle> triangles;
  if (!door) {
    AppendFacingQuad(origin, length * along, height * up, facing, o.subdivision, &triangles);
    return triangles;
  }
  const double s0 = 0.5 * (length - o.door_width_m), s1 = 0.5 * (length + o.door_width_m);
  AppendFacingQuad(origin, s0 * along, height * up, facing, o.subdivision, &triangles);
  AppendFacingQuad(origin + s1 * along, (length - s1) * along, height * up, facing, o.subdivision,
                   &triangles);
  AppendFacingQuad(origin + s0 * along + o.door_height_m * up, (s1 - s0) * along,
                   (height - o.door_height_m) * up, facing, o.subdivision, &triangles);
  return triangles;
}

struct Materials {
  int carpet, paint, ceiling, wood, fabric, cabinet, panel;
};

Materials AddMaterials(const ProceduralFloorOptions& o, SceneBuilder* b) {
  // The grey variant keeps each material's luminance, so the light levels
  // stay comparable while the solve needs one channel.
  auto colour = [&](double r, double g, double bl) {
    const Rgb rgb(r, g, bl);
    return o.grey ? Rgb(Rgb::Constant(Luminance(rgb))) : rgb;
  };
  Materials m;
  m.carpet = b->AddMaterial("Carpet", colour(0.30, 0.25, 0.20));
  m.paint = b->AddMaterial("WallPaint", colour(0.70, 0.66, 0.58));
  m.ceiling = b->AddMaterial("CeilingTile", colour(0.80, 0.80, 0.80));
  m.wood = b->AddMaterial("Wood", colour(0.50, 0.38, 0.26));
  m.fabric = b->AddMaterial("Fabric", colour(0.15, 0.22, 0.40));
  m.cabinet = b->AddMaterial("CabinetGrey", colour(0.55, 0.55, 0.52));
  m.panel = b->AddMaterial("PanelDiffuser", colour(0.75, 0.75, 0.75),
                           Rgb::Constant(o.panel_luminance_cd_per_m2));
  return m;
}

void AddRoom(int i, int j, const ProceduralFloorOptions& o, const Materials& m, Random* rng,
             SceneBuilder* b) {
  const double w = o.room_width_m, h = o.room_height_m, d = o.room_depth_m;
  const int k = o.subdivision;
  const Vec3 corner(i * w, 0, j * d);
  const std::string prefix = "Room" + std::to_string(i) + "_" + std::to_string(j) + "_";
  const Vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);

  // Shell, facing in.
  std::vector<Triangle> t;
  AppendFacingQuad(corner, w * ex, d * ez, ey, k, &t);
  b->AddSurface(prefix + "Floor", m.carpet, std::move(t));
  t.clear();
  AppendFacingQuad(corner + h * ey, w * ex, d * ez, -ey, k, &t);
  b->AddSurface(prefix + "Ceiling", m.ceiling, std::move(t));
  b->AddSurface(prefix + "WallX0", m.paint, WallTriangles(corner, ez, d, h, ex, /*door=*/i > 0, o));
  b->AddSurface(prefix + "WallX1", m.paint,
                WallTriangles(corner + w * ex, ez, d, h, -ex, /*door=*/i + 1 < o.rooms_x, o));
  b->AddSurface(prefix + "WallZ0", m.paint, WallTriangles(corner, ex, w, h, ez, /*door=*/j > 0, o));
  b->AddSurface(prefix + "WallZ1", m.paint,
                WallTriangles(corner + d * ez, ex, w, h, -ez, /*door=*/j + 1 < o.rooms_z, o));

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

  // Cabinet: 1.0 × 0.45 × 1.8 m, 5 cm off a z wall and 20 cm from an x
  // wall, in a corner drawn from the seed (doors are centred, corners free).
  const int cabinet_corner = rng->Below(4);
  const bool high_x = cabinet_corner & 1, high_z = cabinet_corner & 2;
  const double x0 = high_x ? corner.x() + w - 1.2 : corner.x() + 0.2;
  const double z0 = high_z ? corner.z() + d - 0.5 : corner.z() + 0.05;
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
    const double quads = rooms * (6 + 6 * boxes + 4) + 4 * interior;  // At most 4 panels.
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
  const Materials materials = AddMaterials(options, &builder);
  Random rng(options.seed);
  for (int j = 0; j < options.rooms_z; ++j) {
    for (int i = 0; i < options.rooms_x; ++i) {
      AddRoom(i, j, options, materials, &rng, &builder);
    }
  }
  return std::move(builder).Build("procedural floor " + std::to_string(options.rooms_x) + "x" +
                                  std::to_string(options.rooms_z));
}

}  // namespace radiopt
