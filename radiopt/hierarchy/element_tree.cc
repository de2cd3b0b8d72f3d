#include "radiopt/hierarchy/element_tree.h"

#include <algorithm>
#include <cmath>

namespace radiopt {

namespace {

Element MakeElement(const Triangle& t, int parent, int level, int input_triangle, int surface) {
  Element e;
  e.triangle = t;
  const Vec3 n = t.ScaledNormal();
  e.area_m2 = 0.5 * n.norm();
  e.unit_normal = n / n.norm();
  e.parent = parent;
  e.level = level;
  e.input_triangle = input_triangle;
  e.surface = surface;
  return e;
}

}  // namespace

ElementForest::ElementForest(const Scene& scene) {
  elements_.reserve(scene.TriangleCount() * 4);
  int id = 0;
  for (size_t s = 0; s < scene.surfaces.size(); ++s) {
    for (const Triangle& t : scene.surfaces[s].triangles) {
      elements_.push_back(MakeElement(t, -1, 0, id++, static_cast<int>(s)));
    }
  }
  root_count_ = id;
}

int ElementForest::Subdivide(int i) {
  if (elements_[i].first_child >= 0) return elements_[i].first_child;
  const Element parent = elements_[i];
  const Triangle& t = parent.triangle;
  const Vec3 m01 = 0.5 * (t.p0 + t.p1), m12 = 0.5 * (t.p1 + t.p2), m20 = 0.5 * (t.p2 + t.p0);
  const Triangle children[4] = {
      {t.p0, m01, m20}, {m01, t.p1, m12}, {m20, m12, t.p2}, {m01, m12, m20}};
  const int first = size();
  for (const Triangle& c : children) {
    Element e = MakeElement(c, i, parent.level + 1, parent.input_triangle, parent.surface);
    // Exact quarters of the parent: keeps areas consistent for pull/push.
    e.area_m2 = parent.area_m2 / 4.0;
    e.unit_normal = parent.unit_normal;
    elements_.push_back(e);
  }
  elements_[i].first_child = first;
  return first;
}

int ElementForest::LeafCount() const {
  int n = 0;
  for (const Element& e : elements_) n += e.is_leaf() ? 1 : 0;
  return n;
}

std::vector<int> ElementForest::Leaves() const {
  std::vector<int> leaves;
  for (int i = 0; i < size(); ++i)
    if (elements_[i].is_leaf()) leaves.push_back(i);
  return leaves;
}

int ElementForest::RootOf(int i) const {
  while (elements_[i].parent >= 0) i = elements_[i].parent;
  return i;
}

namespace {

// Whether segment [a0, a1] and [b0, b1] lie on one line and overlap in more
// than a point (relative tolerance `tol`).
bool EdgesOverlap(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, double tol) {
  const Vec3 d = a1 - a0;
  const double len2 = d.squaredNorm();
  if (len2 <= 0.0) return false;
  auto off_line = [&](const Vec3& p) { return (p - a0).cross(d).norm() / std::sqrt(len2); };
  const double scale = std::sqrt(len2);
  if (off_line(b0) > tol * scale || off_line(b1) > tol * scale) return false;
  double t0 = (b0 - a0).dot(d) / len2, t1 = (b1 - a0).dot(d) / len2;
  if (t0 > t1) std::swap(t0, t1);
  return std::min(1.0, t1) - std::max(0.0, t0) > tol;
}

}  // namespace

std::vector<std::vector<int>> ElementForest::LeafNeighbours() const {
  std::vector<std::vector<int>> neighbours(elements_.size());
  // Leaves grouped by surface, then a sort-and-sweep along x over padded
  // bounding boxes, so only nearby pairs have their edges compared.
  std::vector<std::vector<int>> by_surface;
  for (int i = 0; i < size(); ++i) {
    if (!elements_[i].is_leaf()) continue;
    const int s = elements_[i].surface;
    if (static_cast<int>(by_surface.size()) <= s) by_surface.resize(s + 1);
    by_surface[s].push_back(i);
  }
  constexpr double kTol = 1e-7;
  for (const std::vector<int>& group : by_surface) {
    std::vector<std::pair<Eigen::AlignedBox3d, int>> boxes;
    boxes.reserve(group.size());
    for (int i : group) {
      Eigen::AlignedBox3d box;
      for (int k = 0; k < 3; ++k) box.extend(elements_[i].triangle.vertex(k));
      const double pad = kTol * (box.max() - box.min()).norm();
      box.min().array() -= pad;
      box.max().array() += pad;
      boxes.emplace_back(box, i);
    }
    std::sort(boxes.begin(), boxes.end(),
              [](const auto& a, const auto& b) { return a.first.min().x() < b.first.min().x(); });
    for (size_t a = 0; a < boxes.size(); ++a) {
      for (size_t b = a + 1;
           b < boxes.size() && boxes[b].first.min().x() <= boxes[a].first.max().x(); ++b) {
        if (!boxes[a].first.intersects(boxes[b].first)) continue;
        const Triangle& ta = elements_[boxes[a].second].triangle;
        const Triangle& tb = elements_[boxes[b].second].triangle;
        bool shared = false;
        for (int ea = 0; ea < 3 && !shared; ++ea)
          for (int eb = 0; eb < 3 && !shared; ++eb)
            shared = EdgesOverlap(ta.vertex(ea), ta.vertex((ea + 1) % 3), tb.vertex(eb),
                                  tb.vertex((eb + 1) % 3), kTol);
        if (shared) {
          neighbours[boxes[a].second].push_back(boxes[b].second);
          neighbours[boxes[b].second].push_back(boxes[a].second);
        }
      }
    }
  }
  return neighbours;
}

}  // namespace radiopt
