#include "radiopt/solve/dense_reference.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "radiopt/base/option_check.h"
#include "radiopt/base/parallel.h"
#include "radiopt/base/timing.h"
#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/form_factor.h"

namespace radiopt {
namespace {

// `t` split uniformly `levels` times at edge midpoints (ElementForest's split).
std::vector<Triangle> UniformSplit(const Triangle& t, int levels) {
  std::vector<Triangle> parts{t};
  for (int level = 0; level < levels; ++level) {
    std::vector<Triangle> next;
    next.reserve(parts.size() * 4);
    for (const Triangle& p : parts) {
      const Vec3 m01 = 0.5 * (p.p0 + p.p1), m12 = 0.5 * (p.p1 + p.p2), m20 = 0.5 * (p.p2 + p.p0);
      next.push_back({p.p0, m01, m20});
      next.push_back({m01, p.p1, m12});
      next.push_back({m20, m12, p.p2});
      next.push_back({m01, m12, m20});
    }
    parts = std::move(next);
  }
  return parts;
}

// Row-major, so each worker of the row-parallel fill writes contiguous memory.
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

Status DenseReferenceOptions::Validate() const {
  OptionCheck check("DenseReferenceOptions");
  check.InRange("subdivision_levels", subdivision_levels, 0, 10);
  check.InRange("quadrature_points", quadrature_points, 1, 12);
  check.InRange("light_sublevels", light_sublevels, 0, 6);
  check.AtLeast("visibility.samples", visibility.samples, 1);
  check.InRange("threads", threads, 1, 1024);
  check.AtLeast("max_leaves", static_cast<double>(max_leaves), 1);
  return check.ToStatus();
}

std::string DenseReferenceSummary::BriefReport() const {
  std::ostringstream os;
  os << leaves << " leaves: form factors " << form_factor_time_s << " s, visibility "
     << visibility_time_s << " s (" << visibility_tests << " rays), lights " << direct_time_s
     << " s, solve " << solve_time_s << " s, total " << total_time_s << " s, max row sum "
     << max_row_sum;
  return os.str();
}

StatusOr<DenseReferenceSolution> SolveDenseReference(const Scene& scene,
                                                     const DenseReferenceOptions& options,
                                                     DenseReferenceSummary* summary) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  RADIOPT_RETURN_IF_ERROR(ValidateScene(scene, "scene"));
  DenseReferenceSummary local;
  DenseReferenceSummary& s = summary ? *summary : local;
  s = DenseReferenceSummary();
  const auto total_start = std::chrono::steady_clock::now();

  // Refuse before allocating anything: the matrix is n² doubles.
  const int64_t leaf_count = static_cast<int64_t>(scene.TriangleCount())
                             << (2 * options.subdivision_levels);
  if (leaf_count > options.max_leaves) {
    std::ostringstream os;
    os << "DenseReferenceOptions.max_leaves = " << options.max_leaves << ": the scene's "
       << scene.TriangleCount()
       << " triangles at subdivision_levels = " << options.subdivision_levels << " give "
       << leaf_count << " leaves (the dense matrix needs about "
       << 16.0 * leaf_count * leaf_count / 1e9
       << " GB); lower subdivision_levels or raise max_leaves";
    return InvalidArgumentError(os.str());
  }

  const std::vector<Triangle> triangles = FlattenTriangles(scene);
  RADIOPT_ASSIGN_OR_RETURN(std::unique_ptr<RayCaster> caster, MakeEmbreeRayCaster(triangles));

  ElementForest forest(scene);
  for (int level = 0; level < options.subdivision_levels; ++level)
    for (int leaf : forest.Leaves()) forest.Subdivide(leaf);
  const std::vector<int> leaf_index = forest.Leaves();
  const int n = static_cast<int>(leaf_index.size());
  std::vector<const Element*> leaf(n);
  for (int i = 0; i < n; ++i) leaf[i] = &forest[leaf_index[i]];

  DenseReferenceSolution solution;
  solution.channels = IsGreyScene(scene) ? 1 : 3;
  solution.leaves.resize(n);
  solution.leaf_surface.resize(n);
  for (int i = 0; i < n; ++i) {
    solution.leaves[i] = leaf[i]->triangle;
    solution.leaf_surface[i] = leaf[i]->surface;
  }
  s.leaves = n;
  s.channels = solution.channels;

  // Unoccluded form factors. Pairs that do not face each other have F = 0
  // exactly (coplanar leaves of one surface among them), so they are skipped.
  auto start = std::chrono::steady_clock::now();
  RowMajorMatrix f = RowMajorMatrix::Zero(n, n);
  ParallelFor(n, options.threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const Element& r = *leaf[i];
      for (int j = 0; j < n; ++j) {
        const Element& t = *leaf[j];
        if (t.input_triangle == r.input_triangle) continue;
        if (!TrianglesFaceEachOther(r.triangle, t.triangle)) continue;
        f(i, j) = TriangleToTriangleFormFactor(r.triangle, r.unit_normal, t.triangle, t.unit_normal,
                                               options.quadrature_points);
      }
    }
  });
  s.form_factor_time_s = SecondsSince(start);

  // Visibility is symmetric bit for bit (visibility.h), so each unordered
  // pair is cast once, by the worker owning its smaller index; that worker
  // alone writes both (i, j) and (j, i), so writes never overlap.
  start = std::chrono::steady_clock::now();
  ParallelFor(n, options.threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const Element& a = *leaf[i];
      for (int j = i + 1; j < n; ++j) {
        if (f(i, j) == 0.0 && f(j, i) == 0.0) continue;
        const Element& b = *leaf[j];
        const double v = VisibilityFraction(*caster, a.triangle, a.input_triangle, b.triangle,
                                            b.input_triangle, options.visibility);
        f(i, j) *= v;
        f(j, i) *= v;
      }
    }
  });
  s.visibility_time_s = SecondsSince(start);
  s.max_row_sum = n > 0 ? f.rowwise().sum().maxCoeff() : 0.0;

  // Direct light: the receiver quadrature on each part of a finer split of
  // the leaf, one shadow ray per point (the light end is not moved; the
  // receiver's own input triangle is ignored).
  start = std::chrono::steady_clock::now();
  const std::vector<TriangleQuadraturePoint>& rule = TriangleQuadrature(options.quadrature_points);
  const double part_weight = 1.0 / static_cast<double>(1 << (2 * options.light_sublevels));
  solution.direct_irradiance = Eigen::MatrixX3d::Zero(n, 3);
  ParallelFor(n, options.threads, [&](int begin, int end) {
    std::vector<Segment> segments;
    std::vector<double> weighted_lux;
    std::vector<bool> occluded;
    for (int i = begin; i < end; ++i) {
      const Element& e = *leaf[i];
      if (scene.lights.empty()) break;
      const std::vector<Triangle> parts = UniformSplit(e.triangle, options.light_sublevels);
      for (const Light& light : scene.lights) {
        if (!(light.flux_lm > 0.0)) continue;
        segments.clear();
        weighted_lux.clear();
        for (const Triangle& part : parts) {
          for (const TriangleQuadraturePoint& q : rule) {
            const Vec3 x = PointOnTriangle(part, q.barycentric);
            const Vec3 d = light.position_m - x;
            const double r2 = d.squaredNorm();
            const double r = std::sqrt(r2);
            const double cos_receiver = e.unit_normal.dot(d) / r;
            if (!(cos_receiver > 0.0)) continue;
            const double lux = light.IntensityTowardCd(-d / r) * cos_receiver / r2;
            if (!(lux > 0.0)) continue;
            Segment seg;
            seg.from = light.position_m;
            seg.to = x;
            seg.ignore_b = e.input_triangle;
            segments.push_back(seg);
            weighted_lux.push_back(part_weight * q.weight * lux);
          }
        }
        if (segments.empty()) continue;
        caster->Occluded(segments, &occluded);
        double lux = 0.0;
        for (size_t k = 0; k < segments.size(); ++k)
          if (!occluded[k]) lux += weighted_lux[k];
        solution.direct_irradiance.row(i) += (lux * light.color).matrix().transpose();
      }
    }
  });
  s.direct_time_s = SecondsSince(start);
  s.visibility_tests = caster->segments_tested();

  // One in-place LU per distinct reflectance column: A = I - diag(ρ) F V
  // overwrites its own storage, so memory stays at two n × n matrices.
  start = std::chrono::steady_clock::now();
  solution.radiosity = Eigen::MatrixX3d::Zero(n, 3);
  solution.irradiance = Eigen::MatrixX3d::Zero(n, 3);
  Eigen::MatrixXd a(n, n);
  Eigen::VectorXd factored_rho;
  std::unique_ptr<Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>>> lu;
  for (int c = 0; c < solution.channels; ++c) {
    Eigen::VectorXd rho(n), rhs(n);
    for (int i = 0; i < n; ++i) {
      const Material& m = scene.materials[scene.surfaces[leaf[i]->surface].material];
      rho[i] = m.reflectance[c];
      rhs[i] = m.EmittedExitanceLmPerM2()[c] + rho[i] * solution.direct_irradiance(i, c);
    }
    if (!lu || rho != factored_rho) {
      a = -(rho.asDiagonal() * f);
      a.diagonal().array() += 1.0;
      lu.reset();  // The old factorisation refers to `a`'s storage.
      lu = std::make_unique<Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>>>(a);
      factored_rho = rho;
    }
    const Eigen::VectorXd b = lu->solve(rhs);
    if (!b.allFinite())
      return InternalError("dense radiosity solve produced non-finite values (channel " +
                           std::to_string(c) + "); is a closed enclosure fully reflective?");
    solution.radiosity.col(c) = b;
    solution.irradiance.col(c) = f * b + solution.direct_irradiance.col(c);
  }
  for (int c = solution.channels; c < 3; ++c) {
    solution.radiosity.col(c) = solution.radiosity.col(0);
    solution.irradiance.col(c) = solution.irradiance.col(0);
  }
  s.solve_time_s = SecondsSince(start);
  s.total_time_s = SecondsSince(total_start);
  return solution;
}

std::vector<SurfaceStatistics> DenseSurfaceStatistics(const Scene& scene,
                                                      const DenseReferenceSolution& solution) {
  Eigen::VectorXd area(solution.leaves.size());
  for (size_t k = 0; k < solution.leaves.size(); ++k) area[k] = solution.leaves[k].AreaM2();
  return SurfaceStatisticsFromLeaves(scene, solution.leaf_surface, area,
                                     solution.irradiance * LuminanceWeights().matrix(),
                                     solution.radiosity * LuminanceWeights().matrix());
}

double DenseAbsorbedFluxLm(const Scene& scene, const DenseReferenceSolution& solution) {
  double absorbed_lm = 0.0;
  for (size_t k = 0; k < solution.leaves.size(); ++k) {
    const Rgb rho = scene.materials[scene.surfaces[solution.leaf_surface[k]].material].reflectance;
    const Rgb h = solution.irradiance.row(k).transpose().array();
    absorbed_lm += solution.leaves[k].AreaM2() * Luminance((1.0 - rho) * h);
  }
  return absorbed_lm;
}

}  // namespace radiopt
