#include "radiopt/solve/calculation_points.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/solve/direct_light.h"
#include "radiopt/solve/internal/triangle_pieces.h"

namespace radiopt {

Status CalculationPointOptions::Validate() const {
  OptionCheck check("CalculationPointOptions");
  check.FiniteGreater("threshold_relative", threshold_relative, 0);
  check.InRange("visibility_samples", visibility_samples, 1, 1024);
  check.FiniteAtLeast("surface_offset_m", surface_offset_m, 0);
  check.FiniteAtLeast("near_field_ratio", near_field_ratio, 0);
  check.InRange("near_field_levels", near_field_levels, 0, 8);
  check.InRange("threads", threads, 1, 1024);
  return check.ToStatus();
}

namespace {

Status ValidatePoints(const std::vector<CalculationPoint>& points,
                      const CalculationPointOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  for (size_t i = 0; i < points.size(); ++i) {
    const CalculationPoint& p = points[i];
    if (!p.position_m.allFinite() || !p.normal.allFinite() ||
        std::abs(p.normal.norm() - 1.0) > 1e-6) {
      std::ostringstream os;
      os << "calculation point " << i << " '" << p.name
         << "': position must be finite and normal a finite unit vector";
      return InvalidArgumentError(os.str());
    }
  }
  return OkStatus();
}

using solve_internal::ChildTriangle;
using solve_internal::ClosestPointOnTriangle;
using solve_internal::LongestEdgeM;

// What the walk over the element trees needs, shared by the points.
struct IndirectWalk {
  const ElementForest& forest;
  const RayCaster& caster;
  Eigen::MatrixX3d element_radiosity;  // RGB on every node (means of its leaves).
  double threshold_lux = 0.0;
  VisibilityOptions visibility;

  IndirectWalk(const RadiositySolution& solution, const CalculationPointOptions& options)
      : forest(solution.forest()), caster(solution.ray_caster()) {
    const Scene& scene = solution.scene();
    element_radiosity.resize(forest.size(), 3);
    for (int c = 0; c < 3; ++c)
      element_radiosity.col(c) =
          solution.transport().PullToElements(solution.leaf_radiosity().col(c));
    threshold_lux = options.threshold_relative * std::max(scene.EmittedFluxLm(), 1e-12) /
                    std::max(scene.TotalAreaM2(), 1e-12);
    visibility.samples = options.visibility_samples;
  }

  // Calls take(e, F V) for every element whose light point p takes whole:
  // an element is opened while F B_e exceeds the threshold.
  template <typename Take>
  void Walk(const CalculationPoint& p, const Vec3& x, std::vector<int>* stack, Take take) const {
    stack->clear();
    for (int r = 0; r < forest.root_count(); ++r) stack->push_back(r);
    while (!stack->empty()) {
      const int e = stack->back();
      stack->pop_back();
      const Element& el = forest[e];
      const double ff = PointToTriangleFormFactor(p.position_m, p.normal, el.triangle);
      if (!(ff > 0.0)) continue;
      if (!el.is_leaf() &&
          ff * Luminance(element_radiosity.row(e).transpose().array()) > threshold_lux) {
        for (int c = 0; c < 4; ++c) stack->push_back(el.first_child + c);
        continue;
      }
      take(e, ff * PointVisibilityFraction(caster, x, el.triangle, el.input_triangle, visibility));
    }
  }
};

// An element a point takes whole, with the weight its radiosity B_e gets.
struct Take {
  int element = -1;
  double weight = 0.0;
};

// A piece of a near element seen from one point: its key in the shared
// piece table and its F V from that point.
struct PieceView {
  uint64_t key = 0;
  double weight = 0.0;
};

struct NearTake {
  int element = -1;
  double unsplit_weight = 0.0;  // F V of the element whole (the fallback).
  std::vector<PieceView> pieces;
};

// Every point's takes, the near field's second gather folded into their
// weights (the header's "Near field"): the one computation behind both
// ComputePointIlluminance and ComputePointIndirectMap, so that the map
// reproduces the points exactly.
std::vector<std::vector<Take>> PointTakes(const RadiositySolution& solution,
                                          const std::vector<CalculationPoint>& points,
                                          const CalculationPointOptions& options,
                                          const IndirectWalk& walk) {
  const ElementForest& forest = solution.forest();
  const bool near_field = options.near_field_ratio > 0.0 && options.near_field_levels > 0;
  std::vector<std::vector<Take>> takes(points.size());
  std::vector<std::vector<NearTake>> near(points.size());
  ParallelFor(
      static_cast<int>(points.size()), options.threads,
      [&](int begin, int end) {
        std::vector<int> stack;
        for (int i = begin; i < end; ++i) {
          const CalculationPoint& p = points[i];
          const Vec3 x = p.position_m + options.surface_offset_m * p.normal;
          walk.Walk(p, x, &stack, [&](int e, double weight) {
            const Element& el = forest[e];
            const auto is_near = [&](const Triangle& t) {
              return LongestEdgeM(t) >
                     options.near_field_ratio * (ClosestPointOnTriangle(x, t) - x).norm();
            };
            if (!near_field || !is_near(el.triangle)) {
              takes[i].push_back({e, weight});
              return;
            }
            NearTake n{e, weight, {}};
            // Depth-first over the pieces; a piece's code is 1 followed by
            // two bits per level (its child indices).
            struct Piece {
              Triangle triangle;
              uint32_t code;
              int level;
            };
            std::vector<Piece> pieces = {{el.triangle, 1u, 0}};
            while (!pieces.empty()) {
              const Piece piece = pieces.back();
              pieces.pop_back();
              if (piece.level < options.near_field_levels && is_near(piece.triangle)) {
                for (int c = 0; c < 4; ++c)
                  pieces.push_back({ChildTriangle(piece.triangle, c),
                                    (piece.code << 2) | static_cast<uint32_t>(c), piece.level + 1});
                continue;
              }
              const double ff =
                  PointToTriangleFormFactor(p.position_m, p.normal, piece.triangle, el.unit_normal);
              if (!(ff > 0.0)) continue;
              const double v = PointVisibilityFraction(walk.caster, x, piece.triangle,
                                                       el.input_triangle, walk.visibility);
              if (ff * v > 0.0)
                n.pieces.push_back({(static_cast<uint64_t>(e) << 32) | piece.code, ff * v});
            }
            near[i].push_back(std::move(n));
          });
        }
      },
      /*min_chunk=*/1);
  if (!near_field) return takes;

  // The pieces' table, shared by the points that see the same piece.
  std::unordered_map<uint64_t, int> piece_index;
  std::vector<CalculationPoint> samples;
  std::vector<int> sample_surface;
  for (const auto& point_near : near) {
    for (const NearTake& n : point_near) {
      for (const PieceView& v : n.pieces) {
        if (piece_index.count(v.key)) continue;
        piece_index.emplace(v.key, static_cast<int>(samples.size()));
        const Element& el = forest[static_cast<int>(v.key >> 32)];
        Triangle t = el.triangle;
        const uint32_t code = static_cast<uint32_t>(v.key & 0xffffffffu);
        int levels = 0;
        while ((code >> (2 * (levels + 1))) != 0) ++levels;
        for (int l = levels - 1; l >= 0; --l) t = ChildTriangle(t, (code >> (2 * l)) & 3u);
        samples.push_back({"", t.Centroid(), el.unit_normal});
        sample_surface.push_back(el.surface);
      }
    }
  }
  if (samples.empty()) return takes;

  // Each piece's radiosity at its centre, B(y) = E + ρ H(y), with H(y) the
  // exact direct light and the walk's one-level gather from the leaves.
  const Scene& scene = solution.scene();
  const LightingParameters& parameters = solution.parameters();
  std::vector<Vec3> positions, normals;
  for (const CalculationPoint& s : samples) {
    positions.push_back(s.position_m);
    normals.push_back(s.normal);
  }
  const Eigen::MatrixX3d direct =
      DirectLightQuadrature::ForPoints(scene, walk.caster, positions, normals,
                                       options.surface_offset_m, options.threads)
          .Illuminance(scene, parameters.light_flux_lm);
  std::vector<double> sample_radiosity_y(samples.size(), 0.0);
  // The pieces' own gather opens elements 100x less finely: its error is
  // weighted by ρ and by the pieces' share of the point's light (on the
  // EN 12464-1 office's edge points a finer one changed nothing measurable;
  // bench/README.md) and it is most of the near field's cost.
  CalculationPointOptions second = options;
  second.threshold_relative *= 100.0;
  const IndirectWalk second_walk(solution, second);
  ParallelFor(
      static_cast<int>(samples.size()), options.threads,
      [&](int begin, int end) {
        std::vector<int> stack;
        for (int j = begin; j < end; ++j) {
          const CalculationPoint& s = samples[j];
          Rgb h = direct.row(j).transpose().array();
          second_walk.Walk(s, s.position_m + options.surface_offset_m * s.normal, &stack,
                           [&](int e, double weight) {
                             h += weight * walk.element_radiosity.row(e).transpose().array();
                           });
          const int surface = sample_surface[j];
          sample_radiosity_y[j] = Luminance(parameters.surface_exitance_lm_per_m2[surface] +
                                            parameters.surface_reflectance[surface] * h);
        }
      },
      /*min_chunk=*/1);

  // One factor per near element, on all channels (the map is one matrix for
  // every channel): the pieces' gathered radiosity over the element's mean.
  for (size_t i = 0; i < points.size(); ++i) {
    for (const NearTake& n : near[i]) {
      const double mean_y = Luminance(walk.element_radiosity.row(n.element).transpose().array());
      double gathered = 0.0;
      for (const PieceView& v : n.pieces)
        gathered += v.weight * sample_radiosity_y[piece_index.at(v.key)];
      takes[i].push_back({n.element, mean_y > 0.0 ? gathered / mean_y : n.unsplit_weight});
    }
  }
  return takes;
}

}  // namespace

StatusOr<std::vector<PointIlluminance>> ComputePointIlluminance(
    const RadiositySolution& solution, const std::vector<CalculationPoint>& points,
    const CalculationPointOptions& options) {
  RADIOPT_RETURN_IF_ERROR(ValidatePoints(points, options));
  const Scene& scene = solution.scene();
  const RayCaster& caster = solution.ray_caster();
  const IndirectWalk walk(solution, options);

  // Direct light: the kernel's quadrature, one sample per point and light.
  std::vector<Vec3> positions, normals;
  for (const CalculationPoint& p : points) {
    positions.push_back(p.position_m);
    normals.push_back(p.normal);
  }
  const Eigen::MatrixX3d direct =
      DirectLightQuadrature::ForPoints(scene, caster, positions, normals, options.surface_offset_m,
                                       options.threads)
          .Illuminance(scene, solution.parameters().light_flux_lm);

  const std::vector<std::vector<Take>> takes = PointTakes(solution, points, options, walk);
  std::vector<PointIlluminance> results(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    PointIlluminance& out = results[i];
    out.name = points[i].name;
    out.direct_lux = direct.row(i).transpose().array();
    for (const Take& t : takes[i])
      out.indirect_lux += t.weight * walk.element_radiosity.row(t.element).transpose().array();
  }
  return results;
}

StatusOr<Eigen::SparseMatrix<double, Eigen::RowMajor>> ComputePointIndirectMap(
    const RadiositySolution& solution, const std::vector<CalculationPoint>& points,
    const CalculationPointOptions& options) {
  RADIOPT_RETURN_IF_ERROR(ValidatePoints(points, options));
  const IndirectWalk walk(solution, options);
  const ElementForest& forest = solution.forest();
  const TransportOperator& transport = solution.transport();
  const std::vector<std::vector<Take>> takes = PointTakes(solution, points, options, walk);
  std::vector<Eigen::Triplet<double>> all;
  std::vector<int> below;
  for (size_t i = 0; i < points.size(); ++i) {
    for (const Take& t : takes[i]) {
      below.assign(1, t.element);
      while (!below.empty()) {
        const int k = below.back();
        below.pop_back();
        const Element& el = forest[k];
        if (!el.is_leaf()) {
          for (int c = 0; c < 4; ++c) below.push_back(el.first_child + c);
          continue;
        }
        all.emplace_back(static_cast<int>(i), transport.leaf_slot(k),
                         t.weight * el.area_m2 / forest[t.element].area_m2);
      }
    }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> map(static_cast<Eigen::Index>(points.size()),
                                                   transport.leaf_count());
  map.setFromTriplets(all.begin(), all.end());
  return map;
}

}  // namespace radiopt
