// Where the light of a solved scene goes (solve/): the energy check that
// every solve runs, so that a lit room at 0 lux always comes with a reason.
//
//   emitted = absorbed by front faces + absorbed by back faces + escaped
//
// * emitted: Σ emitting surfaces E·A + Σ lights Φ (lm, photometric Y).
// * absorbed by front faces: RadiositySolution::AbsorbedFluxLm(), Σ A (1-ρ) H
//   over the leaves (each side of a double-sided surface is a front).
// * absorbed by back faces: light that reaches the back of a one-sided
//   surface. radiopt's back faces are opaque and black, so this light is lost;
//   a large share means a mesh whose normals point away from where it is lit.
// * escaped: light that leaves an open scene.
// The last two are estimated by tracing `rays` rays from the solution's
// outgoing flux (every leaf's radiosity B·A, cosine-distributed over its
// front, and every light's Φ with its distribution), each carrying an equal
// share, to their first hit (a hit on the back of a double-sided surface's
// front is a hit on its coincident back side). Standard error of a share p
// of the outgoing flux: sqrt(p (1-p) / rays), below 0.2 % of it at the
// default 2^16 rays. Deterministic: a pure function of the solution and seed.
//
// Example:
//   EnergyBalance energy = ComputeEnergyBalance(*solution);
//   for (const std::string& w : SolveWarnings(*solution, summary, energy))
//     std::cerr << "warning: " << w << "\n";
//
// Thread safety: pure functions of their arguments.
#ifndef RADIOPT_SOLVE_ENERGY_BALANCE_H_
#define RADIOPT_SOLVE_ENERGY_BALANCE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct BackFaceFlux {
  int surface = -1;  // Index into Scene::surfaces (one-sided).
  double flux_lm = 0.0;
};

struct EnergyBalance {
  double emitted_lm = 0.0;
  double absorbed_front_lm = 0.0;
  double absorbed_back_lm = 0.0;  // Estimated (see above).
  double escaped_lm = 0.0;        // Estimated.
  int rays = 0;                   // 0: not estimated (the ray caster cannot).
  // One-sided surfaces whose back receives light, most first.
  std::vector<BackFaceFlux> back_faces;

  // absorbed_back_lm / emitted_lm (0 when nothing is emitted).
  double BackFraction() const;
  double EscapedFraction() const;
};

// Above this share of the emitted flux on back faces, SolveWarnings warns.
inline constexpr double kBackFaceWarningFraction = 0.05;

EnergyBalance ComputeEnergyBalance(const RadiositySolution& solution, int rays = 1 << 16,
                                   uint64_t seed = 1);

// Plain-language warnings about a result that is probably not what the
// user wants (one line each, no "warning:" prefix): first the scene's own
// (Scene::warnings: renamed nodes, ignored extensions), then a solve that did not
// converge; direct-light pieces a spot's beam could not resolve
// (RadiositySummary::unresolved_direct_light_pieces); more than kBackFaceWarningFraction of the
// emitted flux on back faces, naming the top surfaces; most of the light escaping; a scene that
// emits nothing.
std::vector<std::string> SolveWarnings(const RadiositySolution& solution,
                                       const RadiositySummary& summary,
                                       const EnergyBalance& energy);

}  // namespace radiopt

#endif  // RADIOPT_SOLVE_ENERGY_BALANCE_H_
