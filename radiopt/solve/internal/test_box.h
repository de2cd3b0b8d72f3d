// Test kit for solve/ tests that build closed rooms with SceneBuilder: the
// six inward-facing faces of an axis-aligned box with one corner at the
// origin (each face as origin o and edges u, v with u × v pointing into the
// room), the lamp box built from them, and the share of a light's flux that
// lands on a solution's leaves (all of it, in a closed room). Not installed.
#ifndef RADIOPT_SOLVE_INTERNAL_TEST_BOX_H_
#define RADIOPT_SOLVE_INTERNAL_TEST_BOX_H_

#include <string>
#include <vector>

#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/direct_light.h"
#include "radiopt/solve/radiosity.h"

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

// The closed 2 m lamp box: the five faces but the ceiling in `wall`, an
// emitting 0.5 m ceiling tile "Lamp" ([0.5, 1] × [0.5, 1] at y = 2) in
// `lamp`, and the rest of the ceiling around it in `wall`, so the box stays
// closed without a one-sided tile in front of another surface.
inline void AddLampBox(SceneBuilder* b, int wall, int lamp) {
  for (const BoxFace& f : InwardBoxFaces(Vec3(2, 2, 2)))
    if (f.name != "Ceiling") b->AddQuad(f.name, wall, f.o, f.u, f.v);
  b->AddQuad("Lamp", lamp, Vec3(0.5, 2, 0.5), Vec3(0.5, 0, 0), Vec3(0, 0, 0.5));
  std::vector<Triangle> ceiling;
  const double cuts[] = {0.0, 0.5, 1.0, 2.0};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (i == 1 && k == 1) continue;
      const Vec3 o(cuts[i], 2, cuts[k]);
      const Vec3 u(cuts[i + 1] - cuts[i], 0, 0), v(0, 0, cuts[k + 1] - cuts[k]);
      ceiling.push_back({o, o + u, o + u + v});
      ceiling.push_back({o, o + u + v, o + v});
    }
  }
  b->AddSurface("Ceiling", wall, ceiling);
}

// Σ_k A_k H_k per lumen of light `light` at `beam`, from `solution`'s own
// direct-light samples on its leaves.
inline double ReceivedFluxFraction(const RadiositySolution& solution, int light,
                                   const LightBeam& beam) {
  const TransportOperator& transport = solution.transport();
  DirectLightPattern pattern;
  pattern.Compute(solution.scene().lights[light], solution.direct_light().samples(light),
                  transport.leaf_count(), beam, false, false);
  double received = 0.0;
  for (int k = 0; k < transport.leaf_count(); ++k)
    received += solution.forest()[transport.leaves()[k]].area_m2 * pattern.lux_per_lm[k];
  return received;
}

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_INTERNAL_TEST_BOX_H_
