// Procedural test scenes of any size (scene/): a furnished office floor for
// benchmarks and scaling studies, built with SceneBuilder instead of read
// from a file, so its polygon count is a parameter.
//
// The floor is a grid of rooms_x × rooms_z rooms, room (i, j) occupying
//   x ∈ [i W, (i+1) W],  y ∈ [0, H],  z ∈ [j D, (j+1) D]      (metres, +Y up)
// Each room has its own floor, ceiling and four walls, all facing into the
// room. A wall between two rooms is two one-sided quads back to back in the
// same plane (one per room), each with a door opening of
// door_width_m × door_height_m at its middle, so light passes from room to
// room; walls on the outside of the floor have no door. Each room holds
//   * a table: a top slab and four legs (five closed boxes),
//   * `chairs_per_room` chairs: a seat and a backrest box each,
//   * a cabinet in one corner (a closed box),
// all facing outward and 1 cm above the floor (no coplanar contact), plus
// 2–4 emissive ceiling panels (0.6 m squares 2 cm below the ceiling, facing
// down) and one spot light near the ceiling aimed at the table. Where the
// table, the cabinet's corner and the panel count fall is drawn from `seed`:
// the same options give the same scene, bit for bit.
//
// `subdivision` = k splits every quad (room shell pieces, box faces, panels)
// into k × k quads, i.e. 2 k² triangles, so the input polygon count — and
// with it the number of element-tree roots and leaves — is controllable:
//   triangles = 2 k² × quads,
//   quads     = rooms × (6 + 6 × boxes_per_room) + 4 × interior_walls + panels
// with boxes_per_room = 6 + 2 × chairs_per_room and
// interior_walls = (rooms_x − 1) rooms_z + rooms_x (rooms_z − 1) (each side
// of an interior wall is three quads around its door instead of one).
//
// Surface names are unique and say where a surface is: "Room<i>_<j>_" +
// "Floor", "Ceiling", "WallX0" (the wall at low x, facing +x), "WallX1",
// "WallZ0", "WallZ1", "TableTop", "TableLeg<k>", "Chair<c>_Seat",
// "Chair<c>_Back", "Cabinet", "Panel<p>"; lights are "Room<i>_<j>_Spot".
//
// Units: metres, reflectance in [0, 1], panel luminance in cd/m² (exitance
// E = π L lm/m²), spot flux in lumens.
//
// Example (9 456 input triangles; at the default BF threshold about 20 k
// leaves and 18 M links, bench/README.md):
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

}  // namespace radiopt

#endif  // RADIOPT_SCENE_PROCEDURAL_SCENE_H_
