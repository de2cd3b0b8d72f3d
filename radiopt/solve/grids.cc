#include "radiopt/solve/grids.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "radiopt/base/error_list.h"

namespace radiopt {
namespace {

using Vec2 = Eigen::Vector2d;
using Triangle2d = std::array<Vec2, 3>;

constexpr double kMaxGridPoints = 1e6;
// Walls as objective/ClassifySurfaces sees them: |n_y| <= 0.3.
constexpr double kWallMaxNormalY = 0.3;

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool InsideTriangle(const Triangle2d& t, const Vec2& p) {
  const double area = Cross(t[1] - t[0], t[2] - t[0]);
  if (area == 0.0) return false;
  const double sign = area > 0.0 ? 1.0 : -1.0;
  const double tolerance = -1e-12 * std::abs(area);
  for (int k = 0; k < 3; ++k) {
    if (sign * Cross(t[(k + 1) % 3] - t[k], p - t[k]) < tolerance) return false;
  }
  return true;
}

double DistanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// The outline of a set of triangles: the edges only one triangle has
// (shared edges matched by their exact end points, as meshes store them).
std::vector<std::pair<Vec2, Vec2>> OutlineEdges(const std::vector<Triangle2d>& triangles) {
  auto key = [](const Vec2& a, const Vec2& b) {
    std::array<double, 4> k = {a.x(), a.y(), b.x(), b.y()};
    if (std::make_pair(b.x(), b.y()) < std::make_pair(a.x(), a.y()))
      k = {b.x(), b.y(), a.x(), a.y()};
    return k;
  };
  std::map<std::array<double, 4>, std::pair<int, std::pair<Vec2, Vec2>>> edges;
  for (const Triangle2d& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      auto& entry = edges[key(t[k], t[(k + 1) % 3])];
      ++entry.first;
      entry.second = {t[k], t[(k + 1) % 3]};
    }
  }
  std::vector<std::pair<Vec2, Vec2>> outline;
  for (const auto& [k, entry] : edges)
    if (entry.first == 1) outline.push_back(entry.second);
  return outline;
}

std::string Where(const GridDefinition& d) {
  // Names are user text: escaped so that no message splits into lines.
  return (d.source.empty() ? std::string("grid") : d.source) + " '" +
         EscapeControlCharacters(d.name) + "'";
}

// Rasterises an area given as triangles in the plane's (s, t) coordinates.
Status Rasterise(const GridDefinition& definition, const std::vector<Triangle2d>& triangles,
                 const std::function<Vec3(const Vec2&)>& to_world,
                 const std::function<bool(const Vec2&)>& excluded, Grid* grid) {
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Triangle2d& t : triangles)
    for (const Vec2& v : t) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  const double border = definition.border_m;
  lo.array() += border;
  hi.array() -= border;
  const Vec2 size = hi - lo;
  if (!(size.x() > 0.0 && size.y() > 0.0)) {
    std::ostringstream os;
    os << Where(definition) << ": the area is " << size.x() + 2 * border << " x "
       << size.y() + 2 * border << " m; a border of " << border << " m leaves nothing";
    return InvalidArgumentError(os.str());
  }
  grid->max_cell_m =
      definition.spacing_m ? *definition.spacing_m : En12464MaxCellM(size.x(), size.y());
  grid->nx = GridCellCount(size.x(), grid->max_cell_m);
  grid->nz = GridCellCount(size.y(), grid->max_cell_m);
  if (static_cast<double>(grid->nx) * grid->nz > kMaxGridPoints) {
    std::ostringstream os;
    os << Where(definition) << ": " << grid->nx << " x " << grid->nz
       << " cells is more than 1e6; use a larger spacing_m";
    return InvalidArgumentError(os.str());
  }
  grid->spacing_u_m = size.x() / grid->nx;
  grid->spacing_v_m = size.y() / grid->nz;
  grid->origin_m = to_world(lo);
  const std::vector<std::pair<Vec2, Vec2>> outline = OutlineEdges(triangles);
  for (int iz = 0; iz < grid->nz; ++iz) {
    for (int ix = 0; ix < grid->nx; ++ix) {
      const Vec2 c = lo + Vec2((ix + 0.5) * grid->spacing_u_m, (iz + 0.5) * grid->spacing_v_m);
      bool inside = false;
      for (const Triangle2d& t : triangles) inside = inside || InsideTriangle(t, c);
      if (!inside) continue;
      bool clear = true;
      for (const auto& [a, b] : outline)
        clear = clear && DistanceToSegment(c, a, b) >= border * (1.0 - 1e-12);
      if (!clear) continue;
      if (excluded && excluded(c)) continue;
      CalculationPoint point;
      point.name = definition.name + "[" + std::to_string(ix) + "," + std::to_string(iz) + "]";
      point.position_m = to_world(c);
      point.normal = grid->normal;
      grid->points.push_back(point);
      grid->cell.push_back(ix + grid->nx * iz);
    }
  }
  if (grid->points.empty())
    return InvalidArgumentError(Where(definition) + ": no cell centre lies inside the area");
  grid->area_m2 = grid->points.size() * grid->spacing_u_m * grid->spacing_v_m;
  return OkStatus();
}

}  // namespace

const char* ToString(GridType type) {
  switch (type) {
    case GridType::kHorizontal:
      return "horizontal";
    case GridType::kVertical:
      return "vertical";
    case GridType::kSurface:
      return "surface";
  }
  return "unknown";
}

bool ParseGridType(const std::string& text, GridType* type) {
  for (GridType t : {GridType::kHorizontal, GridType::kVertical, GridType::kSurface}) {
    if (text == ToString(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

double En12464MaxCellM(double side_a_m, double side_b_m) {
  const double longer = std::max(side_a_m, side_b_m), shorter = std::min(side_a_m, side_b_m);
  const double d = longer >= 2.0 * shorter ? shorter : longer;
  return std::min(10.0, 0.2 * std::pow(5.0, std::log10(d)));
}

int GridCellCount(double side_m, double max_cell_m) {
  // Capped so that the cast stays defined for any finite (or infinite)
  // side; LayOutGrid rejects more than 1e6 cells anyway.
  const double cells = std::ceil(side_m / max_cell_m * (1.0 - 1e-9));
  return cells < 1.0 ? 1 : static_cast<int>(std::min(cells, 1e9));
}

StatusOr<Grid> LayOutGrid(const Scene& scene, const GridDefinition& definition) {
  if (definition.name.empty())
    return InvalidArgumentError(Where(definition) + ": a grid needs a name");
  if (definition.spacing_m &&
      !(*definition.spacing_m > 0.0 && std::isfinite(*definition.spacing_m)))
    return InvalidArgumentError(Where(definition) + ": spacing_m must be a finite number > 0");
  if (!(definition.border_m >= 0.0) || !std::isfinite(definition.border_m))
    return InvalidArgumentError(Where(definition) + ": border_m must be a finite number >= 0");
  Grid grid;
  grid.name = definition.name;
  grid.type = definition.type;
  grid.source = definition.source;
  std::vector<Triangle2d> triangles;
  if (definition.type == GridType::kHorizontal) {
    if (!std::isfinite(definition.height_m))
      return InvalidArgumentError(Where(definition) + ": height_m must be finite");
    if (definition.area_surface.empty()) {
      const Vec2 lo = definition.rectangle_min_xz, hi = definition.rectangle_max_xz;
      if (!lo.allFinite() || !hi.allFinite() || !(lo.x() < hi.x() && lo.y() < hi.y()))
        return InvalidArgumentError(Where(definition) +
                                    ": the rectangle needs finite min < max in x and in z");
      triangles.push_back({lo, Vec2(hi.x(), lo.y()), hi});
      triangles.push_back({lo, hi, Vec2(lo.x(), hi.y())});
    } else {
      const int s = scene.FindSurface(definition.area_surface);
      if (s < 0)
        return InvalidArgumentError(Where(definition) + ": no surface named '" +
                                    EscapeControlCharacters(definition.area_surface) +
                                    "' for the area");
      for (const Triangle& t : scene.surfaces[s].triangles) {
        const Triangle2d p = {Vec2(t.p0.x(), t.p0.z()), Vec2(t.p1.x(), t.p1.z()),
                              Vec2(t.p2.x(), t.p2.z())};
        if (Cross(p[1] - p[0], p[2] - p[0]) != 0.0) triangles.push_back(p);
      }
      if (triangles.empty())
        return InvalidArgumentError(Where(definition) + ": surface '" +
                                    EscapeControlCharacters(definition.area_surface) +
                                    "' has no extent seen from above");
    }
    const double h = definition.height_m;
    std::function<bool(const Vec2&)> excluded;
    if (definition.exclude_xz) {
      const auto [lo, hi] = *definition.exclude_xz;
      if (!lo.allFinite() || !hi.allFinite() || !(lo.x() < hi.x() && lo.y() < hi.y()))
        return InvalidArgumentError(
            Where(definition) + ": the excluded rectangle needs finite min < max in x and in z");
      excluded = [lo = lo, hi = hi](const Vec2& p) {
        return (p.array() > lo.array()).all() && (p.array() < hi.array()).all();
      };
    }
    RADIOPT_RETURN_IF_ERROR(Rasterise(
        definition, triangles, [h](const Vec2& p) { return Vec3(p.x(), h, p.y()); }, excluded,
        &grid));
    return grid;
  }
  const int s = scene.FindSurface(definition.surface);
  if (s < 0)
    return InvalidArgumentError(Where(definition) + ": no surface named '" +
                                EscapeControlCharacters(definition.surface) + "'");
  const Surface& surface = scene.surfaces[s];
  Vec3 n = Vec3::Zero();
  for (const Triangle& t : surface.triangles) n += t.ScaledNormal();
  if (!(n.norm() > 0.0))
    return InvalidArgumentError(Where(definition) + ": surface '" +
                                EscapeControlCharacters(surface.name) + "' has no area");
  n.normalize();
  const Vec3 anchor = surface.triangles.front().p0;
  double extent = 0.0;
  for (const Triangle& t : surface.triangles)
    for (int k = 0; k < 3; ++k) extent = std::max(extent, (t.vertex(k) - anchor).norm());
  for (const Triangle& t : surface.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(n.dot(t.vertex(k) - anchor)) > 1e-6 * (1.0 + extent))
        return InvalidArgumentError(Where(definition) + ": surface '" +
                                    EscapeControlCharacters(surface.name) +
                                    "' is not planar; a grid needs a flat surface");
    }
  }
  if (definition.type == GridType::kVertical && std::abs(n.y()) > kWallMaxNormalY)
    return InvalidArgumentError(Where(definition) + ": surface '" +
                                EscapeControlCharacters(surface.name) +
                                "' is not a wall (its normal is more than 17.5 degrees from "
                                "horizontal); use type \"surface\"");
  // u horizontal along the surface (x for floors and ceilings), v = n × u.
  Vec3 u = Vec3::UnitY().cross(n);
  u = u.norm() > 1e-6 ? u.normalized() : Vec3::UnitX();
  const Vec3 v = n.cross(u).normalized();
  grid.u_axis = u;
  grid.v_axis = v;
  grid.normal = n;
  for (const Triangle& t : surface.triangles) {
    Triangle2d p;
    for (int k = 0; k < 3; ++k) p[k] = Vec2(u.dot(t.vertex(k)), v.dot(t.vertex(k)));
    if (Cross(p[1] - p[0], p[2] - p[0]) != 0.0) triangles.push_back(p);
  }
  const Vec3 offset = n.dot(anchor) * n;
  RADIOPT_RETURN_IF_ERROR(Rasterise(
      definition, triangles, [&](const Vec2& p) { return offset + p.x() * u + p.y() * v; }, {},
      &grid));
  return grid;
}

GridStatistics ComputeGridStatistics(const std::vector<double>& illuminance_lux) {
  GridStatistics s;
  s.points = static_cast<int>(illuminance_lux.size());
  if (illuminance_lux.empty()) return s;
  double sum = 0.0;
  s.min_lux = std::numeric_limits<double>::infinity();
  s.max_lux = -s.min_lux;
  for (double e : illuminance_lux) {
    sum += e;
    s.min_lux = std::min(s.min_lux, e);
    s.max_lux = std::max(s.max_lux, e);
  }
  s.mean_lux = sum / illuminance_lux.size();
  s.u0 = s.mean_lux > 0.0 ? s.min_lux / s.mean_lux : 0.0;
  s.ud = s.max_lux > 0.0 ? s.min_lux / s.max_lux : 0.0;
  return s;
}

StatusOr<std::vector<GridResult>> EvaluateGrids(const RadiositySolution& solution,
                                                const std::vector<Grid>& grids,
                                                const CalculationPointOptions& options) {
  std::vector<GridResult> results;
  for (const Grid& grid : grids) {
    StatusOr<std::vector<PointIlluminance>> points =
        ComputePointIlluminance(solution, grid.points, options);
    if (!points.ok())
      return Status(points.status().code(),
                    "grid '" + grid.name + "': " + points.status().message());
    GridResult r;
    r.grid = grid;
    for (const PointIlluminance& p : *points) {
      r.illuminance_lux.push_back(p.illuminance_lux());
      r.direct_illuminance_lux.push_back(Luminance(p.direct_lux));
    }
    r.statistics = ComputeGridStatistics(r.illuminance_lux);
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace radiopt
