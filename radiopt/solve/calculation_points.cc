#include "radiopt/solve/calculation_points.h"

#include <cmath>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/solve/direct_light.h"

namespace radiopt {

Status CalculationPointOptions::Validate() const {
  OptionCheck check("CalculationPointOptions");
  check.FiniteGreater("threshold_relative", threshold_relative, 0);
  check.InRange("visibility_samples", visibility_samples, 1, 1024);
  check.FiniteAtLeast("surface_offset_m", surface_offset_m, 0);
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

  std::vector<PointIlluminance> results(points.size());
  ParallelFor(
      static_cast<int>(points.size()), options.threads,
      [&](int begin, int end) {
        std::vector<int> stack;
        for (int i = begin; i < end; ++i) {
          const CalculationPoint& p = points[i];
          const Vec3 x = p.position_m + options.surface_offset_m * p.normal;
          PointIlluminance& out = results[i];
          out.name = p.name;
          out.direct_lux = direct.row(i).transpose().array();
          walk.Walk(p, x, &stack, [&](int e, double weight) {
            out.indirect_lux += weight * walk.element_radiosity.row(e).transpose().array();
          });
        }
      },
      /*min_chunk=*/1);
  return results;
}

StatusOr<Eigen::SparseMatrix<double, Eigen::RowMajor>> ComputePointIndirectMap(
    const RadiositySolution& solution, const std::vector<CalculationPoint>& points,
    const CalculationPointOptions& options) {
  RADIOPT_RETURN_IF_ERROR(ValidatePoints(points, options));
  const IndirectWalk walk(solution, options);
  const ElementForest& forest = solution.forest();
  const TransportOperator& transport = solution.transport();
  std::vector<std::vector<Eigen::Triplet<double>>> rows(points.size());
  ParallelFor(
      static_cast<int>(points.size()), options.threads,
      [&](int begin, int end) {
        std::vector<int> stack, below;
        for (int i = begin; i < end; ++i) {
          const CalculationPoint& p = points[i];
          walk.Walk(p, p.position_m + options.surface_offset_m * p.normal, &stack,
                    [&](int e, double weight) {
                      below.assign(1, e);
                      while (!below.empty()) {
                        const int k = below.back();
                        below.pop_back();
                        const Element& el = forest[k];
                        if (!el.is_leaf()) {
                          for (int c = 0; c < 4; ++c) below.push_back(el.first_child + c);
                          continue;
                        }
                        rows[i].emplace_back(i, transport.leaf_slot(k),
                                             weight * el.area_m2 / forest[e].area_m2);
                      }
                    });
        }
      },
      /*min_chunk=*/1);
  std::vector<Eigen::Triplet<double>> all;
  for (const auto& row : rows) all.insert(all.end(), row.begin(), row.end());
  Eigen::SparseMatrix<double, Eigen::RowMajor> map(static_cast<Eigen::Index>(points.size()),
                                                   transport.leaf_count());
  map.setFromTriplets(all.begin(), all.end());
  return map;
}

}  // namespace radiopt
