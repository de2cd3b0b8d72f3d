#include "radiopt/reference/light_tracer.h"

#include <embree3/rtcore.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>

#include "radiopt/base/parallel.h"

namespace radiopt {
namespace {

// A photon's next ray starts this far (relative to the scene's bounding
// diagonal) off the surface it left, on the side it leaves from: above the
// float precision of Embree's vertices (~1e-7 relative), far below the
// centimetre gaps of furnished rooms.
constexpr double kRelativeOffset = 1e-6;

struct DeviceDeleter {
  void operator()(RTCDevice device) const { rtcReleaseDevice(device); }
};
struct SceneDeleter {
  void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
};

// One emitting entity and its share of the photons.
struct Source {
  enum class Kind { kPoint, kSpot, kPhotometric, kTriangle } kind = Kind::kPoint;
  double max_intensity_cd = 0.0;  // kPhotometric: the bound for rejection sampling.
  Rgb flux_rgb_lm = Rgb::Zero();
  int light = -1;     // kPoint, kSpot.
  int triangle = -1;  // kTriangle: index into the flattened triangles.
};

struct Tallies {
  std::vector<double> incident_y, absorbed_front_y, absorbed_back_y;
  double escaped_y = 0.0, lost_y = 0.0;
  int64_t bounces = 0, dropped = 0;
  explicit Tallies(size_t surfaces)
      : incident_y(surfaces, 0.0), absorbed_front_y(surfaces, 0.0), absorbed_back_y(surfaces, 0.0) {}
};

// An orthonormal frame whose third axis is n (unit).
void Frame(const Vec3& n, Vec3* t, Vec3* b) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  *t = n.cross(helper).normalized();
  *b = n.cross(*t);
}

// Direction with density ∝ cos^exponent about `axis` over its hemisphere
// (exponent 1: Lambertian emission and reflection).
Vec3 SampleCosinePower(const Vec3& axis, double exponent, double u, double v) {
  const double cos_theta = std::pow(u, 1.0 / (exponent + 1.0));
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const double phi = 2.0 * kPi * v;
  Vec3 t, b;
  Frame(axis, &t, &b);
  return (sin_theta * std::cos(phi) * t + sin_theta * std::sin(phi) * b + cos_theta * axis)
      .normalized();
}

Vec3 SampleSphere(double u, double v) {
  const double z = 1.0 - 2.0 * u;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.0 * kPi * v;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

// Key of a triangle's vertex set, independent of vertex order, at float
// precision (what Embree sees).
using TriangleKey = std::array<std::array<float, 3>, 3>;
TriangleKey KeyOf(const Triangle& tri) {
  TriangleKey key;
  for (int k = 0; k < 3; ++k) {
    const Vec3& p = tri.vertex(k);
    key[k] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  }
  std::sort(key.begin(), key.end());
  return key;
}

class Tracer {
 public:
  Tracer(const Scene& scene, const LightTracerOptions& options) : scene_(scene), options_(options) {}

  Status Build() {
    for (size_t s = 0; s < scene_.surfaces.size(); ++s) {
      for (const Triangle& tri : scene_.surfaces[s].triangles) {
        triangles_.push_back(tri);
        surface_of_.push_back(static_cast<int>(s));
      }
    }
    // The other side of each triangle that has a coincident, opposite copy.
    opposite_.assign(triangles_.size(), -1);
    std::map<TriangleKey, std::vector<int>> by_key;
    for (size_t t = 0; t < triangles_.size(); ++t) by_key[KeyOf(triangles_[t])].push_back(static_cast<int>(t));
    for (const auto& [key, group] : by_key) {
      for (int a : group)
        for (int b : group)
          if (a != b && triangles_[a].ScaledNormal().dot(triangles_[b].ScaledNormal()) < 0.0)
            opposite_[a] = b;
    }
    Eigen::AlignedBox3d box;
    for (const Triangle& tri : triangles_)
      for (int k = 0; k < 3; ++k) box.extend(tri.vertex(k));
    for (const Light& light : scene_.lights) box.extend(light.position_m);
    offset_m_ = kRelativeOffset * std::max(1e-3, box.isEmpty() ? 1.0 : box.diagonal().norm());

    RADIOPT_RETURN_IF_ERROR(CollectSources());
    return BuildEmbree();
  }

  // Traces `photons` photons with the generator seeded for `batch`; every
  // tally is scaled so that the batch alone estimates the whole scene.
  Tallies TraceBatch(int batch, int64_t photons) const {
    Tallies tallies(scene_.surfaces.size());
    std::seed_seq seq{static_cast<uint64_t>(options_.seed), static_cast<uint64_t>(batch),
                      uint64_t{0x5eed}};
    std::mt19937_64 rng(seq);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    auto u01 = [&] { return uniform(rng); };
    for (int64_t p = 0; p < photons; ++p) {
      const double pick = u01() * total_flux_y_;
      const size_t s = std::min(sources_.size() - 1,
                                static_cast<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), pick) -
                                                    cdf_.begin()));
      const Source& source = sources_[s];
      const double probability = Luminance(source.flux_rgb_lm) / total_flux_y_;
      Rgb power = source.flux_rgb_lm / (probability * static_cast<double>(photons));
      Vec3 origin, direction;
      Emit(source, u01, &origin, &direction);
      TracePhoton(origin, direction, power, u01, &tallies);
    }
    return tallies;
  }

 private:
  Status CollectSources() {
    for (size_t l = 0; l < scene_.lights.size(); ++l) {
      const Light& light = scene_.lights[l];
      if (!(light.flux_lm > 0.0)) continue;
      Source source;
      source.kind = light.type == LightType::kSpot ? Source::Kind::kSpot : Source::Kind::kPoint;
      if (light.type == LightType::kPhotometric) {
        if (!light.photometry || !(light.photometry->flux_lm > 0.0) ||
            !(light.photometry->MaxIntensityCd() > 0.0))
          return InvalidArgumentError("TraceReference: light '" + light.name +
                                      "' has no usable photometric table");
        source.kind = Source::Kind::kPhotometric;
        // The table scaled to the light's flux bounds its intensity everywhere
        // (bilinear interpolation never exceeds the largest node value).
        source.max_intensity_cd =
            light.flux_lm / light.photometry->flux_lm * light.photometry->MaxIntensityCd();
      }
      source.light = static_cast<int>(l);
      source.flux_rgb_lm = light.flux_lm * light.color;
      sources_.push_back(source);
    }
    for (size_t t = 0; t < triangles_.size(); ++t) {
      const Material& material = scene_.materials[scene_.surfaces[surface_of_[t]].material];
      if (!material.IsEmitter()) continue;
      Source source;
      source.kind = Source::Kind::kTriangle;
      source.triangle = static_cast<int>(t);
      source.flux_rgb_lm = material.EmittedExitanceLmPerM2() * triangles_[t].AreaM2();
      sources_.push_back(source);
    }
    total_flux_y_ = 0.0;
    for (const Source& source : sources_) {
      total_flux_y_ += Luminance(source.flux_rgb_lm);
      cdf_.push_back(total_flux_y_);
    }
    if (sources_.empty() || !(total_flux_y_ > 0.0))
      return FailedPreconditionError("TraceReference: the scene emits no light");
    if (!std::isfinite(total_flux_y_))
      return InvalidArgumentError("TraceReference: the scene's emitted flux is not finite");
    return OkStatus();
  }

  Status BuildEmbree() {
    device_.reset(rtcNewDevice(nullptr));
    if (device_ == nullptr) return UnavailableError("TraceReference: Embree's rtcNewDevice failed");
    scene_handle_.reset(rtcNewScene(device_.get()));
    if (scene_handle_ == nullptr) return UnavailableError("TraceReference: rtcNewScene failed");
    rtcSetSceneFlags(scene_handle_.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_handle_.get(), RTC_BUILD_QUALITY_HIGH);
    if (!triangles_.empty()) {
      RTCGeometry geometry = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
      if (geometry == nullptr) return UnavailableError("TraceReference: rtcNewGeometry failed");
      const size_t n = triangles_.size();
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
      auto* indices = static_cast<unsigned int*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned int), n));
      if (vertices == nullptr || indices == nullptr) {
        rtcReleaseGeometry(geometry);
        return UnavailableError("TraceReference: rtcSetNewGeometryBuffer failed");
      }
      for (size_t t = 0; t < n; ++t) {
        for (int k = 0; k < 3; ++k) {
          const Vec3& p = triangles_[t].vertex(k);
          float* v = vertices + 3 * (3 * t + k);
          v[0] = static_cast<float>(p.x());
          v[1] = static_cast<float>(p.y());
          v[2] = static_cast<float>(p.z());
          indices[3 * t + k] = static_cast<unsigned int>(3 * t + k);
        }
      }
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene_handle_.get(), geometry);
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(scene_handle_.get());
    if (rtcGetDeviceError(device_.get()) != RTC_ERROR_NONE)
      return UnavailableError("TraceReference: Embree could not build the scene");
    return OkStatus();
  }

  template <typename Uniform>
  void Emit(const Source& source, Uniform& u01, Vec3* origin, Vec3* direction) const {
    const double u1 = u01(), u2 = u01();
    if (source.kind == Source::Kind::kTriangle) {
      const double u3 = u01(), u4 = u01();
      const Triangle& tri = triangles_[source.triangle];
      const double r = std::sqrt(u1);
      const Vec3 p = (1.0 - r) * tri.p0 + r * (1.0 - u2) * tri.p1 + r * u2 * tri.p2;
      const Vec3 n = tri.Normal();
      *origin = p + offset_m_ * n;
      *direction = SampleCosinePower(n, 1.0, u3, u4);
      return;
    }
    const Light& light = scene_.lights[source.light];
    *origin = light.position_m;
    if (source.kind == Source::Kind::kPhotometric) {
      // Uniform directions kept with probability I / I_max: exactly the
      // measured distribution (as interpolated), whatever its symmetry.
      Vec3 d = SampleSphere(u1, u2);
      while (u01() * source.max_intensity_cd > light.IntensityTowardCd(d)) d = SampleSphere(u01(), u01());
      *direction = d;
      return;
    }
    *direction = source.kind == Source::Kind::kSpot
                     ? SampleCosinePower(light.direction.normalized(), light.exponent, u1, u2)
                     : SampleSphere(u1, u2);
  }

  template <typename Uniform>
  void TracePhoton(Vec3 origin, Vec3 direction, Rgb power, Uniform& u01, Tallies* tallies) const {
    for (int bounce = 0;; ++bounce) {
      if (bounce >= options_.max_bounces) {
        tallies->lost_y += Luminance(power);
        ++tallies->dropped;
        return;
      }
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      RTCRayHit rayhit;
      rayhit.ray.org_x = static_cast<float>(origin.x());
      rayhit.ray.org_y = static_cast<float>(origin.y());
      rayhit.ray.org_z = static_cast<float>(origin.z());
      rayhit.ray.dir_x = static_cast<float>(direction.x());
      rayhit.ray.dir_y = static_cast<float>(direction.y());
      rayhit.ray.dir_z = static_cast<float>(direction.z());
      rayhit.ray.tnear = 0.0f;
      rayhit.ray.tfar = std::numeric_limits<float>::infinity();
      rayhit.ray.time = 0.0f;
      rayhit.ray.mask = 0xFFFFFFFFu;
      rayhit.ray.id = 0;
      rayhit.ray.flags = 0;
      rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene_handle_.get(), &context, &rayhit);
      if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        tallies->escaped_y += Luminance(power);
        return;
      }
      ++tallies->bounces;
      int tri = static_cast<int>(rayhit.hit.primID);
      Vec3 n = triangles_[tri].Normal();
      const Vec3 hit = origin + static_cast<double>(rayhit.ray.tfar) * direction;
      if (n.dot(direction) >= 0.0) {
        // The back of a triangle: the front of its coincident opposite copy
        // if it has one (one sheet), else absorbed on the back.
        if (opposite_[tri] < 0) {
          tallies->absorbed_back_y[surface_of_[tri]] += Luminance(power);
          return;
        }
        tri = opposite_[tri];
        n = triangles_[tri].Normal();
      }
      const int s = surface_of_[tri];
      const Rgb& rho = scene_.materials[scene_.surfaces[s].material].reflectance;
      tallies->incident_y[s] += Luminance(power);
      tallies->absorbed_front_y[s] += Luminance(power * (1.0 - rho));
      const double survive = std::min(1.0, rho.maxCoeff());
      if (!(survive > 0.0) || u01() >= survive) return;
      power = power * rho / survive;
      origin = hit + offset_m_ * n;
      direction = SampleCosinePower(n, 1.0, u01(), u01());
    }
  }

  const Scene& scene_;
  const LightTracerOptions& options_;
  std::vector<Triangle> triangles_;
  std::vector<int> surface_of_;
  std::vector<int> opposite_;
  std::vector<Source> sources_;
  std::vector<double> cdf_;
  double total_flux_y_ = 0.0;
  double offset_m_ = 1e-6;
  std::unique_ptr<RTCDeviceTy, DeviceDeleter> device_;
  std::unique_ptr<RTCSceneTy, SceneDeleter> scene_handle_;
};

// Mean and standard error of per-batch estimates weighted by batch size.
std::pair<double, double> MeanAndError(const std::vector<double>& values,
                                       const std::vector<double>& weights) {
  double mean = 0.0;
  for (size_t b = 0; b < values.size(); ++b) mean += weights[b] * values[b];
  double spread = 0.0;
  for (size_t b = 0; b < values.size(); ++b) spread += weights[b] * (values[b] - mean) * (values[b] - mean);
  const double batches = static_cast<double>(values.size());
  return {mean, std::sqrt(spread / std::max(1.0, batches - 1.0))};
}

}  // namespace

StatusOr<ReferenceResult> TraceReference(const Scene& scene, const LightTracerOptions& options) {
  if (options.batches < 2 || options.batches > 1024)
    return InvalidArgumentError("LightTracerOptions.batches is " + std::to_string(options.batches) +
                                "; must be in 2..1024");
  if (options.photons < options.batches)
    return InvalidArgumentError("LightTracerOptions.photons is " + std::to_string(options.photons) +
                                "; must be >= batches (" + std::to_string(options.batches) + ")");
  if (options.threads < 0 || options.threads > 1024)
    return InvalidArgumentError("LightTracerOptions.threads is " + std::to_string(options.threads) +
                                "; must be in 0..1024");
  if (options.max_bounces < 1)
    return InvalidArgumentError("LightTracerOptions.max_bounces is " +
                                std::to_string(options.max_bounces) + "; must be >= 1");
  const auto start = std::chrono::steady_clock::now();
  Tracer tracer(scene, options);
  RADIOPT_RETURN_IF_ERROR(tracer.Build());

  const int batches = options.batches;
  std::vector<int64_t> batch_photons(batches, options.photons / batches);
  for (int b = 0; b < options.photons % batches; ++b) ++batch_photons[b];
  std::vector<Tallies> tallies(batches, Tallies(scene.surfaces.size()));
  const int threads = options.threads == 0 ? HardwareThreads() : options.threads;
  ParallelFor(
      batches, threads,
      [&](int begin, int end) {
        for (int b = begin; b < end; ++b) tallies[b] = tracer.TraceBatch(b, batch_photons[b]);
      },
      /*min_chunk=*/1);

  std::vector<double> weights(batches);
  for (int b = 0; b < batches; ++b)
    weights[b] = static_cast<double>(batch_photons[b]) / static_cast<double>(options.photons);
  ReferenceResult result;
  result.emitted_flux_lm = scene.EmittedFluxLm();
  result.photons = options.photons;
  std::vector<double> per_batch(batches);
  auto combine = [&](auto value_of) {
    for (int b = 0; b < batches; ++b) per_batch[b] = value_of(tallies[b]);
    return MeanAndError(per_batch, weights);
  };
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    SurfaceReference surface;
    surface.name = scene.surfaces[s].name;
    surface.area_m2 = scene.surfaces[s].AreaM2();
    const auto [mean_lux, error_lux] =
        combine([&](const Tallies& t) { return t.incident_y[s] / surface.area_m2; });
    surface.mean_illuminance_lux = mean_lux;
    surface.standard_error_lux = error_lux;
    surface.absorbed_front_lm = combine([&](const Tallies& t) { return t.absorbed_front_y[s]; }).first;
    surface.absorbed_back_lm = combine([&](const Tallies& t) { return t.absorbed_back_y[s]; }).first;
    result.absorbed_front_lm += surface.absorbed_front_lm;
    result.absorbed_back_lm += surface.absorbed_back_lm;
    result.surfaces.push_back(surface);
  }
  result.escaped_lm = combine([](const Tallies& t) { return t.escaped_y; }).first;
  result.lost_flux_lm = combine([](const Tallies& t) { return t.lost_y; }).first;
  const auto fraction = combine([&](const Tallies& t) {
    double absorbed = 0.0;
    for (double a : t.absorbed_front_y) absorbed += a;
    return absorbed / result.emitted_flux_lm;
  });
  result.absorbed_fraction_standard_error = fraction.second;
  for (const Tallies& t : tallies) {
    result.bounces += t.bounces;
    result.dropped_photons += t.dropped;
  }
  result.time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

StatusOr<ReferenceComparison> CompareWithReference(const ReferenceResult& reference,
                                                   const std::vector<double>& engine_lux) {
  if (engine_lux.size() != reference.surfaces.size())
    return InvalidArgumentError("CompareWithReference: " + std::to_string(engine_lux.size()) +
                                " engine values for " + std::to_string(reference.surfaces.size()) +
                                " surfaces");
  double truth = 0.0, l1 = 0.0, signed_sum = 0.0, noise = 0.0;
  for (size_t s = 0; s < engine_lux.size(); ++s) {
    const SurfaceReference& r = reference.surfaces[s];
    if (!std::isfinite(engine_lux[s]))
      return InvalidArgumentError("CompareWithReference: the engine's value for '" + r.name +
                                  "' is not finite");
    truth += r.area_m2 * r.mean_illuminance_lux;
    l1 += r.area_m2 * std::abs(engine_lux[s] - r.mean_illuminance_lux);
    signed_sum += r.area_m2 * (engine_lux[s] - r.mean_illuminance_lux);
    noise += r.area_m2 * r.standard_error_lux;
  }
  if (!(truth > 0.0))
    return FailedPreconditionError("CompareWithReference: the reference receives no light");
  return ReferenceComparison{l1 / truth, signed_sum / truth, noise / truth};
}

}  // namespace radiopt
