#include "radiopt/output/rasterizer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>

#include "radiopt/base/option_check.h"

namespace radiopt {
namespace {

// Vertices of one surface and plane that coincide to within the hash
// resolution share a value. The normal is part of the key so that a
// surface folded over an edge (a desk's top and side) keeps its crease.
struct VertexKey {
  int surface;
  int64_t p[3];
  int64_t n[3];
  bool operator==(const VertexKey& o) const {
    return surface == o.surface && p[0] == o.p[0] && p[1] == o.p[1] && p[2] == o.p[2] &&
           n[0] == o.n[0] && n[1] == o.n[1] && n[2] == o.n[2];
  }
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.surface) * 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < 3; ++i) {
      h ^= static_cast<uint64_t>(k.p[i]) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h ^= static_cast<uint64_t>(k.n[i]) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    }
    return static_cast<size_t>(h);
  }
};

constexpr double kPositionQuantumPerM = 1e6;  // 1 µm.
constexpr double kNormalQuantum = 1e3;

VertexKey KeyOf(const Element& e, const Vec3& p) {
  VertexKey k;
  k.surface = e.surface;
  for (int i = 0; i < 3; ++i) {
    k.p[i] = std::llround(p[i] * kPositionQuantumPerM);
    k.n[i] = std::llround(e.unit_normal[i] * kNormalQuantum);
  }
  return k;
}

struct Accumulator {
  Eigen::Array3d weighted_sum = Eigen::Array3d::Zero();
  double area_m2 = 0.0;
  Eigen::Array3d value() const {
    return area_m2 > 0.0 ? Eigen::Array3d(weighted_sum / area_m2) : weighted_sum;
  }
};

// c lies strictly inside segment ab: returns the parameter t in (0, 1), else -1.
double InteriorParameter(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0.0)) return -1.0;
  const double t = (c - a).dot(ab) / len2;
  if (t <= 1e-6 || t >= 1.0 - 1e-6) return -1.0;
  const double dist2 = (a + t * ab - c).squaredNorm();
  return dist2 <= 1e-14 * len2 ? t : -1.0;
}

struct ClipVertex {
  Vec3 cam;
  Eigen::Array3d value;
};

}  // namespace

Status RasterOptions::Validate() const {
  OptionCheck check("RasterOptions");
  check.InRange("width_px", width_px, 1, 16384);
  check.InRange("height_px", height_px, 1, 16384);
  check.FiniteGreater("near_plane_m", near_plane_m, 0);
  return check.ToStatus();
}

int RasterImage::CoveredPixelCount() const {
  return static_cast<int>(
      std::count_if(leaf_slot.begin(), leaf_slot.end(), [](int s) { return s >= 0; }));
}

Camera AutomaticCamera(const Scene& scene) {
  Eigen::AlignedBox3d box;
  for (const Surface& s : scene.surfaces)
    for (const Triangle& t : s.triangles)
      for (int k = 0; k < 3; ++k) box.extend(t.vertex(k));
  Camera camera;
  camera.name = "automatic";
  camera.source = "AutomaticCamera";
  camera.yfov_rad = 1.1;
  if (box.isEmpty()) return camera;
  const Vec3 lo = box.min(), hi = box.max(), extent = hi - lo;
  const Vec3 centre = box.center();
  const double eye_y = lo.y() + std::min(1.6, 0.8 * extent.y());
  camera.position_m = Vec3(lo.x() + 0.05 * extent.x(), eye_y, lo.z() + 0.05 * extent.z());
  Vec3 forward = centre - camera.position_m;
  if (!(forward.norm() > 1e-9)) forward = Vec3(0, 0, -1);
  forward.normalize();
  Vec3 up = Vec3(0, 1, 0) - forward.y() * forward;
  if (!(up.norm() > 1e-6)) up = Vec3(0, 0, -1) - forward.z() * forward;  // Looking straight down.
  camera.forward = forward;
  camera.up = up.normalized();
  return camera;
}

Eigen::MatrixX3d LeafLuminanceCdPerM2(const RadiositySolution& solution) {
  return solution.leaf_radiosity() / kPi;
}

LeafCornerSmoother::LeafCornerSmoother(const RadiositySolution& solution) {
  const ElementForest& forest = solution.forest();
  const std::vector<int>& leaves = solution.transport().leaves();
  std::unordered_map<VertexKey, int, VertexKeyHash> vertex_id;
  vertex_id.reserve(leaves.size() * 2);
  corner_vertex_.resize(leaves.size());
  leaf_area_m2_.resize(leaves.size());
  for (size_t s = 0; s < leaves.size(); ++s) {
    const Element& e = forest[leaves[s]];
    leaf_area_m2_[s] = e.area_m2;
    for (int k = 0; k < 3; ++k) {
      const auto inserted =
          vertex_id.emplace(KeyOf(e, e.triangle.vertex(k)), static_cast<int>(vertex_id.size()));
      corner_vertex_[s][k] = inserted.first->second;
    }
  }
  vertex_count_ = static_cast<int>(vertex_id.size());

  // T-junctions: a corner of leaf i inside an edge of neighbour j.
  struct Constraint {
    VertexKey vertex, a, b;
    double t, edge_length_m;
  };
  std::vector<Constraint> constraints;
  const std::vector<std::vector<int>> neighbours = forest.LeafNeighbours();
  for (int leaf : leaves) {
    const Element& ei = forest[leaf];
    for (int j : neighbours[leaf]) {
      const Element& ej = forest[j];
      if (ei.unit_normal.dot(ej.unit_normal) < 0.999) continue;
      for (int edge = 0; edge < 3; ++edge) {
        const Vec3& a = ej.triangle.vertex(edge);
        const Vec3& b = ej.triangle.vertex((edge + 1) % 3);
        for (int k = 0; k < 3; ++k) {
          const double t = InteriorParameter(a, b, ei.triangle.vertex(k));
          if (t < 0.0) continue;
          constraints.push_back(
              {KeyOf(ei, ei.triangle.vertex(k)), KeyOf(ej, a), KeyOf(ej, b), t, (b - a).norm()});
        }
      }
    }
  }
  // Longest edges first: their end points are final before the shorter
  // edges that hang off them read them. A vertex snaps once, to the first
  // (longest) edge it lies on.
  std::stable_sort(
      constraints.begin(), constraints.end(),
      [](const Constraint& x, const Constraint& y) { return x.edge_length_m > y.edge_length_m; });
  std::vector<bool> snapped(vertex_count_, false);
  for (const Constraint& c : constraints) {
    auto ia = vertex_id.find(c.a), ib = vertex_id.find(c.b), iv = vertex_id.find(c.vertex);
    if (ia == vertex_id.end() || ib == vertex_id.end() || iv == vertex_id.end()) continue;
    if (snapped[iv->second]) continue;
    snaps_.push_back({iv->second, ia->second, ib->second, c.t});
    snapped[iv->second] = true;
  }
}

LeafCornerValues LeafCornerSmoother::Apply(const Eigen::MatrixX3d& leaf_values) const {
  // A programmer error (the smoother belongs to another solution).
  assert(static_cast<size_t>(leaf_values.rows()) == corner_vertex_.size());
  std::vector<Eigen::Array3d> weighted_sum(vertex_count_, Eigen::Array3d::Zero());
  std::vector<double> area_m2(vertex_count_, 0.0);
  for (size_t s = 0; s < corner_vertex_.size(); ++s) {
    const Eigen::Array3d v = leaf_values.row(s).transpose().array();
    for (int k = 0; k < 3; ++k) {
      const int id = corner_vertex_[s][k];
      weighted_sum[id] += leaf_area_m2_[s] * v;
      area_m2[id] += leaf_area_m2_[s];
    }
  }
  std::vector<Eigen::Array3d> value(vertex_count_);
  for (int id = 0; id < vertex_count_; ++id)
    value[id] =
        area_m2[id] > 0.0 ? Eigen::Array3d(weighted_sum[id] / area_m2[id]) : weighted_sum[id];
  for (const Snap& snap : snaps_)
    value[snap.vertex] = (1.0 - snap.t) * value[snap.a] + snap.t * value[snap.b];
  LeafCornerValues corners(corner_vertex_.size());
  for (size_t s = 0; s < corner_vertex_.size(); ++s)
    for (int k = 0; k < 3; ++k) corners[s][k] = value[corner_vertex_[s][k]];
  return corners;
}

LeafCornerValues SmoothLeafCornerValues(const RadiositySolution& solution,
                                        const Eigen::MatrixX3d& leaf_values) {
  return LeafCornerSmoother(solution).Apply(leaf_values);
}

LeafCornerValues FlatLeafCornerValues(const Eigen::MatrixX3d& leaf_values) {
  LeafCornerValues corners(leaf_values.rows());
  for (Eigen::Index s = 0; s < leaf_values.rows(); ++s) {
    const Eigen::Array3d v = leaf_values.row(s).transpose().array();
    corners[s] = {v, v, v};
  }
  return corners;
}

StatusOr<RasterImage> RasterizeLeaves(const RadiositySolution& solution,
                                      const Eigen::MatrixX3d& leaf_values, const Camera& camera,
                                      const RasterOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  const size_t leaf_count = solution.transport().leaves().size();
  if (leaf_values.rows() != static_cast<Eigen::Index>(leaf_count))
    return InvalidArgumentError("RasterizeLeaves: " + std::to_string(leaf_values.rows()) +
                                " leaf values for " + std::to_string(leaf_count) + " leaves");
  return RasterizeCornerValues(solution,
                               options.smooth_shading
                                   ? SmoothLeafCornerValues(solution, leaf_values)
                                   : FlatLeafCornerValues(leaf_values),
                               camera, options);
}

StatusOr<RasterImage> RasterizeCornerValues(const RadiositySolution& solution,
                                            const LeafCornerValues& corners, const Camera& camera,
                                            const RasterOptions& options) {
  RADIOPT_RETURN_IF_ERROR(options.Validate());
  const std::vector<int>& leaves = solution.transport().leaves();
  if (corners.size() != leaves.size())
    return InvalidArgumentError("RasterizeCornerValues: " + std::to_string(corners.size()) +
                                " leaf corner triples for " + std::to_string(leaves.size()) +
                                " leaves");
  const std::string cam = "RasterizeLeaves: camera '" + camera.name + "'";
  if (!camera.position_m.allFinite() || !camera.forward.allFinite() || !camera.up.allFinite() ||
      std::abs(camera.forward.norm() - 1.0) > 1e-3 || std::abs(camera.up.norm() - 1.0) > 1e-3 ||
      std::abs(camera.forward.dot(camera.up)) > 1e-3)
    return InvalidArgumentError(cam + ": forward and up must be finite, unit and orthogonal");
  if (!(camera.yfov_rad > 0.0 && camera.yfov_rad < kPi))
    return InvalidArgumentError(cam + ": yfov_rad = " + std::to_string(camera.yfov_rad) +
                                " must be in (0, pi)");
  // Re-orthonormalise so that a frame within the tolerance is exact.
  const Vec3 forward = camera.forward.normalized();
  const Vec3 up = (camera.up - camera.up.dot(forward) * forward).normalized();
  const Vec3 right = forward.cross(up);
  const Vec3 eye = camera.position_m;

  const int w = options.width_px, h = options.height_px;
  const double tan_half = std::tan(0.5 * camera.yfov_rad);
  const double aspect = static_cast<double>(w) / h;
  const double near = options.near_plane_m;

  RasterImage image;
  image.width_px = w;
  image.height_px = h;
  image.value.assign(static_cast<size_t>(w) * h, Eigen::Array3f::Zero());
  image.leaf_slot.assign(static_cast<size_t>(w) * h, -1);
  image.depth_m.assign(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  std::vector<double> inv_z_buffer(static_cast<size_t>(w) * h, 0.0);

  const ElementForest& forest = solution.forest();
  std::vector<ClipVertex> polygon, clipped;
  for (size_t slot = 0; slot < leaves.size(); ++slot) {
    const Element& e = forest[leaves[slot]];
    const Triangle& tri = e.triangle;
    // One-sided: seen from behind or edge-on, the leaf is not drawn.
    if (e.unit_normal.dot(tri.p0 - eye) >= 0.0) continue;
    polygon.clear();
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = tri.vertex(k) - eye;
      polygon.push_back({Vec3(d.dot(right), d.dot(up), d.dot(forward)), corners[slot][k]});
    }
    // Sutherland-Hodgman against z >= near.
    clipped.clear();
    for (size_t k = 0; k < polygon.size(); ++k) {
      const ClipVertex& a = polygon[k];
      const ClipVertex& b = polygon[(k + 1) % polygon.size()];
      const bool a_in = a.cam.z() >= near, b_in = b.cam.z() >= near;
      if (a_in) clipped.push_back(a);
      if (a_in != b_in) {
        const double t = (near - a.cam.z()) / (b.cam.z() - a.cam.z());
        clipped.push_back({a.cam + t * (b.cam - a.cam), a.value + t * (b.value - a.value)});
      }
    }
    if (clipped.size() < 3) continue;

    struct Screen {
      double u, v, inv_z;
      Eigen::Array3d value_over_z;
    };
    std::vector<Screen> screen;
    screen.reserve(clipped.size());
    for (const ClipVertex& c : clipped) {
      const double inv_z = 1.0 / c.cam.z();
      screen.push_back({0.5 * w * (1.0 + c.cam.x() * inv_z / (tan_half * aspect)),
                        0.5 * h * (1.0 - c.cam.y() * inv_z / tan_half), inv_z, c.value * inv_z});
    }
    for (size_t f = 1; f + 1 < screen.size(); ++f) {
      const Screen* s[3] = {&screen[0], &screen[f], &screen[f + 1]};
      double area2 =
          (s[1]->u - s[0]->u) * (s[2]->v - s[0]->v) - (s[1]->v - s[0]->v) * (s[2]->u - s[0]->u);
      if (!(std::abs(area2) > 1e-12)) continue;
      const double sign = area2 > 0.0 ? 1.0 : -1.0;
      area2 = std::abs(area2);
      // Edge k is opposite vertex k; its inverse length turns the edge
      // function into a distance in pixels for the coverage tolerance.
      double inv_len[3];
      for (int k = 0; k < 3; ++k) {
        const Screen* a = s[(k + 1) % 3];
        const Screen* b = s[(k + 2) % 3];
        inv_len[k] = 1.0 / std::hypot(b->u - a->u, b->v - a->v);
      }
      constexpr double kCoverageTolerancePx = 1e-4;
      const double umin = std::min({s[0]->u, s[1]->u, s[2]->u});
      const double umax = std::max({s[0]->u, s[1]->u, s[2]->u});
      const double vmin = std::min({s[0]->v, s[1]->v, s[2]->v});
      const double vmax = std::max({s[0]->v, s[1]->v, s[2]->v});
      const int x0 = std::max(0, static_cast<int>(std::floor(umin - 0.5)));
      const int x1 = std::min(w - 1, static_cast<int>(std::ceil(umax - 0.5)));
      const int y0 = std::max(0, static_cast<int>(std::floor(vmin - 0.5)));
      const int y1 = std::min(h - 1, static_cast<int>(std::ceil(vmax - 0.5)));
      for (int y = y0; y <= y1; ++y) {
        const double pv = y + 0.5;
        for (int x = x0; x <= x1; ++x) {
          const double pu = x + 0.5;
          double bary[3];
          bool inside = true;
          for (int k = 0; k < 3 && inside; ++k) {
            const Screen* a = s[(k + 1) % 3];
            const Screen* b = s[(k + 2) % 3];
            const double edge = sign * ((b->u - a->u) * (pv - a->v) - (b->v - a->v) * (pu - a->u));
            inside = edge * inv_len[k] >= -kCoverageTolerancePx;
            bary[k] = edge / area2;
          }
          if (!inside) continue;
          const double inv_z =
              bary[0] * s[0]->inv_z + bary[1] * s[1]->inv_z + bary[2] * s[2]->inv_z;
          const int i = image.index(x, y);
          if (!(inv_z > inv_z_buffer[i])) continue;
          inv_z_buffer[i] = inv_z;
          const Eigen::Array3d v = (bary[0] * s[0]->value_over_z + bary[1] * s[1]->value_over_z +
                                    bary[2] * s[2]->value_over_z) /
                                   inv_z;
          image.value[i] = v.cast<float>();
          image.leaf_slot[i] = static_cast<int>(slot);
          image.depth_m[i] = static_cast<float>(1.0 / inv_z);
        }
      }
    }
  }
  return image;
}

}  // namespace radiopt
