// An unbiased reference for the radiosity engine (reference/): forward
// Monte Carlo light tracing on the same Scene, with its own Embree
// closest-hit queries and no transport code shared with hierarchy/ or
// solve/, so that an error in the engine's links, form factors, visibility
// or solver cannot hide in the reference.
//
// Photons leave the light sources with probability proportional to their
// luminous flux (point lights isotropically, spot lights with the cos^n law,
// photometric luminaires by rejection from their measured I(C, γ), emitting
// surfaces uniformly over their area and cosine-distributed over their front
// hemisphere) and carry linear-RGB power. At the first surface a
// photon meets:
//   * front side: its power is tallied as incident flux on that surface;
//     it survives with probability q = max channel of the reflectance ρ and,
//     if it does, carries power × ρ / q in a cosine-distributed direction
//     (Russian roulette: unbiased for any q in (0, 1]);
//   * back side of a one-sided surface: absorbed there and tallied as such
//     (the engine treats back sides as opaque and black too);
//   * nothing: escaped (open scenes).
// A surface's mean illuminance is its incident luminous flux / area, so
// E_ref = Σ over photon hits of Y(power) / A exactly in expectation: the
// only error is statistical. Photons are traced in independent batches
// (each with its own seeded generator), and the standard error of every
// tally is the spread of the batch means / sqrt(batches). Results depend
// only on the options (seed, photons, batches), not on the thread count.
//
// Calculation points (optional) are estimated by a backward path tracer on
// the same Embree scene, independent of the photons: from each point,
// paths leave cosine-distributed over its front hemisphere; at every vertex
// (the point itself included) the light of each point, spot and photometric
// light is added exactly with one shadow ray, and emitting surfaces by
// next-event estimation (a point on an emitter chosen by flux) combined with
// the emitters the path hits by the power heuristic (Veach 1997, ch. 9), so
// that neither a small panel nor a nearby wall makes the variance large.
// A surface vertex reflects with Russian roulette on ρ as above. The
// estimator of E(x) = ∫ L cos θ dω is unbiased; the direct part from the
// point-like lights at the point itself has no noise (a binary shadow ray)
// and is reported separately, as radiopt_solve reports it.
//
// Coincident opposite triangles (the two sides of a double-sided sheet, or
// a model that has both sides of a thin wall) are one opaque sheet: a hit on
// the back of one of them is the front of the other.
//
// Example:
//   LightTracerOptions options;
//   options.photons = 10'000'000;
//   StatusOr<ReferenceResult> truth = TraceReference(scene, options);
//   // truth->surfaces[s].mean_illuminance_lux ± standard_error_lux
//
// Units: flux in lm (Y of linear RGB), illuminance in lx, areas in m².
// Thread safety: TraceReference is reentrant.
#ifndef RADIOPT_REFERENCE_LIGHT_TRACER_H_
#define RADIOPT_REFERENCE_LIGHT_TRACER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

struct LightTracerOptions {
  // Photons over all batches; >= batches.
  int64_t photons = 4'000'000;
  // Independent batches for the standard errors; 2..1024.
  int batches = 32;
  // Seed of the batch generators; the same seed repeats every tally exactly.
  uint64_t seed = 1;
  // Worker threads; 0 = all hardware threads.
  int threads = 0;
  // Paths per calculation point over all batches; >= batches.
  int64_t paths_per_point = 65'536;
  // A photon still alive after this many bounces is dropped and counted
  // (`lost_flux_lm`); with reflectances < 1 this is never reached in practice.
  int max_bounces = 10'000;
};

struct SurfaceReference {
  std::string name;
  double area_m2 = 0.0;
  // Incident luminous flux / area on the front side, and its standard error.
  double mean_illuminance_lux = 0.0;
  double standard_error_lux = 0.0;
  // Flux absorbed on the front side (incident × (1 − ρ)) and on the back of
  // a one-sided surface.
  double absorbed_front_lm = 0.0;
  double absorbed_back_lm = 0.0;
};

// A calculation point: illuminance on the side its unit normal faces.
struct ReferencePoint {
  std::string name;
  Vec3 position_m = Vec3::Zero();
  Vec3 normal = Vec3(0, 1, 0);
};

struct PointReference {
  std::string name;
  double illuminance_lux = 0.0;  // Y of direct + indirect.
  double standard_error_lux = 0.0;
  // From the point, spot and photometric lights, no noise (shadow rays).
  double direct_illuminance_lux = 0.0;
};

struct ReferenceResult {
  std::vector<SurfaceReference> surfaces;  // Parallel to Scene::surfaces.
  std::vector<PointReference> points;      // Parallel to the points traced.
  double emitted_flux_lm = 0.0;            // Scene::EmittedFluxLm().
  double absorbed_front_lm = 0.0;
  double absorbed_back_lm = 0.0;
  double escaped_lm = 0.0;    // Photons that left the scene.
  double lost_flux_lm = 0.0;  // Photons dropped at max_bounces.
  // Standard error of absorbed_front_lm / emitted (batch spread).
  double absorbed_fraction_standard_error = 0.0;
  int64_t photons = 0;
  int64_t bounces = 0;  // Surface interactions traced.
  int64_t dropped_photons = 0;
  int64_t point_paths = 0;  // Paths traced from calculation points.
  double time_s = 0.0;
};

// Validates the options and points (InvalidArgument naming the field or the
// point), builds the Embree scene and traces the photons and then the
// points' paths. Unavailable if Embree cannot start; FailedPrecondition if
// the scene emits nothing.
StatusOr<ReferenceResult> TraceReference(const Scene& scene, const LightTracerOptions& options,
                                         const std::vector<ReferencePoint>& points = {});

// Engine point values against the reference's: root mean square and largest
// relative error |r − t| / t over the points with t > 0, and the RMS of the
// reference's own relative standard error. `engine_lux` is parallel to
// reference.points.
struct PointComparison {
  double rms_relative = 0.0;
  double max_abs_relative = 0.0;
  std::string max_point;  // Name of the point with the largest error.
  double reference_standard_error_rms_relative = 0.0;
  int compared = 0;
};
StatusOr<PointComparison> ComparePointsWithReference(const ReferenceResult& reference,
                                                     const std::vector<double>& engine_lux);

// radiopt's per-surface mean illuminance against the reference, weighted by
// area: Σ A |r − t| / Σ A t (the "area-weighted relative L1 error") and the
// signed Σ A (r − t) / Σ A t. `engine_lux` is parallel to reference.surfaces.
struct ReferenceComparison {
  double l1_relative = 0.0;
  double signed_relative = 0.0;
  // The same metric for the reference's own noise: Σ A σ / Σ A t.
  double reference_standard_error_relative = 0.0;
};
StatusOr<ReferenceComparison> CompareWithReference(const ReferenceResult& reference,
                                                   const std::vector<double>& engine_lux);

}  // namespace radiopt

#endif  // RADIOPT_REFERENCE_LIGHT_TRACER_H_
