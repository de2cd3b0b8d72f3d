// Procedural test scenes of any size (scene/): a furnished office floor for
// benchmarks and scaling studies, built with SceneBuilder instead of read
// from a file, so its polygon count is a parameter.
//
// The floor is a grid of rooms_x × rooms_z rooms, room (i, j) in the cell
//   x ∈ [i W, (i+1) W],  y ∈ [0, H],  z ∈ [j D, (j+1) D]      (metres, +Y up)
// Each room has its own floor, ceiling and four walls, all facing into the
// room, on the cell inset by t/2 = 5 cm on all four sides (t = 0.10 m, the
// walls' thickness): x ∈ [i W + t/2, (i+1) W − t/2], likewise z. So a
// partition between two rooms is two one-sided walls t apart (one per
// room, backs to the cavity between them), each with a door opening of
// door_width_m × door_height_m at its middle, so light passes from room to
// room; the opening's reveal ("DoorX1" or "DoorZ1" of the room at its low
// side: two jambs, the lintel's soffit and the sill, t deep, facing into
// the opening) closes the cavity. Walls on the outside of the floor have
// no door. Every room is thus closed but for its doors into its
// neighbours, and no light reaches the back of a wall. Each room holds
//   * a table: a top slab and four legs (five closed boxes),
//   * `chairs_per_room` chairs: a seat and a backrest box each,
//   * a cabinet in one corner (a closed box),
// all facing outward and 1 cm above the floor (no coplanar contact), plus
// 2–4 emissive ceiling panels (0.6 m squares 2 cm below the ceiling, facing
// down) and one spot light near the ceiling aimed at the table. Where the
// table, the cabinet's corner and the panel count fall is drawn from `seed`:
// the same options give the same scene, bit for bit.
//
// `subdivision` = k splits every quad (room shell pieces, reveals, box
// faces, panels) into k × k quads, i.e. 2 k² triangles, so the input
// polygon count — and with it the number of element-tree roots and leaves —
// is controllable:
//   triangles = 2 k² × quads,
//   quads     = rooms × (6 + 6 × boxes_per_room) + 8 × interior_walls + panels
// with boxes_per_room = 6 + 2 × chairs_per_room and
// interior_walls = (rooms_x − 1) rooms_z + rooms_x (rooms_z − 1) (each side
// of an interior wall is three quads around its door instead of one, and
// the door's reveal four).
//
// Surface names are unique and say where a surface is: "Room<i>_<j>_" +
// "Floor", "Ceiling", "WallX0" (the wall at low x, facing +x), "WallX1",
// "WallZ0", "WallZ1", "DoorX1" (the reveal of WallX1's door), "DoorZ1",
// "TableTop", "TableLeg<k>", "Chair<c>_Seat", "Chair<c>_Back", "Cabinet",
// "Panel<p>"; lights are "Room<i>_<j>_Spot".
//
// Units: metres, reflectance in [0, 1], panel luminance in cd/m² (exitance
// E = π L lm/m²), spot flux in lumens.
//
// Example (10 000 input triangles; bench/README.md measured about 20 k
// leaves and 18 M links at the default BF threshold on its 9 456-triangle
// predecessor, before the walls had a thickness):
//   ProceduralFloorOptions options;
//   options.rooms_x = 4;
//   options.rooms_z = 3;
//   options.subdivision = 2;
//   StatusOr<Scene> scene = MakeFurnishedFloor(options);
//
// Thread safety: MakeFurnishedFloor has no shared state.
#ifndef RADIOPT_SCENE_PROCEDURAL_SCENE_H_
#define RADIOPT_SCENE_PROCEDURAL_SCENE_H_

#include <cstdint>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

struct ProceduralFloorOptions {
  // Rooms along x and z, each in 1..64.
  int rooms_x = 4;
  int rooms_z = 3;
  // Room size W × H × D in metres: width (x) in [3, 20], height (y) in
  // [2.4, 10], depth (z) in [3, 20]; the furniture layout needs at least 3 m.
  double room_width_m = 5.0;
  double room_height_m = 3.0;
  double room_depth_m = 4.0;
  // Door opening in every interior wall, centred along it: width in
  // [0.5, 2] m, height in [1.5, room_height_m − 0.2] m.
  double door_width_m = 1.0;
  double door_height_m = 2.1;
  // Chairs around each table, 0..6 (two per long side first, then the ends).
  int chairs_per_room = 4;
  // Each quad is split into subdivision × subdivision quads, 1..64.
  int subdivision = 1;
  // Luminance of the ceiling panels in cd/m², > 0 (2652.58 cd/m² makes a
  // 0.6 m panel emit 3000 lm, as in the conference room).
  double panel_luminance_cd_per_m2 = 2652.58;
  // Flux of each room's spot light, >= 0 lm, and its cos^n exponent, >= 0.
  double spot_flux_lm = 800.0;
  double spot_exponent = 15.0;
  // All materials grey (one colour channel, a third of the solve work)
  // instead of the coloured carpet, paint, wood and fabric.
  bool grey = false;
  // Seed of the layout (table offset, cabinet corner, panel count and slots).
  uint64_t seed = 1;

  // InvalidArgument naming the field, its value and the rule.
  Status Validate() const;
};

// Builds the furnished floor described above; the result passes
// ValidateScene. Errors: InvalidArgument from options.Validate().
StatusOr<Scene> MakeFurnishedFloor(const ProceduralFloorOptions& options);

// A furnished office building for scaling studies: `storeys` storeys of
// rooms_x × rooms_z rooms, storey s lifted by s (room_height_m + slab_m),
// each room with the closed shell of the floor above (floor, ceiling, four
// walls facing in, inset 5 cm from its grid cell: 0.10 m partitions with a
// cavity between the two rooms' walls; a door opening in every interior
// wall with its reveal, none outside, none between storeys: the slab_m gap
// between a ceiling and the floor above is closed off from every room) and
// furniture at realistic triangle counts instead of boxes. With n =
// `segments` and k = `cushion_subdivision`, the pieces are (triangles in
// brackets)
//   cylinder(n)  n side quads + two n-gon fan caps        [4n − 4]
//   cone(n)      n side triangles + an n-gon fan base     [2n − 2]
//   box(k)       six faces of k × k quads                 [12 k²]
//   chair        seat box(k), back box(k), 4 cylinder legs [24 k² + 16 n − 16]
//   desk         top box(1), 4 cylinder legs               [16 n − 4]
//   shelf        2 sides, 4 boards and a back, box(1) each  [84]
//   plant        pot cylinder(n) + foliage cone(n)          [6 n − 6]
//   luminaire    a 0.6 m emissive square, facing down       [2]
//   shell        floor 2, ceiling 2, each wall 2 (6 with a door), and the
//                reveal of each door at its high x or z side 8 (two jambs,
//                soffit and sill through the partition, facing into the
//                opening)
// so a room holds
//   shell + workstations_per_room × (chair + desk) + shelf + plant
//   + 2 × luminaires_x × luminaires_z
// triangles (BuildingRoomTriangles); the defaults give 1 330–1 362 per room
// (a chair of 392). Every piece is at least 5 mm from every other and 1 cm
// above the floor (no coplanar contact); all face outward. The furniture
// keeps its place in the grid cell (the desks below), the shelf 5 cm from
// the wall.
//
// Surface names: "S<s>_R<i>_<j>_" + "Floor", "Ceiling", "WallX0", "WallX1",
// "WallZ0", "WallZ1", "DoorX1" and "DoorZ1" (the reveals of the doors in
// WallX1 and WallZ1), "Desk<w>_Top", "Desk<w>_Legs", "Chair<w>_Seat",
// "Chair<w>_Back", "Chair<w>_Legs", "Shelf", "Plant_Pot", "Plant_Foliage",
// "Luminaire<p>". Desk w of room (i, j) on storey s has its top at y =
// s (room_height_m + slab_m) + 0.74 m over [x0, x0 + 1.4] × [z0, z0 + 0.7]
// (BuildingDeskTop). No punctual lights: the luminaires are the emitters.
// The seed jitters the desks (±0.1 m along x) and picks the plant's corner.
//
//   ProceduralBuildingOptions options = BuildingForTriangles(100000);
//   StatusOr<Scene> scene = MakeFurnishedBuilding(options);   // >= 100 000 triangles
struct ProceduralBuildingOptions {
  int storeys = 1;  // 1..64.
  int rooms_x = 2;  // Per storey, each 1..64.
  int rooms_z = 2;
  // Room size in metres: width (x) in [5, 20], depth (z) in [4.5, 20],
  // height in [2.4, 10]; the gap between a ceiling and the floor above,
  // slab_m, in [0.05, 2].
  double room_width_m = 6.0;
  double room_depth_m = 5.0;
  double room_height_m = 3.0;
  double slab_m = 0.3;
  // Door opening centred in every interior wall: width in [0.5, 1.5] m,
  // height in [1.5, room_height_m − 0.2] m.
  double door_width_m = 1.0;
  double door_height_m = 2.1;
  // Desks with a chair each, 1..4 per room, in two rows of two.
  int workstations_per_room = 2;
  // Segments of every cylinder and cone, 3..64.
  int segments = 12;
  // Each face of a chair's seat and back is split into k × k quads, 1..16.
  int cushion_subdivision = 3;
  // Ceiling luminaires per room on a luminaires_x × luminaires_z grid, each 1..4.
  int luminaires_x = 2;
  int luminaires_z = 2;
  // Luminance of each luminaire in cd/m², > 0 (1000 cd/m²: 1 131 lm each).
  double luminaire_luminance_cd_per_m2 = 1000.0;
  bool grey = false;  // One colour channel, as ProceduralFloorOptions::grey.
  uint64_t seed = 1;

  // InvalidArgument naming the field, its value and the rule (also when
  // the building would exceed 2e7 triangles).
  Status Validate() const;
};

// Triangles of room (i, j) (any storey) by the formula above, and of the
// whole building.
int64_t BuildingRoomTriangles(const ProceduralBuildingOptions& options, int i, int j);
int64_t BuildingTriangles(const ProceduralBuildingOptions& options);

// The smallest building (defaults otherwise) with at least `triangles`
// input triangles (>= 1; one room is the least): rooms on as few storeys of
// at most 48 rooms as possible, each storey about 1.5 : 1 (x : z).
ProceduralBuildingOptions BuildingForTriangles(int64_t triangles);

// Desk w's top of room (i, j) on storey s as [x0, z0, x1, z1] in metres and
// its height y; the same layout MakeFurnishedBuilding builds.
struct DeskTop {
  double x0 = 0, z0 = 0, x1 = 0, z1 = 0, y = 0;
};
DeskTop BuildingDeskTop(const ProceduralBuildingOptions& options, int s, int i, int j, int w);

// Builds the building described above; the result passes ValidateScene.
// Errors: InvalidArgument from options.Validate().
StatusOr<Scene> MakeFurnishedBuilding(const ProceduralBuildingOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_SCENE_PROCEDURAL_SCENE_H_
