#include "radiopt/solve/direct_light.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/solve/internal/triangle_pieces.h"

namespace radiopt {

LightBeam LightBeam::FromLight(const Light& light) {
  LightBeam beam;
  beam.axis = light.direction;
  beam.exponent = light.exponent;
  return beam;
}

void DirectLightPattern::Compute(const Light& light, const std::vector<DirectLightSample>& samples,
                                 int receivers, const LightBeam& beam, bool want_axis,
                                 bool want_exponent) {
  lux_per_lm = Eigen::VectorXd::Zero(receivers);
  if (want_axis) d_axis = Eigen::MatrixXd::Zero(receivers, 3);
  if (want_exponent) d_exponent = Eigen::VectorXd::Zero(receivers);
  if (light.type == LightType::kPhotometric) {
    // The measured table per lumen, aimed along the axis; the aim's
    // gradient through the luminaire frame (scene.h).
    Light per_lumen = light;
    per_lumen.flux_lm = 1.0;
    per_lumen.direction = beam.axis;
    const Vec3 raw_axis = beam.axis * beam.axis_length;
    for (const DirectLightSample& sample : samples) {
      if (!want_axis) {
        lux_per_lm[sample.receiver] +=
            sample.geometry * per_lumen.IntensityTowardCd(sample.direction);
        continue;
      }
      Vec3 d_intensity;
      lux_per_lm[sample.receiver] +=
          sample.geometry *
          PhotometricIntensityAndAxisGradient(per_lumen, raw_axis, sample.direction, &d_intensity);
      d_axis.row(sample.receiver) += sample.geometry * d_intensity.transpose();
    }
    return;
  }
  const double n = beam.exponent;
  for (const DirectLightSample& sample : samples) {
    if (light.type == LightType::kPoint) {
      lux_per_lm[sample.receiver] += sample.geometry / (4.0 * kPi);
      continue;
    }
    const double c = beam.axis.dot(sample.direction);
    if (!(c > 0.0)) continue;
    // One log and one exp give c^n, its derivatives' log c and c^(n-1)
    // (three pows and a log were a tenth of an optimiser evaluation).
    const double log_c = std::log(c);
    const double c_n = std::exp(n * log_c);
    lux_per_lm[sample.receiver] += sample.geometry * (n + 1.0) / (2.0 * kPi) * c_n;
    if (want_exponent)
      d_exponent[sample.receiver] +=
          sample.geometry / (2.0 * kPi) * c_n * (1.0 + (n + 1.0) * log_c);
    if (want_axis && n > 0.0) {
      // ∂c/∂V for c = V·d/|V|: tangent to the sphere.
      const Vec3 dc = (sample.direction - c * beam.axis) / beam.axis_length;
      const double df_dc = (n + 1.0) / (2.0 * kPi) * n * (c_n / c);
      d_axis.row(sample.receiver) += sample.geometry * df_dc * dc.transpose();
    }
  }
}

namespace {

double SpotPieceAngle(double exponent) {
  // acos(2^(-1/n)): where cos^n θ has fallen to half; n <= 1 (and a flat
  // n = 0) are broad enough for the cap, which still resolves 1/r².
  const double cap = kPi / 3.0;
  if (!(exponent > 1.0)) return cap;
  return std::min(cap, std::acos(std::exp(-std::log(2.0) / exponent)));
}

}  // namespace

DirectLightQuadrature DirectLightQuadrature::ForLeaves(const Scene& scene,
                                                       const ElementForest& forest,
                                                       const TransportOperator& transport,
                                                       const RayCaster& caster,
                                                       int quadrature_points, int threads,
                                                       const std::vector<double>& spot_exponents) {
  DirectLightQuadrature q;
  const int n = transport.leaf_count();
  q.receivers_ = n;
  q.samples_.resize(scene.lights.size());
  const std::vector<TriangleQuadraturePoint>& rule = TriangleQuadrature(quadrature_points);
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const Light& light = scene.lights[l];
    const Vec3 p = light.position_m;
    const bool spot = light.type == LightType::kSpot;
    const bool exact_solid_angle = spot || light.type == LightType::kPoint;
    const double exponent =
        std::max(light.exponent, l < spot_exponents.size() ? spot_exponents[l] : 0.0);
    const double piece_angle = SpotPieceAngle(exponent);
    std::vector<std::vector<DirectLightSample>> per_leaf(n);
    std::vector<int64_t> rays(n, 0), pieces(n, 0), unresolved(n, 0);
    ParallelFor(
        n, threads,
        [&](int begin, int end) {
          std::vector<Segment> segments;
          std::vector<DirectLightSample> candidates;
          std::vector<bool> occluded;
          std::vector<std::pair<Triangle, int>> stack;
          for (int k = begin; k < end; ++k) {
            const Element& e = forest[transport.leaves()[k]];
            if (!(-e.unit_normal.dot(e.triangle.Centroid() - p) > 0.0)) continue;
            stack.assign(1, {e.triangle, 0});
            while (!stack.empty()) {
              const auto [piece, level] = stack.back();
              stack.pop_back();
              const bool wide =
                  spot &&
                  solve_internal::LongestEdgeM(piece) >
                      piece_angle * (solve_internal::ClosestPointOnTriangle(p, piece) - p).norm();
              if (wide && level < kMaxSpotPieceLevels) {
                for (int c = 0; c < 4; ++c)
                  stack.push_back({solve_internal::ChildTriangle(piece, c), level + 1});
                continue;
              }
              ++pieces[k];
              if (wide) ++unresolved[k];
              segments.clear();
              candidates.clear();
              double unshadowed = 0.0;
              const double area_share = piece.AreaM2() / e.area_m2;
              for (const TriangleQuadraturePoint& point : rule) {
                const Vec3 x = PointOnTriangle(piece, point.barycentric);
                const Vec3 d = x - p;
                const double r2 = d.squaredNorm();
                const double r = std::sqrt(r2);
                const double cos_receiver = -e.unit_normal.dot(d) / r;
                if (!(cos_receiver > 0.0)) continue;
                candidates.push_back({k, area_share * point.weight * cos_receiver / r2, d / r});
                unshadowed += candidates.back().geometry;
                segments.push_back(Segment{p, x, -1, e.input_triangle});
              }
              if (candidates.empty()) continue;
              caster.Occluded(segments, &occluded);
              rays[k] += static_cast<int64_t>(segments.size());
              // The piece's visible fraction of its exact solid angle.
              const double scale =
                  exact_solid_angle ? TriangleSolidAngle(p, piece) / (e.area_m2 * unshadowed) : 1.0;
              for (size_t i = 0; i < candidates.size(); ++i) {
                if (occluded[i]) continue;
                candidates[i].geometry *= scale;
                per_leaf[k].push_back(candidates[i]);
              }
            }
          }
        },
        /*min_chunk=*/32);
    for (int k = 0; k < n; ++k) {
      q.samples_[l].insert(q.samples_[l].end(), per_leaf[k].begin(), per_leaf[k].end());
      q.shadow_rays_ += rays[k];
      q.pieces_ += pieces[k];
      q.unresolved_pieces_ += unresolved[k];
    }
  }
  q.BuildRuns();
  return q;
}

DirectLightQuadrature DirectLightQuadrature::ForPoints(const Scene& scene, const RayCaster& caster,
                                                       const std::vector<Vec3>& positions_m,
                                                       const std::vector<Vec3>& normals,
                                                       double surface_offset_m, int threads) {
  DirectLightQuadrature q;
  const int n = static_cast<int>(positions_m.size());
  q.receivers_ = n;
  q.samples_.resize(scene.lights.size());
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    const Vec3 light_position = scene.lights[l].position_m;
    std::vector<DirectLightSample> per_point(n);
    std::vector<char> visible(n, 0), cast(n, 0);
    ParallelFor(
        n, threads,
        [&](int begin, int end) {
          std::vector<Segment> segment(1);
          std::vector<bool> occluded;
          for (int i = begin; i < end; ++i) {
            const Vec3 d = positions_m[i] - light_position;
            const double r2 = d.squaredNorm();
            const double r = std::sqrt(r2);
            const double cos_receiver = -normals[i].dot(d) / r;
            if (!(cos_receiver > 0.0)) continue;
            segment[0] =
                Segment{positions_m[i] + surface_offset_m * normals[i], light_position, -1, -1};
            caster.Occluded(segment, &occluded);
            cast[i] = 1;
            if (occluded[0]) continue;
            visible[i] = 1;
            per_point[i] = {i, cos_receiver / r2, d / r};
          }
        },
        /*min_chunk=*/16);
    for (int i = 0; i < n; ++i) {
      q.shadow_rays_ += cast[i];
      if (visible[i]) q.samples_[l].push_back(per_point[i]);
    }
  }
  q.BuildRuns();
  return q;
}

void DirectLightQuadrature::BuildRuns() {
  runs_.assign(samples_.size(), {});
  for (size_t l = 0; l < samples_.size(); ++l) {
    const std::vector<DirectLightSample>& samples = samples_[l];
    for (int begin = 0; begin < static_cast<int>(samples.size());) {
      SampleRun run;
      run.begin = begin;
      run.receiver = samples[begin].receiver;
      run.end = begin + 1;
      while (run.end < static_cast<int>(samples.size()) &&
             samples[run.end].receiver == run.receiver)
        ++run.end;
      Vec3 sum = Vec3::Zero();
      for (int i = run.begin; i < run.end; ++i) sum += samples[i].direction;
      if (sum.norm() > 1e-12) {
        run.centre = sum.normalized();
        // The sine from the cross product (accurate to rounding even for a
        // narrow cone, where 1 − cos² is not); cones of 84° and more are
        // never skipped.
        double sin_spread = 0.0, cos_spread = 1.0;
        for (int i = run.begin; i < run.end; ++i) {
          sin_spread = std::max(sin_spread, run.centre.cross(samples[i].direction).norm());
          cos_spread = std::min(cos_spread, run.centre.dot(samples[i].direction));
        }
        run.sin_spread = cos_spread > 0.1 ? sin_spread : 2.0;
      }
      runs_[l].push_back(run);
      begin = run.end;
    }
  }
}

bool DirectLightQuadrature::SampleRun::Behind(const Vec3& axis) const {
  // Every direction within the cone makes an angle of at least 90° with
  // the axis when the centre's does at least 90° + the cone's half-angle;
  // the margin keeps rounding on the side of evaluating.
  return axis.dot(centre) < -sin_spread - 1e-9;
}

int DirectLightQuadrature::RunsBehind(int light, const LightBeam& beam) const {
  int behind = 0;
  for (const SampleRun& run : runs_[light]) behind += run.Behind(beam.axis) ? 1 : 0;
  return behind;
}

void DirectLightQuadrature::Pattern(int light_index, const Light& light, const LightBeam& beam,
                                    bool want_axis, bool want_exponent, int threads,
                                    DirectLightPattern* pattern) const {
  const std::vector<DirectLightSample>& samples = samples_[light_index];
  if (light.type == LightType::kPhotometric) {
    pattern->Compute(light, samples, receivers_, beam, want_axis, want_exponent);
    return;
  }
  Eigen::VectorXd& lux = pattern->lux_per_lm;
  lux = Eigen::VectorXd::Zero(receivers_);
  if (want_axis) pattern->d_axis = Eigen::MatrixXd::Zero(receivers_, 3);
  if (want_exponent) pattern->d_exponent = Eigen::VectorXd::Zero(receivers_);
  const std::vector<SampleRun>& runs = runs_[light_index];
  const bool spot = light.type == LightType::kSpot;
  const double n = beam.exponent;
  const double norm = (n + 1.0) / (2.0 * kPi);
  const bool axis_terms = want_axis && n > 0.0;
  ParallelFor(
      static_cast<int>(runs.size()), threads,
      [&](int run_begin, int run_end) {
        for (int r = run_begin; r < run_end; ++r) {
          const SampleRun& run = runs[r];
          if (!spot) {
            double sum = 0.0;
            for (int i = run.begin; i < run.end; ++i) sum += samples[i].geometry;
            lux[run.receiver] += sum / (4.0 * kPi);
            continue;
          }
          if (run.Behind(beam.axis)) continue;
          double sum = 0.0, sum_exponent = 0.0;
          Vec3 sum_direction = Vec3::Zero();
          for (int i = run.begin; i < run.end; ++i) {
            const DirectLightSample& sample = samples[i];
            const double c = beam.axis.dot(sample.direction);
            if (!(c > 0.0)) continue;
            // One log and one exp give c^n and its derivatives' log c and
            // c^(n−1) (glibc's scalar ones beat Eigen's SSE2 packets here).
            const double log_c = std::log(c);
            const double g = sample.geometry * std::exp(n * log_c);
            sum += g;
            if (want_exponent) sum_exponent += g * (1.0 + (n + 1.0) * log_c);
            if (axis_terms) sum_direction += (g / c) * sample.direction;
          }
          lux[run.receiver] += norm * sum;
          if (want_exponent) pattern->d_exponent[run.receiver] += sum_exponent / (2.0 * kPi);
          if (axis_terms)
            // Σ g c^(n−1) (d − c V) n (n+1)/(2π) / |V|, with g c^(n−1) c = g c^n.
            pattern->d_axis.row(run.receiver) +=
                (norm * n / beam.axis_length) * (sum_direction - sum * beam.axis).transpose();
        }
      },
      /*min_chunk=*/64);
}

Eigen::MatrixX3d DirectLightQuadrature::Illuminance(const Scene& scene,
                                                    const std::vector<double>& flux_lm) const {
  Eigen::MatrixX3d lux = Eigen::MatrixX3d::Zero(receivers_, 3);
  DirectLightPattern pattern;
  for (size_t l = 0; l < samples_.size(); ++l) {
    const Light& light = scene.lights[l];
    Pattern(static_cast<int>(l), light, LightBeam::FromLight(light), false, false, /*threads=*/1,
            &pattern);
    for (int c = 0; c < 3; ++c) lux.col(c) += flux_lm[l] * light.color[c] * pattern.lux_per_lm;
  }
  return lux;
}

}  // namespace radiopt
