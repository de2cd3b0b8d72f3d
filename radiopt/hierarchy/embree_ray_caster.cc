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
  Status Build(const std::vector<Triangle>& triangles) {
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
      const size_t n = triangles.size();
      // Embree reads vertex buffers with 16-byte loads, so the buffer it
      // allocates is padded for us.
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
      auto* indices = static_cast<unsigned int*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned int), n));
      if (vertices == nullptr || indices == nullptr) return DeviceError("rtcSetNewGeometryBuffer");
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
      rtcSetGeometryOccludedFilterFunction(geometry, &IgnoreOwnTriangles);
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene_.get(), geometry);
      if (rtcGetDeviceError(device_.get()) != RTC_ERROR_NONE) return DeviceError("geometry setup");
    }
    rtcCommitScene(scene_.get());
    if (rtcGetDeviceError(device_.get()) != RTC_ERROR_NONE) return DeviceError("rtcCommitScene");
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
        const Segment& s = segments[k];
        const Vec3 d = s.to - s.from;
        const double length = d.norm();
        // An empty or non-finite segment crosses nothing: left unoccluded.
        if (!(length > 0.0) || !std::isfinite(length) || !s.from.allFinite()) continue;
        const Vec3 dir = d / length;
        RTCRay ray;
        ray.org_x = static_cast<float>(s.from.x());
        ray.org_y = static_cast<float>(s.from.y());
        ray.org_z = static_cast<float>(s.from.z());
        ray.dir_x = static_cast<float>(dir.x());
        ray.dir_y = static_cast<float>(dir.y());
        ray.dir_z = static_cast<float>(dir.z());
        ray.tnear = static_cast<float>(kRelativeEndTolerance * length);
        ray.tfar = static_cast<float>(length * (1.0 - kRelativeEndTolerance));
        ray.time = 0.0f;
        ray.mask = 0xFFFFFFFFu;
        ray.id = static_cast<unsigned int>(k);
        ray.flags = 0;
        rays.push_back(ray);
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

  int64_t segments_tested() const override {
    return segments_tested_.load(std::memory_order_relaxed);
  }

 private:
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
  mutable std::atomic<int64_t> segments_tested_{0};
};

}  // namespace

StatusOr<std::unique_ptr<RayCaster>> MakeEmbreeRayCaster(const std::vector<Triangle>& triangles) {
  auto caster = std::make_unique<EmbreeRayCaster>();
  RADIOPT_RETURN_IF_ERROR(caster->Build(triangles));
  return std::unique_ptr<RayCaster>(std::move(caster));
}

}  // namespace radiopt
