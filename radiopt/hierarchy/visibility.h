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
// Estimate (Hanrahan, Salzman & Aupperle 1991, "fractional visibility"):
//   V(a, b) = (1/N) Σ_k [segment x_k -> y_k is unoccluded],
// x_k on a and y_k on b stratified, equal-area samples (correlated
// multi-jittered, Kensler 2013, folded into each triangle by the square-root
// map), with x_k and y_k drawn from independent patterns so that the strata
// of the two ends are decorrelated. The pattern is a pure function of
// options.seed, the ids and the vertex coordinates of the two triangles:
// results repeat exactly and do not depend on threads or call order, and
// V(a, b) == V(b, a) bit for bit.
//
// Example:
//   std::vector<Triangle> triangles = FlattenTriangles(scene);
//   StatusOr<std::unique_ptr<RayCaster>> caster = MakeEmbreeRayCaster(triangles);
//   if (!caster.ok()) return caster.status();
//   double v = VisibilityFraction(**caster, triangles[3], 3, triangles[8], 8, {});
//
// Units: positions in metres; fractions are dimensionless in [0, 1].
//
// Thread safety: a RayCaster's const methods may be called from many
// threads at once; VisibilityFraction and PointVisibilityFraction may too
// (they keep per-thread scratch buffers and no other state).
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
  // `occluded` is resized to segments.size(). A segment of zero or
  // non-finite length is unoccluded. Back faces occlude too.
  virtual void Occluded(const std::vector<Segment>& segments,
                        std::vector<bool>* occluded) const = 0;
  // Number of segment tests performed so far (a counter for reports).
  virtual int64_t segments_tested() const = 0;
  // For each segment, writes to hit_triangle[k] the id of the nearest
  // triangle other than the ignored ones that crosses the open segment (end
  // points excluded as above), or -1 when none does. Returns false when the
  // caster cannot find nearest hits (then the energy check that uses it is
  // skipped); the default implementation does that.
  virtual bool FirstHits(const std::vector<Segment>& segments,
                         std::vector<int>* hit_triangle) const {
    (void)segments;
    hit_triangle->clear();
    return false;
  }
};

// Builds an Embree BVH over `triangles` (ids are their indices; coordinates
// are rounded to single precision) in robust (watertight) mode, so a segment
// through an edge shared by two occluding triangles is blocked. Occluded()
// casts each call's segments as one ray stream. Returns Unavailable with
// Embree's message when the device, scene or BVH cannot be created, or when
// the Embree build lacks filter functions or culls back faces.
//
// `twins` (TwinTriangles(scene), or empty) names each triangle's other side
// when surfaces are double-sided. Occluded() also blocks a segment whose end
// lies where two surfaces touch face to face (a desk leg standing on the
// floor: the floor beneath the leg and the leg's inside must not exchange
// light), found once at build time; coplanar surfaces facing the same way
// (a rug on the floor) and a triangle's own twin do not count as touching.
StatusOr<std::unique_ptr<RayCaster>> MakeEmbreeRayCaster(const std::vector<Triangle>& triangles,
                                                         const std::vector<int>& twins = {});

// The scene's triangles flattened in Scene order: the ids RayCaster uses.
std::vector<Triangle> FlattenTriangles(const Scene& scene);

struct VisibilityOptions {
  // Ray samples per element pair, >= 1 (values below 1 are treated as 1).
  // Points are stratified on both triangles; 16 resolves penumbrae to about
  // 6 %. With one sample the segment joins the centroids.
  int samples = 16;
  // Seed of the sample pattern, so results repeat exactly.
  uint64_t seed = 1;
};

// Fraction in [0, 1] of the sample segments between `a` (on input triangle
// `id_a`) and `b` (on `id_b`) that are unoccluded, among the samples whose
// ends lie in front of each other's plane (a segment to a point behind
// either end would leave through the opaque sheet it starts on, which no
// light does: counting it let light into closed double-sided boxes); 0 when
// no sample does. A multiple of 1/max(1, options.samples) for pairs wholly
// in front of each other. `a` and `b` are elements, i.e. the input
// triangles themselves or sub-triangles of them. Each end point is moved off
// its triangle's plane, toward the other end, by 1e-6 of the larger of the
// segment's length and its largest coordinate (about 16 single-precision
// steps), so that coplanar neighbours of an element do not block it. The
// sample pattern splits each triangle along the median from p0: when
// samples is the square of an even number (4, 16, 36, ...) exactly half of
// the samples lie on either side of it.
double VisibilityFraction(const RayCaster& caster, const Triangle& a, int id_a, const Triangle& b,
                          int id_b, const VisibilityOptions& options);

// Fraction of sample segments from a point (a light, id -1) to `b` that are
// unoccluded; samples on `b` as above, the point end is not moved.
double PointVisibilityFraction(const RayCaster& caster, const Vec3& point, const Triangle& b,
                               int id_b, const VisibilityOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_VISIBILITY_H_
