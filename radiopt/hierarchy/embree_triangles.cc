#include "radiopt/hierarchy/embree_triangles.h"

namespace radiopt {

bool SetEmbreeTriangleBuffers(RTCGeometry geometry, const std::vector<Triangle>& triangles) {
  const size_t n = triangles.size();
  // Embree reads vertex buffers with 16-byte loads, so the buffer it
  // allocates is padded for us.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
  auto* indices = static_cast<unsigned int*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned int), n));
  if (vertices == nullptr || indices == nullptr) return false;
  for (size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = triangles[t].vertex(k);
      float* v = vertices + 3 * (3 * t + k);
      v[0] = static_cast<float>(p.x());
      v[1] = static_cast<float>(p.y());
      v[2] = static_cast<float>(p.z());
      indices[3 * t + k] = static_cast<unsigned int>(3 * t + k);
    }
  }
  return true;
}

}  // namespace radiopt
