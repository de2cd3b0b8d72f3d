// Test kit: the six inward-facing faces of an axis-aligned box room with
// one corner at the origin, for solve/ tests that build closed rooms with
// SceneBuilder::AddQuad (each face as origin o and edges u, v with u × v
// pointing into the room). Not installed.
#ifndef RADIOPT_SOLVE_INTERNAL_TEST_BOX_H_
#define RADIOPT_SOLVE_INTERNAL_TEST_BOX_H_

#include <string>
#include <vector>

#include "radiopt/base/types.h"

namespace radiopt {

struct BoxFace {
  std::string name;  // Floor, Ceiling, WallX0, WallX1, WallZ0, WallZ1.
  Vec3 o, u, v;
};

inline std::vector<BoxFace> InwardBoxFaces(const Vec3& size) {
  const double x = size.x(), y = size.y(), z = size.z();
  return {{"Floor", Vec3(0, 0, 0), Vec3(0, 0, z), Vec3(x, 0, 0)},
          {"Ceiling", Vec3(0, y, 0), Vec3(x, 0, 0), Vec3(0, 0, z)},
          {"WallX0", Vec3(0, 0, 0), Vec3(0, y, 0), Vec3(0, 0, z)},
          {"WallX1", Vec3(x, 0, 0), Vec3(0, 0, z), Vec3(0, y, 0)},
          {"WallZ0", Vec3(0, 0, 0), Vec3(x, 0, 0), Vec3(0, y, 0)},
          {"WallZ1", Vec3(0, 0, z), Vec3(0, y, 0), Vec3(x, 0, 0)}};
}

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_INTERNAL_TEST_BOX_H_
