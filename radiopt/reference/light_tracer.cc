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

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/embree_triangles.h"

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
      : incident_y(surfaces, 0.0),
        absorbed_front_y(surfaces, 0.0),
        absorbed_back_y(surfaces, 0.0) {}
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
  Tracer(const Scene& scene, const LightTracerOptions& options)
      : scene_(scene), options_(options) {}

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
    for (size_t t = 0; t < triangles_.size(); ++t)
      by_key[KeyOf(triangles_[t])].push_back(static_cast<int>(t));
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
      const size_t s = std::min(
          sources_.size() - 1,
          static_cast<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), pick) - cdf_.begin()));
      const Source& source = sources_[s];
      const double probability = Luminance(source.flux_rgb_lm) / total_flux_y_;
      Rgb power = source.flux_rgb_lm / (probability * static_cast<double>(photons));
      Vec3 origin, direction;
      Emit(source, u01, &origin, &direction);
      TracePhoton(origin, direction, power, u01, &tallies);
    }
    return tallies;
  }

  // The noiseless part of a point's illuminance: every point-like light
  // with one shadow ray (RGB lux).
  Rgb DirectAtPoint(const ReferencePoint& point) const {
    return LightsAt(point.position_m, point.normal, point.position_m + offset_m_ * point.normal);
  }

  // The mean over `paths` paths of the rest of a point's illuminance:
  // emitting and reflecting surfaces (Y, lux), seeded by (seed, batch, point).
  double TracePointBatch(const ReferencePoint& point, int point_index, int batch,
                         int64_t paths) const {
    std::seed_seq seq{static_cast<uint64_t>(options_.seed), static_cast<uint64_t>(batch),
                      static_cast<uint64_t>(point_index), uint64_t{0x901}};
    std::mt19937_64 rng(seq);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    auto u01 = [&] { return uniform(rng); };
    double sum_y = 0.0;
    for (int64_t k = 0; k < paths; ++k) sum_y += Luminance(TracePointPath(point, u01));
    return sum_y / static_cast<double>(paths);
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
      point_lights_.push_back(static_cast<int>(l));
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
      const double flux_y = Luminance(source.flux_rgb_lm);
      if (flux_y > 0.0) {
        emitter_flux_y_ += flux_y;
        emitter_triangles_.push_back(static_cast<int>(t));
        emitter_cdf_.push_back(emitter_flux_y_);
      }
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
      if (!SetEmbreeTriangleBuffers(geometry, triangles_)) {
        rtcReleaseGeometry(geometry);
        return UnavailableError("TraceReference: rtcSetNewGeometryBuffer failed");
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

  // Closest hit along the ray; false if it escapes.
  bool Intersect(const Vec3& origin, const Vec3& direction, int* tri, double* distance_m) const {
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
    if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    *tri = static_cast<int>(rayhit.hit.primID);
    *distance_m = static_cast<double>(rayhit.ray.tfar);
    return true;
  }

  // Whether anything lies on the segment from `from` to `to`.
  bool Blocked(const Vec3& from, const Vec3& to) const {
    const Vec3 d = to - from;
    const double length = d.norm();
    if (!(length > 0.0)) return false;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    ray.org_x = static_cast<float>(from.x());
    ray.org_y = static_cast<float>(from.y());
    ray.org_z = static_cast<float>(from.z());
    ray.dir_x = static_cast<float>(d.x() / length);
    ray.dir_y = static_cast<float>(d.y() / length);
    ray.dir_z = static_cast<float>(d.z() / length);
    ray.tnear = 0.0f;
    ray.tfar = static_cast<float>(length);
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene_handle_.get(), &context, &ray);
    return ray.tfar < 0.0f;  // Embree's mark of an occluded ray.
  }

  // The triangle whose front a ray along `direction` meets at `tri`: `tri`
  // itself, the coincident opposite copy when it meets a back (one sheet),
  // or -1 for the back of a one-sided surface (opaque and black).
  int FrontFacing(int tri, const Vec3& direction) const {
    if (triangles_[tri].Normal().dot(direction) < 0.0) return tri;
    return opposite_[tri];
  }

  // Illuminance at x on the side of n from every point-like light (RGB lux),
  // shadow rays from `ray_origin` (x lifted off its surface).
  Rgb LightsAt(const Vec3& x, const Vec3& n, const Vec3& ray_origin) const {
    Rgb lux = Rgb::Zero();
    for (int l : point_lights_) {
      const Light& light = scene_.lights[l];
      const Vec3 d = light.position_m - x;
      const double r2 = d.squaredNorm();
      if (!(r2 > 0.0)) continue;
      const double r = std::sqrt(r2);
      const double cos_x = n.dot(d) / r;
      if (!(cos_x > 0.0) || Blocked(ray_origin, light.position_m)) continue;
      lux += light.color * (light.IntensityTowardCd(-d / r) * cos_x / r2);
    }
    return lux;
  }

  // Density per unit area with which EmitterLight picks a point on `tri`.
  double EmitterAreaPdf(int tri) const {
    const Material& m = scene_.materials[scene_.surfaces[surface_of_[tri]].material];
    return Luminance(m.EmittedExitanceLmPerM2()) / emitter_flux_y_;
  }

  // Next-event estimation of the emitting surfaces at x (normal n), weighted
  // against hitting them by cosine sampling (power heuristic): radiance
  // × cos × cos / (r² p_area) × w, i.e. an estimate of ∫ L_e cos dω (RGB).
  template <typename Uniform>
  Rgb EmittersAt(const Vec3& x, const Vec3& n, Uniform& u01) const {
    if (emitter_triangles_.empty()) return Rgb::Zero();
    const double pick = u01() * emitter_flux_y_;
    const int tri = emitter_triangles_[std::min(
        emitter_triangles_.size() - 1,
        static_cast<size_t>(std::upper_bound(emitter_cdf_.begin(), emitter_cdf_.end(), pick) -
                            emitter_cdf_.begin()))];
    const Triangle& t = triangles_[tri];
    const double r1 = std::sqrt(u01()), u2 = u01();
    const Vec3 y = (1.0 - r1) * t.p0 + r1 * (1.0 - u2) * t.p1 + r1 * u2 * t.p2;
    const Vec3 ny = t.Normal();
    const Vec3 d = y - x;
    const double r2 = d.squaredNorm();
    if (!(r2 > 0.0)) return Rgb::Zero();
    const Vec3 w = d / std::sqrt(r2);
    const double cos_x = n.dot(w), cos_y = -ny.dot(w);
    if (!(cos_x > 0.0) || !(cos_y > 0.0)) return Rgb::Zero();
    if (Blocked(x, y + offset_m_ * ny)) return Rgb::Zero();
    const double pdf_area = EmitterAreaPdf(tri);
    const double pdf_light = pdf_area * r2 / cos_y;  // Per unit solid angle.
    const double pdf_cosine = cos_x / kPi;
    const double weight = pdf_light * pdf_light / (pdf_light * pdf_light + pdf_cosine * pdf_cosine);
    const Material& m = scene_.materials[scene_.surfaces[surface_of_[tri]].material];
    return m.emission_luminance_cd_per_m2 * (cos_x / pdf_light * weight);
  }

  // One path's estimate of the illuminance at a point from surfaces (RGB
  // lux): each vertex adds f/π × (lights + emitters) and passes β f on,
  // f = π at the point (E = π L for cosine sampling) and ρ at a surface.
  template <typename Uniform>
  Rgb TracePointPath(const ReferencePoint& point, Uniform& u01) const {
    Rgb estimate = Rgb::Zero();
    Vec3 n = point.normal;
    Vec3 x = point.position_m + offset_m_ * n;
    Rgb beta = Rgb::Ones();  // Throughput up to x.
    Rgb f = Rgb::Constant(kPi);
    estimate += beta * f / kPi * EmittersAt(x, n, u01);
    for (int bounce = 0; bounce < options_.max_bounces; ++bounce) {
      const Vec3 direction = SampleCosinePower(n, 1.0, u01(), u01());
      const double cos_x = n.dot(direction);
      beta *= f;
      int tri = -1;
      double distance_m = 0.0;
      if (!Intersect(x, direction, &tri, &distance_m)) break;
      tri = FrontFacing(tri, direction);
      if (tri < 0) break;  // The black back of a one-sided surface.
      const Triangle& t = triangles_[tri];
      const Material& m = scene_.materials[scene_.surfaces[surface_of_[tri]].material];
      if (m.IsEmitter()) {
        const double pdf_light = EmitterAreaPdf(tri) * distance_m * distance_m /
                                 std::max(1e-12, -t.Normal().dot(direction));
        const double pdf_cosine = cos_x / kPi;
        estimate += beta * m.emission_luminance_cd_per_m2 *
                    (pdf_cosine * pdf_cosine / (pdf_cosine * pdf_cosine + pdf_light * pdf_light));
      }
      const Rgb& rho = m.reflectance;
      const double survive = std::min(1.0, rho.maxCoeff());
      if (!(survive > 0.0)) break;
      n = t.Normal();
      x = x + distance_m * direction + offset_m_ * n;
      estimate += beta * rho / kPi * (LightsAt(x, n, x) + EmittersAt(x, n, u01));
      if (u01() >= survive) break;
      f = rho / survive;
    }
    return estimate;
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
      while (u01() * source.max_intensity_cd > light.IntensityTowardCd(d))
        d = SampleSphere(u01(), u01());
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
      int tri = -1;
      double distance_m = 0.0;
      if (!Intersect(origin, direction, &tri, &distance_m)) {
        tallies->escaped_y += Luminance(power);
        return;
      }
      ++tallies->bounces;
      const Vec3 hit = origin + distance_m * direction;
      const int front = FrontFacing(tri, direction);
      if (front < 0) {
        tallies->absorbed_back_y[surface_of_[tri]] += Luminance(power);
        return;
      }
      tri = front;
      const Vec3 n = triangles_[tri].Normal();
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
  std::vector<int> point_lights_;       // Lights with flux > 0.
  std::vector<int> emitter_triangles_;  // Emitting triangles, for next-event estimation,
  std::vector<double> emitter_cdf_;     // their cumulative luminous flux
  double emitter_flux_y_ = 0.0;         // and its total (lm).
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
  for (size_t b = 0; b < values.size(); ++b)
    spread += weights[b] * (values[b] - mean) * (values[b] - mean);
  const double batches = static_cast<double>(values.size());
  return {mean, std::sqrt(spread / std::max(1.0, batches - 1.0))};
}

}  // namespace

StatusOr<ReferenceResult> TraceReference(const Scene& scene, const LightTracerOptions& options,
                                         const std::vector<ReferencePoint>& points) {
  OptionCheck check("LightTracerOptions");
  check.InRange("batches", options.batches, 2, 1024);
  check.AtLeast("photons", static_cast<double>(options.photons), options.batches);
  check.InRange("threads", options.threads, 0, 1024);
  check.AtLeast("max_bounces", options.max_bounces, 1);
  if (!points.empty()) check.AtLeast("paths_per_point", options.paths_per_point, options.batches);
  RADIOPT_RETURN_IF_ERROR(check.ToStatus());
  for (size_t i = 0; i < points.size(); ++i) {
    const ReferencePoint& p = points[i];
    if (!p.position_m.allFinite() || !p.normal.allFinite() ||
        std::abs(p.normal.norm() - 1.0) > 1e-6)
      return InvalidArgumentError("TraceReference: point " + std::to_string(i) + " '" + p.name +
                                  "': position must be finite and normal a finite unit vector");
  }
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
    surface.absorbed_front_lm =
        combine([&](const Tallies& t) { return t.absorbed_front_y[s]; }).first;
    surface.absorbed_back_lm =
        combine([&](const Tallies& t) { return t.absorbed_back_y[s]; }).first;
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
  // Calculation points: one task per (point, batch), each with its own seed.
  const size_t point_count = points.size();
  if (point_count > 0) {
    std::vector<int64_t> batch_paths(batches, options.paths_per_point / batches);
    for (int b = 0; b < options.paths_per_point % batches; ++b) ++batch_paths[b];
    std::vector<double> point_batch_lux(point_count * batches, 0.0);
    ParallelFor(
        static_cast<int>(point_count * batches), threads,
        [&](int begin, int end) {
          for (int task = begin; task < end; ++task) {
            const int p = task / batches, b = task % batches;
            point_batch_lux[task] = tracer.TracePointBatch(points[p], p, b, batch_paths[b]);
          }
        },
        /*min_chunk=*/1);
    std::vector<double> path_weights(batches);
    for (int b = 0; b < batches; ++b)
      path_weights[b] =
          static_cast<double>(batch_paths[b]) / static_cast<double>(options.paths_per_point);
    for (size_t p = 0; p < point_count; ++p) {
      for (int b = 0; b < batches; ++b) per_batch[b] = point_batch_lux[p * batches + b];
      const auto [indirect_lux, error_lux] = MeanAndError(per_batch, path_weights);
      PointReference point;
      point.name = points[p].name;
      point.direct_illuminance_lux = Luminance(tracer.DirectAtPoint(points[p]));
      point.illuminance_lux = point.direct_illuminance_lux + indirect_lux;
      point.standard_error_lux = error_lux;
      result.points.push_back(point);
    }
    result.point_paths = options.paths_per_point * static_cast<int64_t>(point_count);
  }
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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

StatusOr<PointComparison> ComparePointsWithReference(const ReferenceResult& reference,
                                                     const std::vector<double>& engine_lux) {
  if (engine_lux.size() != reference.points.size())
    return InvalidArgumentError("ComparePointsWithReference: " + std::to_string(engine_lux.size()) +
                                " engine values for " + std::to_string(reference.points.size()) +
                                " points");
  PointComparison comparison;
  double squares = 0.0, noise_squares = 0.0;
  for (size_t p = 0; p < engine_lux.size(); ++p) {
    const PointReference& r = reference.points[p];
    if (!std::isfinite(engine_lux[p]))
      return InvalidArgumentError("ComparePointsWithReference: the engine's value for '" + r.name +
                                  "' is not finite");
    if (!(r.illuminance_lux > 0.0)) continue;
    const double error = engine_lux[p] / r.illuminance_lux - 1.0;
    squares += error * error;
    noise_squares +=
        (r.standard_error_lux / r.illuminance_lux) * (r.standard_error_lux / r.illuminance_lux);
    if (std::abs(error) >= comparison.max_abs_relative) {
      comparison.max_abs_relative = std::abs(error);
      comparison.max_point = r.name;
    }
    ++comparison.compared;
  }
  if (comparison.compared == 0)
    return FailedPreconditionError("ComparePointsWithReference: no point receives light");
  comparison.rms_relative = std::sqrt(squares / comparison.compared);
  comparison.reference_standard_error_rms_relative = std::sqrt(noise_squares / comparison.compared);
  return comparison;
}

}  // namespace radiopt
