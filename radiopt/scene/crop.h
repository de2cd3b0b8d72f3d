// Cropping a building to one room by an axis-aligned box (scene/), so that a
// batch can optimise a large model room by room.
//
// What is kept:
// * Triangles are CLIPPED at the box faces (Sutherland-Hodgman against the
//   six planes, the convex piece fanned back into triangles with the
//   original orientation): a floor slab or a wall that runs through several
//   rooms becomes the part that bounds this one. Pieces of area <= 1e-12 m²
//   (a triangle touching the box along an edge) are dropped. A point on a box
//   face (within 1e-9 m) counts as inside, so a floor at the box's min y stays.
// * Surfaces with nothing left are dropped; the others keep their names,
//   materials and glTF indices, so goals and the glTF writer still find them.
// * Lights whose position is inside the box (faces included); the others are
//   dropped, whatever they would shine into the room.
// * Cameras inside the box.
// * Every material (unused ones cost nothing).
// Light that crosses the box (through a door, from a lamp next door) is
// ignored: the cropped room is lit by what is inside it only.
//
// Example:
//   StatusOr<Scene> room = CropScene(building, {Vec3(0, 0, 0), Vec3(4, 3, 5)});
//
// Thread safety: a pure function of its arguments.
#ifndef RADIOPT_SCENE_CROP_H_
#define RADIOPT_SCENE_CROP_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

struct AxisAlignedBox {
  Vec3 min_m = Vec3::Zero();
  Vec3 max_m = Vec3::Zero();
};

// What a crop kept and dropped, for the task's report.
struct CropSummary {
  int surfaces_kept = 0;
  int surfaces_dropped = 0;
  int triangles_kept_whole = 0;
  int triangles_clipped = 0;  // Cut at a box face (kept in part).
  int triangles_dropped = 0;  // Wholly outside.
  int lights_kept = 0;
  int lights_dropped = 0;
};

// "box (x0, y0, z0) .. (x1, y1, z1) m".
std::string ToString(const AxisAlignedBox& box);

// The part of `scene` inside `box`, as above. InvalidArgument when the box
// is not finite or not min < max on every axis, when nothing is left inside
// it, or when the result fails ValidateScene; messages start with `context`.
StatusOr<Scene> CropScene(const Scene& scene, const AxisAlignedBox& box, const std::string& context,
                          CropSummary* summary = nullptr);

}  // namespace radiopt

#endif  // RADIOPT_SCENE_CROP_H_
