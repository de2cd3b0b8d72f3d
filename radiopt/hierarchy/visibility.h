// Visibility between elements as a fraction of unoccluded ray samples
// (hierarchy/). A renderer that links radiopt may supply its own ray caster
// by implementing RayCaster; radiopt's own is built on Embree 3.
//
// Every input triangle of the scene has an id (its index in the flattened
// list of all surfaces' triangles, in Scene order). A ray between two
// elements ignores hits on the input triangles the two elements lie on, and
// starts and ends slightly off their planes, so an element never occludes
// itself and rays that graze a shared edge are not blocked by the very
// surfaces they join.
//
// Thread safety: a RayCaster's const methods may be called from many
// threads at once.
#ifndef RADIOPT_HIERARCHY_VISIBILITY_H_
#define RADIOPT_HIERARCHY_VISIBILITY_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

// A query segment from `from` to `to`; hits on input triangles
// `ignore_a` and `ignore_b` (or -1 for none) do not count.
struct Segment {
  Vec3 from;
  Vec3 to;
  int ignore_a = -1;
  int ignore_b = -1;
};

class RayCaster {
 public:
  virtual ~RayCaster() = default;
  // For each segment, writes true to occluded[k] if any scene triangle other
  // than the ignored ones crosses the open segment (both end points
  // excluded, with a relative tolerance of about 1e-6 of its length).
  virtual void Occluded(const std::vector<Segment>& segments, std::vector<bool>* occluded) const = 0;
  // Number of segment tests performed so far (a counter for reports).
  virtual int64_t segments_tested() const = 0;
};

// Builds an Embree BVH over `triangles` (ids are their indices). Returns
// Unavailable when the Embree device cannot be created.
StatusOr<std::unique_ptr<RayCaster>> MakeEmbreeRayCaster(const std::vector<Triangle>& triangles);

// The scene's triangles flattened in Scene order: the ids RayCaster uses.
std::vector<Triangle> FlattenTriangles(const Scene& scene);

struct VisibilityOptions {
  // Ray samples per element pair, >= 1. Points are stratified on both
  // triangles; 16 resolves penumbrae to about 6 %.
  int samples = 16;
  // Seed of the sample pattern, so results repeat exactly.
  uint64_t seed = 1;
};

// Fraction in [0, 1] of the sample segments between `a` (on input triangle
// `id_a`) and `b` (on `id_b`) that are unoccluded.
double VisibilityFraction(const RayCaster& caster, const Triangle& a, int id_a, const Triangle& b,
                          int id_b, const VisibilityOptions& options);

// Fraction of sample segments from a point (a light, id -1) to `b` that are
// unoccluded.
double PointVisibilityFraction(const RayCaster& caster, const Vec3& point, const Triangle& b,
                               int id_b, const VisibilityOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_VISIBILITY_H_
