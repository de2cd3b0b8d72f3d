#include "radiopt/scene/coplanar_overlap.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>

namespace radiopt {
namespace {

using Polygon2 = std::vector<Eigen::Vector2d>;

double SignedArea(const Polygon2& p) {
  double twice = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

// Sutherland–Hodgman: `subject` clipped by the convex, counter-clockwise
// polygon `clip`.
Polygon2 Clip(Polygon2 subject, const Polygon2& clip) {
  for (size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const Eigen::Vector2d a = clip[e], b = clip[(e + 1) % clip.size()];
    const Eigen::Vector2d edge = b - a;
    auto inside = [&](const Eigen::Vector2d& p) {
      return edge.x() * (p.y() - a.y()) - edge.y() * (p.x() - a.x()) >= 0.0;
    };
    Polygon2 out;
    for (size_t i = 0; i < subject.size(); ++i) {
      const Eigen::Vector2d& p = subject[i];
      const Eigen::Vector2d& q = subject[(i + 1) % subject.size()];
      const bool p_in = inside(p), q_in = inside(q);
      if (p_in) out.push_back(p);
      if (p_in != q_in) {
        const Eigen::Vector2d d = q - p;
        const double denom = edge.x() * d.y() - edge.y() * d.x();
        if (denom != 0.0) {
          const double t = (edge.y() * (p.x() - a.x()) - edge.x() * (p.y() - a.y())) / denom;
          out.push_back(p + std::clamp(t, 0.0, 1.0) * d);
        }
      }
    }
    subject = std::move(out);
  }
  return subject;
}

// The pieces of convex `p` outside the convex counter-clockwise `cut`:
// p ∩ outside(e0), p ∩ inside(e0) ∩ outside(e1), ... (disjoint, exact).
std::vector<Polygon2> Subtract(const Polygon2& p, const Polygon2& cut) {
  std::vector<Polygon2> pieces;
  Polygon2 rest = p;
  for (size_t e = 0; e < cut.size() && rest.size() >= 3; ++e) {
    const Eigen::Vector2d a = cut[e], b = cut[(e + 1) % cut.size()];
    // Split `rest` by the line through a→b: `in` on its left (inside the
    // cut), `out` on its right.
    Polygon2 out, in;
    const Eigen::Vector2d edge = b - a;
    auto side = [&](const Eigen::Vector2d& q) {
      return edge.x() * (q.y() - a.y()) - edge.y() * (q.x() - a.x());
    };
    for (size_t i = 0; i < rest.size(); ++i) {
      const Eigen::Vector2d& q = rest[i];
      const Eigen::Vector2d& r = rest[(i + 1) % rest.size()];
      const double sq = side(q), sr = side(r);
      if (sq >= 0.0) in.push_back(q);
      if (sq <= 0.0) out.push_back(q);
      if ((sq > 0.0 && sr < 0.0) || (sq < 0.0 && sr > 0.0)) {
        const Eigen::Vector2d x = q + (sq / (sq - sr)) * (r - q);
        in.push_back(x);
        out.push_back(x);
      }
    }
    if (out.size() >= 3 && std::abs(SignedArea(out)) > 0.0) pieces.push_back(std::move(out));
    rest = std::move(in);
  }
  return pieces;
}

}  // namespace

double CoplanarOverlapAreaM2(const Triangle& a, const Triangle& b,
                             const CoplanarOverlapOptions& options) {
  const Vec3 na = a.ScaledNormal(), nb = b.ScaledNormal();
  const double la = na.norm(), lb = nb.norm();
  if (!(la > 0.0) || !(lb > 0.0)) return 0.0;
  const Vec3 ua = na / la, ub = nb / lb;
  if (ua.dot(ub) < std::cos(options.max_angle_rad)) return 0.0;
  // Bounding boxes apart (beyond the tolerance): no overlap, no clipping.
  const Vec3 lo_a = a.p0.cwiseMin(a.p1).cwiseMin(a.p2), hi_a = a.p0.cwiseMax(a.p1).cwiseMax(a.p2);
  const Vec3 lo_b = b.p0.cwiseMin(b.p1).cwiseMin(b.p2), hi_b = b.p0.cwiseMax(b.p1).cwiseMax(b.p2);
  if ((lo_a.array() > hi_b.array() + options.plane_tolerance_m).any() ||
      (lo_b.array() > hi_a.array() + options.plane_tolerance_m).any())
    return 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ua.dot(b.vertex(k) - a.p0)) > options.plane_tolerance_m) return 0.0;
    if (std::abs(ub.dot(a.vertex(k) - b.p0)) > options.plane_tolerance_m) return 0.0;
  }
  // Both into a's plane, in a frame where a's front is counter-clockwise.
  const Vec3 t = (a.p1 - a.p0).normalized();
  const Vec3 s = ua.cross(t);
  auto project = [&](const Vec3& p) {
    return Eigen::Vector2d((p - a.p0).dot(t), (p - a.p0).dot(s));
  };
  const Polygon2 pa = {project(a.p0), project(a.p1), project(a.p2)};
  Polygon2 pb = {project(b.p0), project(b.p1), project(b.p2)};
  if (SignedArea(pb) < 0.0) std::reverse(pb.begin(), pb.end());
  const Polygon2 common = Clip(pb, pa);
  return common.size() < 3 ? 0.0 : std::abs(SignedArea(common));
}

std::vector<CoplanarOverlap> FindCoplanarOverlaps(const Scene& scene,
                                                  const CoplanarOverlapOptions& options) {
  // Buckets by the plane's offset n·p, quantised well above the tolerance;
  // a bucket is searched with the next one, so that two planes within the
  // tolerance on either side of a step are still paired. The normals are
  // compared per pair (cheap), so no plane is missed for rounding.
  const double offset_step = std::max(1e-2, 10.0 * options.plane_tolerance_m);
  struct Entry {
    int surface, triangle;
  };
  std::map<long, std::vector<Entry>> buckets;
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    const std::vector<Triangle>& tris = scene.surfaces[s].triangles;
    for (size_t t = 0; t < tris.size(); ++t) {
      if (!(tris[t].AreaM2() > 0.0)) continue;
      const long key = std::lround(tris[t].Normal().dot(tris[t].p0) / offset_step);
      buckets[key].push_back({static_cast<int>(s), static_cast<int>(t)});
    }
  }
  std::map<std::pair<int, int>, CoplanarOverlap> pairs;
  auto visit = [&](const Entry& a, const Entry& b) {
    if (a.surface == b.surface) return;
    const Triangle& ta = scene.surfaces[a.surface].triangles[a.triangle];
    const Triangle& tb = scene.surfaces[b.surface].triangles[b.triangle];
    const double area = CoplanarOverlapAreaM2(ta, tb, options);
    if (!(area > 0.0)) return;
    CoplanarOverlap& o = pairs[{std::min(a.surface, b.surface), std::max(a.surface, b.surface)}];
    o.area_m2 += area;
    o.normal = ta.Normal();
  };
  // Within a bucket and its next one, pairs are found by sort and sweep
  // along the axis of their widest spread: a building's floors share one
  // plane, and all pairs of its thousands of triangles would take seconds.
  // Pairs whose boxes are apart by more than the tolerance cannot overlap
  // (CoplanarOverlapAreaM2 rejects them too), so none is missed.
  struct Swept {
    Entry entry;
    bool next_bucket;
    Vec3 lower, upper;
  };
  std::vector<Swept> swept;
  for (const auto& [key, entries] : buckets) {
    swept.clear();
    auto add = [&](const std::vector<Entry>& list, bool next_bucket) {
      for (const Entry& e : list) {
        const Triangle& t = scene.surfaces[e.surface].triangles[e.triangle];
        swept.push_back({e, next_bucket, t.p0.cwiseMin(t.p1).cwiseMin(t.p2),
                         t.p0.cwiseMax(t.p1).cwiseMax(t.p2)});
      }
    };
    add(entries, false);
    const auto next = buckets.find(key + 1);
    if (next != buckets.end()) add(next->second, true);
    Vec3 lower = swept[0].lower, upper = swept[0].upper;
    for (const Swept& w : swept) {
      lower = lower.cwiseMin(w.lower);
      upper = upper.cwiseMax(w.upper);
    }
    int axis = 0;
    (upper - lower).maxCoeff(&axis);
    std::stable_sort(swept.begin(), swept.end(), [axis](const Swept& x, const Swept& y) {
      return x.lower[axis] < y.lower[axis];
    });
    const double tolerance = options.plane_tolerance_m;
    for (size_t i = 0; i < swept.size(); ++i) {
      for (size_t j = i + 1; j < swept.size(); ++j) {
        const Swept &a = swept[i], &b = swept[j];
        if (b.lower[axis] > a.upper[axis] + tolerance) break;
        // Pairs within the next bucket are that bucket's own.
        if (a.next_bucket && b.next_bucket) continue;
        if ((a.lower.array() > b.upper.array() + tolerance).any() ||
            (b.lower.array() > a.upper.array() + tolerance).any())
          continue;
        // In the order of an all-pairs pass: this bucket's entry first,
        // else the one added first (the area is taken in the first's plane).
        const bool a_first = a.next_bucket != b.next_bucket
                                 ? !a.next_bucket
                                 : std::make_pair(a.entry.surface, a.entry.triangle) <
                                       std::make_pair(b.entry.surface, b.entry.triangle);
        if (a_first) {
          visit(a.entry, b.entry);
        } else {
          visit(b.entry, a.entry);
        }
      }
    }
  }
  std::vector<CoplanarOverlap> overlaps;
  for (auto& [key, o] : pairs) {
    if (o.area_m2 < options.min_area_m2) continue;
    const bool first_smaller =
        scene.surfaces[key.first].AreaM2() <= scene.surfaces[key.second].AreaM2();
    o.cover = first_smaller ? key.first : key.second;
    o.covered = first_smaller ? key.second : key.first;
    overlaps.push_back(o);
  }
  std::sort(
      overlaps.begin(), overlaps.end(),
      [](const CoplanarOverlap& x, const CoplanarOverlap& y) { return x.area_m2 > y.area_m2; });
  return overlaps;
}

std::vector<std::string> ClipCoplanarOverlaps(Scene* scene, const CoplanarOverlapOptions& options) {
  std::vector<std::string> notes;
  for (const CoplanarOverlap& o : FindCoplanarOverlaps(*scene, options)) {
    const std::string what = Describe(*scene, o);
    Surface& covered = scene->surfaces[o.covered];
    const Surface& cover = scene->surfaces[o.cover];
    if (covered.twin >= 0) {
      notes.push_back(what + "; not clipped ('" + covered.name +
                      "' is double-sided), so the "
                      "light reflected there is counted twice");
      continue;
    }
    std::vector<Triangle> kept;
    for (const Triangle& t : covered.triangles) {
      const Vec3 n = t.Normal();
      const Vec3 u = (t.p1 - t.p0).normalized();
      const Vec3 v = n.cross(u);
      auto to_plane = [&](const Vec3& p) {
        return Eigen::Vector2d((p - t.p0).dot(u), (p - t.p0).dot(v));
      };
      std::vector<Polygon2> pieces = {{to_plane(t.p0), to_plane(t.p1), to_plane(t.p2)}};
      bool cut = false;
      for (const Triangle& k : cover.triangles) {
        if (!(CoplanarOverlapAreaM2(t, k, options) > 0.0)) continue;
        Polygon2 hole = {to_plane(k.p0), to_plane(k.p1), to_plane(k.p2)};
        if (SignedArea(hole) < 0.0) std::reverse(hole.begin(), hole.end());
        std::vector<Polygon2> next;
        for (const Polygon2& piece : pieces)
          for (Polygon2& rest : Subtract(piece, hole)) next.push_back(std::move(rest));
        pieces = std::move(next);
        cut = true;
      }
      if (!cut) {
        kept.push_back(t);
        continue;
      }
      for (const Polygon2& piece : pieces) {
        for (size_t i = 1; i + 1 < piece.size(); ++i) {
          auto to_world = [&](const Eigen::Vector2d& q) {
            return Vec3(t.p0 + q.x() * u + q.y() * v);
          };
          const Triangle fan{to_world(piece[0]), to_world(piece[i]), to_world(piece[i + 1])};
          if (fan.AreaM2() > 1e-12) kept.push_back(fan);
        }
      }
    }
    if (kept.empty()) {
      notes.push_back(what + "; not clipped (nothing of '" + covered.name + "' would remain)");
      continue;
    }
    covered.triangles = std::move(kept);
    notes.push_back(what + "; that part of '" + covered.name +
                    "' is removed (it neither receives nor reflects)");
  }
  return notes;
}

std::string Describe(const Scene& scene, const CoplanarOverlap& overlap) {
  std::ostringstream os;
  os.precision(3);
  os << "'" << scene.surfaces[overlap.cover].name << "' lies in the plane of '"
     << scene.surfaces[overlap.covered].name << "' and covers " << overlap.area_m2 << " m² of it";
  return os.str();
}

}  // namespace radiopt
