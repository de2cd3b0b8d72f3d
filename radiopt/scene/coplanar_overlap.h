// Surfaces that lie in the plane of another and overlap it (scene/): a
// poster on a wall, a rug on a floor, a board modelled inside the wall it
// hangs on. Both faces then claim the same piece of the plane; a renderer
// shows one of them, but an energy solver that lights both counts the light
// reflected there twice. Found here so that later stages can hide the
// covered part or move the cover off the plane, and so that the user is told.
//
// Two triangles overlap when their front faces point the same way (normals
// within `max_angle_rad`), each lies within `plane_tolerance_m` of the
// other's plane, and the intersection of their outlines, projected into the
// plane, has positive area. Per pair of surfaces the overlap area is summed;
// the smaller surface is the cover (it is what a designer put on top).
// Opposite-facing coincident triangles (the two sides of a double-sided
// sheet) are not overlaps.
//
// Example: a 1 × 2 m poster 0 mm in front of a wall gives one overlap,
//   {cover: poster, covered: wall, area_m2: 2}.
//
// Cost: triangles are bucketed by their plane's offset, pairs in a bucket
// are compared and clipped (Sutherland–Hodgman). Thread safety: a pure function.
#ifndef RADIOPT_SCENE_COPLANAR_OVERLAP_H_
#define RADIOPT_SCENE_COPLANAR_OVERLAP_H_

#include <string>
#include <vector>

#include "radiopt/scene/scene.h"

namespace radiopt {

struct CoplanarOverlapOptions {
  // Largest distance between the planes, m (> 0). 0.1 mm catches decals
  // exported in the plane (float rounding); a board lifted 1 mm off a wall
  // (the truth suite's SPLASH-2 variant) is a surface of its own.
  double plane_tolerance_m = 1e-4;
  // Largest angle between the normals, radians.
  double max_angle_rad = 1e-3;
  // Overlaps smaller than this are ignored, m²: their double count is
  // negligible, and the contact faces of furniture are of this size (a desk
  // leg's 19 cm² cap on the floor, which a double-sided export turns into a
  // same-facing pair).
  double min_area_m2 = 1e-2;
};

struct CoplanarOverlap {
  int cover = -1;    // Index into Scene::surfaces: the smaller surface.
  int covered = -1;  // The surface in whose plane it lies.
  double area_m2 = 0.0;
  Vec3 normal = Vec3::Zero();  // Front normal of the shared plane.
};

// Every pair of surfaces with an overlap, largest area first.
std::vector<CoplanarOverlap> FindCoplanarOverlaps(const Scene& scene,
                                                  const CoplanarOverlapOptions& options = {});

// The overlap area of two triangles (0 unless they are coplanar and facing
// the same way within the tolerances).
double CoplanarOverlapAreaM2(const Triangle& a, const Triangle& b,
                             const CoplanarOverlapOptions& options = {});

// Removes from each covered surface the part its cover lies on, so that
// that part neither receives nor reflects (the cover does both): every
// covered triangle is cut into convex pieces outside the cover's
// triangles, each fanned into triangles again (same plane, same facing).
// Not clipped, and said so in the returned note: a covered surface that is
// double-sided (its back side's triangles mirror the front's one for one)
// or that the covers would hide completely. Returns one line per overlap
// (Describe, then what was done), in the order FindCoplanarOverlaps gives.
std::vector<std::string> ClipCoplanarOverlaps(Scene* scene,
                                              const CoplanarOverlapOptions& options = {});

// A one-line description for warnings: "'Poster' lies in the plane of 'Wall'
// and covers 2 m² of it".
std::string Describe(const Scene& scene, const CoplanarOverlap& overlap);

}  // namespace radiopt

#endif  // RADIOPT_SCENE_COPLANAR_OVERLAP_H_
