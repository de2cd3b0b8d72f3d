// The one way radiopt hands triangles to Embree 3 (hierarchy/): a triangle
// geometry whose primitive id is the index into `triangles`, each triangle
// with its own three float vertices (no sharing, so a primitive id maps back
// to exactly one input triangle). Used by the engine's ray caster and by the
// reference tracer (reference/), which share this plumbing but no transport.
//
// Thread safety: fills one geometry; call before rtcCommitGeometry.
#ifndef RADIOPT_HIERARCHY_EMBREE_TRIANGLES_H_
#define RADIOPT_HIERARCHY_EMBREE_TRIANGLES_H_

#include <embree3/rtcore.h>

#include <vector>

#include "radiopt/scene/scene.h"

namespace radiopt {

// Allocates the vertex and index buffers of `geometry` (an
// RTC_GEOMETRY_TYPE_TRIANGLE) and fills them. Returns false if Embree could
// not allocate them (its device error says why).
[[nodiscard]] bool SetEmbreeTriangleBuffers(RTCGeometry geometry,
                                            const std::vector<Triangle>& triangles);

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_EMBREE_TRIANGLES_H_
