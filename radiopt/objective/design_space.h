// The design vector: which scene parameters the optimiser may change, and
// how they map to a vector of O(1) numbers (objective/).
//
// Kawai, Painter & Cohen (1993) let a designer free any light's output,
// any surface's reflectance and any spot light's aim and beam width. Each
// free scalar — a surface's luminous exitance E (lm/m²), its luminous
// reflectance r, a light's flux Φ (lm), a spot's exponent n — takes one entry
// u ∈ [0, 1] of the design vector with
//     physical value = lower + u (upper - lower),
// so every entry is O(1) whatever its unit. A spot's direction takes three
// entries: a unit vector, kept on the sphere by the optimiser's manifold.
//
// Colour: a surface keeps its chromaticity. Its exitance is E × c / Y(c) and
// its reflectance r × c / Y(c), with c its initial colour (white if black),
// so E and r are photometric (Y) values. A reflectance bound may not let any
// channel exceed 1.
//
// Example:
//   std::vector<VariableSpec> specs = {
//       {VariableKind::kFlux, scene.FindLight("Spot1"), 0.0, 5000.0},
//       {VariableKind::kDirection, scene.FindLight("Spot1")}};
//   StatusOr<DesignSpace> space = DesignSpace::Create(scene, specs);
//   Eigen::VectorXd x = space->InitialPoint();
//
// Thread safety: immutable after Create.
#ifndef RADIOPT_OBJECTIVE_DESIGN_SPACE_H_
#define RADIOPT_OBJECTIVE_DESIGN_SPACE_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/scene/scene.h"

namespace radiopt {

enum class VariableKind { kEmission, kReflectance, kFlux, kDirection, kExponent };
const char* ToString(VariableKind kind);
// Parses "emission", "reflectance", "flux", "direction", "exponent".
bool ParseVariableKind(const std::string& text, VariableKind* kind);

struct VariableSpec {
  VariableKind kind = VariableKind::kFlux;
  // Surface index (emission, reflectance) or light index (flux, direction,
  // exponent) in the Scene.
  int target = -1;
  // Physical bounds, lower < upper (ignored for directions): lm/m², 1, lm, 1.
  double lower = 0.0;
  double upper = 1.0;
};

class DesignSpace {
 public:
  // InvalidArgument naming the variable (index, kind, target) for: a target
  // out of range, direction/exponent on a light that is not a spot, the same
  // parameter freed twice, lower >= upper, negative lower bounds, a
  // reflectance bound outside (0, 1) or one that lets a channel exceed 1.
  // Initial values are clamped to at least 1e-6 of the range inside their
  // bounds (InitialPoint), so that a barrier is finite at the start.
  static StatusOr<DesignSpace> Create(const Scene& scene, std::vector<VariableSpec> variables);

  int size() const { return size_; }  // Entries of the design vector.
  const std::vector<VariableSpec>& variables() const { return variables_; }
  int offset(int v) const { return offsets_[v]; }  // First entry of variable v.
  int block_size(int v) const;                     // 1, or 3 for a direction.
  // Variable and the physical scale (upper - lower; 1 for directions) of
  // each design-vector entry.
  int variable_of_entry(int j) const { return entry_variable_[j]; }
  double entry_scale(int j) const;
  // True when every variable is an emission or a flux: the lighting is then
  // affine in the design vector (no re-solve needed after set-up).
  bool IsLinear() const;

  // The scene's current values, clamped into the bounds.
  Eigen::VectorXd InitialPoint() const { return initial_; }
  // Physical value of scalar variable v / unit direction of variable v at x.
  double Physical(const double* x, int v) const;
  Vec3 Direction(const double* x, int v) const;
  // Scalars within [0, 1] and directions finite and non-zero.
  bool IsFeasible(const double* x) const;
  // Projects x onto the feasible set (scalars into [0, 1], directions
  // normalised).
  void Project(double* x) const;

  // The scene with the parameters at x written in (materials are split so
  // that a freed surface has a material of its own).
  Scene Apply(const double* x) const;
  // Per-channel colour factors: exitance/reflectance of surface s per unit
  // photometric value (c / Y(c)).
  const Rgb& EmissionChroma(int surface) const { return emission_chroma_[surface]; }
  const Rgb& ReflectanceChroma(int surface) const { return reflectance_chroma_[surface]; }
  // "flux of light 'Spot1'" for messages and reports.
  std::string Describe(int v) const;
  const Scene& scene() const { return scene_; }

 private:
  Scene scene_;
  std::vector<VariableSpec> variables_;
  std::vector<int> offsets_;
  std::vector<int> entry_variable_;
  std::vector<Rgb> emission_chroma_, reflectance_chroma_;
  Eigen::VectorXd initial_;
  int size_ = 0;
};

}  // namespace radiopt

#endif  // RADIOPT_OBJECTIVE_DESIGN_SPACE_H_
