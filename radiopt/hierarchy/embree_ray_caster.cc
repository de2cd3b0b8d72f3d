// radiopt's RayCaster on Embree 3: one device, one scene, one triangle-mesh
// geometry whose primitive ids are the input triangle ids.
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/hierarchy/embree_triangles.h"
#include "radiopt/hierarchy/visibility.h"

namespace radiopt {
namespace {

// The end points of a segment are excluded with this relative tolerance
// (visibility.h), so that a segment that starts or ends on a surface is not
// blocked by that surface or its neighbours in the same plane.
constexpr double kRelativeEndTolerance = 1e-6;

// Rays go to Embree in chunks of this many: large enough to let the stream
// API repack them into SIMD packets, small enough to stay in cache.
constexpr size_t kChunkRays = 1024;

const char* RtcErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error code";
}

// Collects the messages Embree reports through its error callback. Embree
// may call it from any thread, hence the mutex.
class ErrorLog {
 public:
  static void Callback(void* user_ptr, RTCError code, const char* message) {
    auto* log = static_cast<ErrorLog*>(user_ptr);
    std::lock_guard<std::mutex> lock(log->mutex_);
    if (!log->text_.empty()) log->text_ += "; ";
    log->text_ += RtcErrorName(code);
    if (message != nullptr && *message != '\0') {
      log->text_ += ": ";
      log->text_ += message;
    }
  }
  std::string Text() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return text_;
  }

 private:
  mutable std::mutex mutex_;
  std::string text_;
};

struct DeviceDeleter {
  void operator()(RTCDevice device) const { rtcReleaseDevice(device); }
};
struct SceneDeleter {
  void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneDeleter>;

// Embree 3 hands the context of an rtcOccluded* call to the geometry's
// filter; extending it is the documented way to pass per-call data. The
// base must come first so that the filter can cast back.
struct OcclusionContext {
  RTCIntersectContext base;
  // Indexed by RTCRay::id, which Embree preserves when it repacks a stream.
  const Segment* segments = nullptr;
};
static_assert(offsetof(OcclusionContext, base) == 0, "the filter casts the context back");

// Rejects hits on a segment's own triangles so that Embree keeps looking for
// another occluder. Embree may call this with packets of any width N.
void IgnoreOwnTriangles(const RTCFilterFunctionNArguments* args) {
  const auto* context = reinterpret_cast<const OcclusionContext*>(args->context);
  for (unsigned int i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const Segment& segment = context->segments[RTCRayN_id(args->ray, args->N, i)];
    const int prim = static_cast<int>(RTCHitN_primID(args->hit, args->N, i));
    if (prim == segment.ignore_a || prim == segment.ignore_b) args->valid[i] = 0;
  }
}

class EmbreeRayCaster final : public RayCaster {
 public:
  // Creates the device and commits the BVH; on error the caster is unusable.
  Status Build(const std::vector<Triangle>& triangles, const std::vector<int>& twins) {
    device_.reset(rtcNewDevice(nullptr));
    if (device_ == nullptr) {
      return UnavailableError(std::string("Embree: rtcNewDevice failed: ") +
                              RtcErrorName(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(device_.get(), &ErrorLog::Callback, &errors_);
    if (rtcGetDeviceProperty(device_.get(), RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED) == 0) {
      return UnavailableError(
          "Embree: this Embree build has no filter-function support "
          "(EMBREE_FILTER_FUNCTION=OFF), which radiopt needs to ignore an element's own triangles");
    }
    if (rtcGetDeviceProperty(device_.get(), RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED) != 0) {
      return UnavailableError(
          "Embree: this Embree build culls back faces (EMBREE_BACKFACE_CULLING=ON), so the back "
          "of a surface would not occlude");
    }

    scene_.reset(rtcNewScene(device_.get()));
    if (scene_ == nullptr) return DeviceError("rtcNewScene");
    // Robust traversal is watertight: a ray through the edge or vertex
    // shared by two triangles of a closed occluder hits one of them.
    rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_HIGH);

    if (!triangles.empty()) {
      RTCGeometry geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
      if (geometry == nullptr) return DeviceError("rtcNewGeometry");
      // The scene holds its own reference after attach; ours goes at the end
      // of this block whatever happens.
      std::unique_ptr<RTCGeometryTy, void (*)(RTCGeometry)> geometry_ref(geometry,
                                                                         &rtcReleaseGeometry);
      rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
      if (!SetEmbreeTriangleBuffers(geometry, triangles))
        return DeviceError("rtcSetNewGeometryBuffer");
      rtcSetGeometryOccludedFilterFunction(geometry, &IgnoreOwnTriangles);
      rtcSetGeometryIntersectFilterFunction(geometry, &IgnoreOwnTriangles);
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene_.get(), geometry);
      if (rtcGetDeviceError(device_.get()) != RTC_ERROR_NONE) return DeviceError("geometry setup");
    }
    rtcCommitScene(scene_.get());
    if (rtcGetDeviceError(device_.get()) != RTC_ERROR_NONE) return DeviceError("rtcCommitScene");
    FindContacts(triangles, twins);
    return OkStatus();
  }

  void Occluded(const std::vector<Segment>& segments, std::vector<bool>* occluded) const override {
    occluded->assign(segments.size(), false);
    segments_tested_.fetch_add(static_cast<int64_t>(segments.size()), std::memory_order_relaxed);
    if (segments.empty()) return;

    OcclusionContext context;
    rtcInitIntersectContext(&context.base);
    context.segments = segments.data();

    // Per thread, so that concurrent calls neither share nor reallocate it.
    thread_local std::vector<RTCRay> rays;
    rays.reserve(kChunkRays);
    for (size_t begin = 0; begin < segments.size(); begin += kChunkRays) {
      const size_t end = std::min(segments.size(), begin + kChunkRays);
      rays.clear();
      for (size_t k = begin; k < end; ++k) {
        if (EndInContact(segments[k])) {
          (*occluded)[k] = true;
          continue;
        }
        RTCRay ray;
        if (MakeRay(segments[k], k, &ray)) rays.push_back(ray);
      }
      if (rays.empty()) continue;
      rtcOccluded1M(scene_.get(), &context.base, rays.data(),
                    static_cast<unsigned int>(rays.size()), sizeof(RTCRay));
      // Embree marks an occluded ray by setting tfar to -inf.
      for (const RTCRay& ray : rays) {
        if (ray.tfar < 0.0f) (*occluded)[ray.id] = true;
      }
    }
  }

  bool FirstHits(const std::vector<Segment>& segments,
                 std::vector<int>* hit_triangle) const override {
    hit_triangle->assign(segments.size(), -1);
    OcclusionContext context;
    rtcInitIntersectContext(&context.base);
    context.segments = segments.data();
    std::vector<RTCRayHit> rays;
    rays.reserve(std::min(segments.size(), kChunkRays));
    for (size_t begin = 0; begin < segments.size(); begin += kChunkRays) {
      const size_t end = std::min(segments.size(), begin + kChunkRays);
      rays.clear();
      for (size_t k = begin; k < end; ++k) {
        RTCRayHit rh;
        if (!MakeRay(segments[k], k, &rh.ray)) continue;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rays.push_back(rh);
      }
      if (rays.empty()) continue;
      rtcIntersect1M(scene_.get(), &context.base, rays.data(),
                     static_cast<unsigned int>(rays.size()), sizeof(RTCRayHit));
      for (const RTCRayHit& rh : rays) {
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
          (*hit_triangle)[rh.ray.id] = static_cast<int>(rh.hit.primID);
      }
    }
    return true;
  }

  int64_t segments_tested() const override {
    return segments_tested_.load(std::memory_order_relaxed);
  }

 private:
  // Contact: two surfaces pressed together face to face (a desk leg's cap on
  // the floor, a box standing on a table). Segment ends are moved off their
  // plane by a few micrometres, which puts an end on the floor beneath a
  // leg inside the leg and lets the two exchange light. A segment end on a
  // triangle flagged here is tested first with a short probe through its
  // plane: a coincident triangle that faces the other way, or that belongs
  // to a double-sided sheet, covers the end, and the segment is occluded.
  // Coplanar triangles facing the same way (a rug on the floor) are not
  // contact. A triangle's own twin (the other side of its sheet) is never
  // contact. Triangles are flagged by probes at their centroid and near
  // their corners, so only scenes with touching surfaces pay for probes.
  void FindContacts(const std::vector<Triangle>& triangles, const std::vector<int>& twins) {
    const size_t n = triangles.size();
    twin_.assign(n, -1);
    if (twins.size() == n) twin_ = twins;
    unit_normal_.resize(n);
    for (size_t t = 0; t < n; ++t) unit_normal_[t] = triangles[t].Normal();
    p0_.resize(n);
    for (size_t t = 0; t < n; ++t) p0_[t] = triangles[t].p0;
    contact_.assign(n, 0);
    std::vector<Segment> probes;
    std::vector<int> owner;
    for (size_t t = 0; t < n; ++t) {
      const Triangle& tri = triangles[t];
      if (!unit_normal_[t].allFinite()) continue;
      const Vec3 c = tri.Centroid();
      const Vec3 points[] = {c, 0.8 * tri.p0 + 0.2 * c, 0.8 * tri.p1 + 0.2 * c,
                             0.8 * tri.p2 + 0.2 * c};
      for (const Vec3& p : points) {
        probes.push_back(Probe(static_cast<int>(t), p));
        owner.push_back(static_cast<int>(t));
      }
    }
    std::vector<int> hits;
    FirstHits(probes, &hits);
    for (size_t k = 0; k < probes.size(); ++k) {
      const int t = owner[k], h = hits[k];
      if (h < 0 || !IsContact(t, h)) continue;
      contact_[t] = 1;
      contact_[h] = 1;
      if (twin_[h] >= 0) contact_[twin_[h]] = 1;
    }
  }

  // A segment through `p` (on triangle t's plane) and its plane, ignoring
  // t and its twin, a few float steps long each way.
  Segment Probe(int t, const Vec3& p) const {
    const double half_m = 4e-6 * std::max(1.0, p.cwiseAbs().maxCoeff());
    return Segment{p + half_m * unit_normal_[t], p - half_m * unit_normal_[t], t, twin_[t]};
  }

  bool IsContact(int t, int h) const {
    return twin_[h] >= 0 || unit_normal_[t].dot(unit_normal_[h]) < -0.5;
  }

  bool EndInContact(const Segment& s) const {
    if (contact_.empty()) return false;
    const int ends[] = {s.ignore_a, s.ignore_b};
    const Vec3* points[] = {&s.from, &s.to};
    for (int e = 0; e < 2; ++e) {
      const int t = ends[e];
      if (t < 0 || t >= static_cast<int>(contact_.size()) || contact_[t] == 0) continue;
      // The end's foot on its plane.
      const Vec3& q = *points[e];
      const Vec3 foot = q - unit_normal_[t].dot(q - p0_[t]) * unit_normal_[t];
      const Segment probe = Probe(t, foot);
      RTCRayHit rh;
      if (!MakeRay(probe, 0, &rh.ray)) continue;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      OcclusionContext context;
      rtcInitIntersectContext(&context.base);
      context.segments = &probe;
      rtcIntersect1(scene_.get(), &context.base, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID && IsContact(t, static_cast<int>(rh.hit.primID)))
        return true;
    }
    return false;
  }

  // The Embree ray for segment `k`, end points excluded (visibility.h);
  // false for an empty or non-finite segment, which crosses nothing.
  static bool MakeRay(const Segment& s, size_t k, RTCRay* ray) {
    const Vec3 d = s.to - s.from;
    const double length = d.norm();
    if (!(length > 0.0) || !std::isfinite(length) || !s.from.allFinite()) return false;
    const Vec3 dir = d / length;
    ray->org_x = static_cast<float>(s.from.x());
    ray->org_y = static_cast<float>(s.from.y());
    ray->org_z = static_cast<float>(s.from.z());
    ray->dir_x = static_cast<float>(dir.x());
    ray->dir_y = static_cast<float>(dir.y());
    ray->dir_z = static_cast<float>(dir.z());
    ray->tnear = static_cast<float>(kRelativeEndTolerance * length);
    ray->tfar = static_cast<float>(length * (1.0 - kRelativeEndTolerance));
    ray->time = 0.0f;
    ray->mask = 0xFFFFFFFFu;
    ray->id = static_cast<unsigned int>(k);
    ray->flags = 0;
    return true;
  }

  Status DeviceError(const char* what) const {
    std::string text = errors_.Text();
    if (text.empty()) text = RtcErrorName(rtcGetDeviceError(device_.get()));
    return UnavailableError(std::string("Embree: ") + what + " failed: " + text);
  }

  // Declaration order matters: members are destroyed in reverse, so the
  // scene is released before the device, and the log the device reports to
  // outlives both.
  ErrorLog errors_;
  DevicePtr device_;
  ScenePtr scene_;
  // Per input triangle: its twin (-1 if none), unit normal, first vertex,
  // and whether it may touch another surface (FindContacts).
  std::vector<int> twin_;
  std::vector<Vec3> unit_normal_;
  std::vector<Vec3> p0_;
  std::vector<char> contact_;
  mutable std::atomic<int64_t> segments_tested_{0};
};

}  // namespace

StatusOr<std::unique_ptr<RayCaster>> MakeEmbreeRayCaster(const std::vector<Triangle>& triangles,
                                                         const std::vector<int>& twins) {
  auto caster = std::make_unique<EmbreeRayCaster>();
  RADIOPT_RETURN_IF_ERROR(caster->Build(triangles, twins));
  return std::unique_ptr<RayCaster>(std::move(caster));
}

}  // namespace radiopt
