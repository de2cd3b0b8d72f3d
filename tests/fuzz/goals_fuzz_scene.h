// The fixed scene the goals fuzzer (and the regression test replaying its
// kept inputs, tests/hardening_tool_test.cc) parses goals.json against: a
// 6 m x 4 m x 3 m room with the default conference room's surface and light
// names (Floor, Ceiling, WallNorth/South/East/West, DeskTop, Television,
// TelevisionScreen, CeilingLight1..4 emitting, spots Spot1..3) and the
// analytic scenes' point light 'Bulb'. WallNorth is chromatic so that a
// reflectance bound can push one channel above 1. Metres, lm, cd/m².
//
// Thread safety: builds a new Scene per call; no shared state.
#ifndef RADIOPT_TESTS_FUZZ_GOALS_FUZZ_SCENE_H_
#define RADIOPT_TESTS_FUZZ_GOALS_FUZZ_SCENE_H_

#include <string>
#include <utility>

#include "radiopt/scene/scene.h"
#include "tests/fuzz/fuzz_checks.h"

namespace radiopt_fuzz {

// Every name the goals seed corpus uses. Aborts if the scene does not build
// (a programmer error: the scene is fixed).
inline radiopt::Scene GoalsFuzzScene() {
  radiopt::SceneBuilder b;
  const int grey = b.AddMaterial("Grey", radiopt::Rgb(0.5, 0.5, 0.5));
  // Chromatic, so that a reflectance bound can push one channel above 1.
  const int paint = b.AddMaterial("Paint", radiopt::Rgb(0.8, 0.6, 0.5));
  const int panel =
      b.AddMaterial("Panel", radiopt::Rgb(0.8, 0.8, 0.8), radiopt::Rgb(100, 100, 100));
  const int dark = b.AddMaterial("Dark", radiopt::Rgb(0.05, 0.05, 0.05));
  const double w = 6, h = 3, d = 4;
  b.AddQuad("Floor", grey, radiopt::Vec3(0, 0, 0), radiopt::Vec3(0, 0, d), radiopt::Vec3(w, 0, 0));
  b.AddQuad("Ceiling", grey, radiopt::Vec3(0, h, 0), radiopt::Vec3(w, 0, 0),
            radiopt::Vec3(0, 0, d));
  b.AddQuad("WallNorth", paint, radiopt::Vec3(0, 0, 0), radiopt::Vec3(w, 0, 0),
            radiopt::Vec3(0, h, 0));
  b.AddQuad("WallSouth", grey, radiopt::Vec3(0, 0, d), radiopt::Vec3(0, h, 0),
            radiopt::Vec3(w, 0, 0));
  b.AddQuad("WallWest", grey, radiopt::Vec3(0, 0, 0), radiopt::Vec3(0, h, 0),
            radiopt::Vec3(0, 0, d));
  b.AddQuad("WallEast", grey, radiopt::Vec3(w, 0, 0), radiopt::Vec3(0, 0, d),
            radiopt::Vec3(0, h, 0));
  b.AddQuad("DeskTop", grey, radiopt::Vec3(2, 0.75, 1.5), radiopt::Vec3(0, 0, 1),
            radiopt::Vec3(2, 0, 0));
  b.AddQuad("Television", dark, radiopt::Vec3(0.01, 1, 1.5), radiopt::Vec3(0, 1, 0),
            radiopt::Vec3(0, 0, 1));
  b.AddQuad("TelevisionScreen", dark, radiopt::Vec3(0.02, 1.1, 1.6), radiopt::Vec3(0, 0.8, 0),
            radiopt::Vec3(0, 0, 0.8));
  for (int i = 0; i < 4; ++i) {
    b.AddQuad("CeilingLight" + std::to_string(i + 1), panel,
              radiopt::Vec3(1 + 1.2 * i, h - 0.01, 1.5), radiopt::Vec3(0.6, 0, 0),
              radiopt::Vec3(0, 0, 0.6));
  }
  for (int i = 0; i < 3; ++i) {
    b.AddSpotLight("Spot" + std::to_string(i + 1), radiopt::Vec3(1.5 + 1.5 * i, h - 0.05, 2),
                   radiopt::Vec3(0, -1, 0), 10, 1000);
  }
  b.AddPointLight("Bulb", radiopt::Vec3(w / 2, h - 0.5, d / 2), 1500);
  radiopt::StatusOr<radiopt::Scene> scene = std::move(b).Build("goals fuzz scene");
  if (!scene.ok()) Fail(scene.status().ToString());
  return *std::move(scene);
}

}  // namespace radiopt_fuzz

#endif  // RADIOPT_TESTS_FUZZ_GOALS_FUZZ_SCENE_H_
