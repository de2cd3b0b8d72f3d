// Element trees over the scene's input triangles (hierarchy/).
//
// Hierarchical radiosity (Hanrahan, Salzman & Aupperle 1991) represents each
// input triangle by a tree of elements: the root is the triangle itself and
// an element splits 4 ways at its edge midpoints (three corner children and
// the central one, all with the parent's orientation and a quarter of its
// area). Links between elements of different trees carry the light; radiosity
// is gathered on every level and pushed to the leaves, then pulled back up as
// area-weighted means.
//
// Storage: one flat vector; children of an element are 4 consecutive
// entries created after their parent, so a forward loop visits parents
// before children (push) and a backward loop children before parents (pull).
//
// Thread safety: const access is safe from many threads; Subdivide is not.
#ifndef RADIOPT_HIERARCHY_ELEMENT_TREE_H_
#define RADIOPT_HIERARCHY_ELEMENT_TREE_H_

#include <array>
#include <vector>

#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

struct Element {
  Triangle triangle;
  Vec3 unit_normal = Vec3::Zero();
  double area_m2 = 0.0;
  int parent = -1;         // -1 for a root.
  int first_child = -1;    // -1 for a leaf; else children are first_child .. +3.
  int level = 0;           // 0 for a root.
  int input_triangle = 0;  // Id of the input triangle (RayCaster id).
  int surface = 0;         // Index of its Scene surface.

  bool is_leaf() const { return first_child < 0; }
};

class ElementForest {
 public:
  // One root per input triangle, in the order of FlattenTriangles(scene).
  explicit ElementForest(const Scene& scene);

  int size() const { return static_cast<int>(elements_.size()); }
  int root_count() const { return root_count_; }
  // Roots are elements 0 .. root_count() - 1.
  const Element& operator[](int i) const { return elements_[i]; }
  const std::vector<Element>& elements() const { return elements_; }

  // Splits leaf `i` into four children (no-op if it has them); returns the
  // index of the first child.
  int Subdivide(int i);

  int LeafCount() const;
  // Leaf indices in element order.
  std::vector<int> Leaves() const;
  // The root element of `i`'s tree.
  int RootOf(int i) const;

  // For each leaf, the leaves that share (part of) an edge with it in the same
  // surface: what a renderer needs to avoid cracks at T-junctions. Indexed
  // by element; empty for interior elements.
  std::vector<std::vector<int>> LeafNeighbours() const;

 private:
  std::vector<Element> elements_;
  int root_count_ = 0;
};

}  // namespace radiopt

#endif  // RADIOPT_HIERARCHY_ELEMENT_TREE_H_
