// Reading goals.json: what the designer wants from the optimiser (optimize/).
//
// goals.json says which scene parameters are free (with their bounds), which
// objective terms to minimise with which signed weights (Kawai, Painter &
// Cohen 1993, §4: energy, brightness, non-uniformity, peripheral lighting and
// the impressions "clear", "pleasant", "private" built from them), the design
// goals on surface groups ("at least 500 lx on the desk") and the solver's
// settings. ParseGoals resolves every name against the Scene and checks
// every bound, so that what it returns can go straight into
// DesignSpace::Create, ConstraintTerm::Create and Optimize. The objective
// minimised is
//   f(x) = Σ_t W_t f_t(x) + Σ_g weight_g penalty_g(x) + barrier_weight f_barrier(x)
// (formulas in docs/design.md "Objective library" and objective_terms.h).
//
// Schema (every key is optional unless marked REQUIRED; unknown keys are
// errors):
//
//   {
//     "description": "free text, ignored",
//     "variables": [                                           REQUIRED, >= 1
//       {"surface": "<surface name>",                          (mesh node name)
//        "emission":    {"min": 0, "max": 20000},              lm/m², >= 0
//        "reflectance": {"min": 0.05, "max": 0.9}},            luminous, in (0, 1)
//       {"light": "<light name>",                              (light node name)
//        "flux":     {"min": 0, "max": 5000},                  lm, >= 0
//        "direction": true,                                    spot lights only
//        "exponent": {"min": 1, "max": 200}}                   cos^n exponent, >= 0; spots only
//     ],
//     "objective": {"energy": 0, "brightness": 0, "non_uniform": 0,
//                   "peripheral": 0, "clear": 0, "pleasant": 0, "private": 0},
//     "impressions": {"clear": {"brightness": 1, "non_uniform": 1, "peripheral": 0.2}},
//     "classes": {"<surface name>": "wall" | "horizontal" | "other"},
//     "constraints": [
//       {"surfaces": ["DeskTop"],                              REQUIRED, >= 1 name
//        "quantity": "illuminance" | "radiosity",              default "illuminance"
//        "aggregate": "mean" | "each" | "min" | "max",         default "mean"
//        "equal": 500,  or  "min": 300 and/or "max": 750,      lux or lm/m², >= 0
//        "weight": 1,                                          >= 0, default 1
//        "penalty": "quadratic" | "quartic",                   default "quadratic"
//        "label": "desk"}                                      default generated
//     ],
//     "grids": [{"name": "Task", "type": "horizontal", "height_m": 0.75,   see solve/grids_file.h
//                "rectangle": {"min": [1, 1], "max": [2.6, 1.8]}}],
//     "power_density": {"weight": 0.01, "floor": "Office_floor"},     or "area_m2": 17.3
//     "solver": {"max_iterations": 200, "max_time_s": 600, "barrier_weight": 1e-4,
//                "barrier_final_weight": 1e-8, "barrier_reduction": 0.01,
//                "adaptation": "fixed" | "varying", "function_tolerance": 1e-6,
//                "gradient_tolerance": 1e-8, "parameter_tolerance": 1e-10}
//   }
//
// Variables. Each entry names one target, a surface (by Surface::name) or a
// light (by Light::name), and frees one or more of its parameters; a
// parameter may be freed only once in the file. The photometric values are
// those of DesignSpace (design_space.h): a surface's emission is its
// luminous exitance E (Y, lm/m²) and its reflectance its luminous
// reflectance r (Y); both keep the surface's chromaticity, so a reflectance
// bound r_max must also keep every channel r_max c_k / Y(c) <= 1 (c the
// surface's current reflectance colour). A light's flux is Φ in lumens, a
// spot's direction a unit vector (`true` frees it, `false` is allowed and
// frees nothing), its exponent the n of I(θ) = Φ (n+1)/(2π) cos^n θ. Bounds:
// "min" defaults to 0 for emission, flux and exponent, "max" is required for
// them; reflectance defaults to [0.05, 0.9] and both bounds must lie strictly
// inside (0, 1); always min < max. Initial values come from the scene
// (clamped into the bounds by DesignSpace).
//
// Objective. A signed weight W_t per term (default 0: the term is not
// evaluated); positive minimises the term as objective_terms.h defines it
// (positive "brightness" makes the room brighter, positive "energy" saves
// energy). "energy" is in lm (or W for lights with a luminous efficacy), the
// pattern terms in brils, so an energy weight is typically ~1e-4 of the
// others.
//
// Impressions. Overrides of the coefficients c_b, c_n, c_p of
//   f_impression = c_b f_brightness − c_n f_non_uniform + c_p f_peripheral
// per impression ("clear", "pleasant", "private"); a coefficient not given
// keeps the objective stage's default (DefaultImpression).
//
// Classes. Override the automatic wall / horizontal / other classification
// (ClassifySurfaces, by surface normal) of named surfaces.
//
// Constraints. A design goal on the union of the named surfaces: its
// area-weighted mean, each element, or its (smooth) min or max of
// illuminance (lux) or radiosity (lm/m²) held equal to `equal`, or within
// [min, max] (either side may be omitted; min <= max), as a penalty of the
// given weight (ConstraintTerm). At least one of equal/min/max is required;
// equal excludes min and max.
//
// Grids. EN 12464-1 calculation grids (solve/grids.h), laid out on the
// scene when the file is read. A constraints entry with "grid" instead of
// "surfaces" is a goal on a grid's points (objective/grid_terms.h):
//   {"grid": "Task", "quantity": "maintained_mean" | "mean" | "uniformity",
//    "min": 500, "max": ..., "maintenance_factor": 0.8,   (means; required
//    for maintained_mean, default 1 for mean), "weight": 1, "label": "task"}
// Uniformity targets U0 = Emin/Ē in [0, 1] through a smooth minimum that
// never exceeds the true one; walls and ceilings take "mean" goals on grids
// of type "vertical" / "surface".
//
// Power density. The installed power of all lights (each light's
// luminous_efficacy_lm_per_w, at its current flux) per m² of `floor`
// (a surface's area) or of `area_m2`, minimised with `weight` (W/m² is
// O(10), so 0.01 weighs it like a 10 % miss of a goal).
//
// Solver. max_iterations (integer >= 0), max_time_s (> 0), the three Ceres
// tolerances (> 0) as in OptimizerOptions (same defaults); barrier_weight
// (>= 0, default 1e-4) weights the BarrierTerm in the first stage of the
// barrier continuation, barrier_final_weight (>= 0, default 1e-8) in the
// last, barrier_reduction (in (0, 1), default 0.01) is the factor between
// stages (OptimizerOptions); adaptation "fixed"
// (default) or "varying" selects whether brightness derivatives include the
// chain rule through the adaptation level (BrightnessOptions).
//
// Errors. Every problem is collected and the parse fails once, with
// InvalidArgument and one line per problem naming the file and the key path:
//   goals.json: variables[2].light: no light named 'Spot9' (lights: Spot1, Spot2, Spot3)
//   goals.json: variables[0].flux.min: 6000 must be less than max 5000
//   goals.json: solver.max_iterations: must be an integer (got string "200")
// It is also an error when nothing is to be minimised (every weight 0 and no
// constraints). A missing file is NotFound.
//
// Example:
//   StatusOr<Scene> scene = ReadGltfScene("testdata/default/conference_room.gltf");
//   StatusOr<Goals> goals = ReadGoalsFile("testdata/goals/default.json", *scene);
//   if (!goals.ok()) { std::cerr << goals.status().message() << "\n"; return 1; }
//   StatusOr<DesignSpace> space = DesignSpace::Create(*scene, goals->variables);
//
// Thread safety: no shared state; concurrent calls are safe. The Scene is
// only read, and only during the call.
#ifndef RADIOPT_OPTIMIZE_GOALS_H_
#define RADIOPT_OPTIMIZE_GOALS_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/objective/grid_terms.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/grids.h"

namespace radiopt {

// The objective term names goals.json accepts under "objective", in the
// order they are reported.
inline constexpr const char* kGoalObjectiveTerms[] = {
    "energy", "brightness", "non_uniform", "peripheral", "clear", "pleasant", "private"};
// The impressions goals.json accepts under "impressions".
inline constexpr const char* kGoalImpressions[] = {"clear", "pleasant", "private"};

// Coefficients of one impression given in goals.json; absent ones keep the
// objective stage's defaults.
struct ImpressionOverride {
  std::optional<double> brightness;   // c_b
  std::optional<double> non_uniform;  // c_n
  std::optional<double> peripheral;   // c_p

  // `defaults` with the given coefficients replaced.
  ImpressionCoefficients Apply(ImpressionCoefficients defaults) const {
    if (brightness) defaults.brightness = *brightness;
    if (non_uniform) defaults.non_uniform = *non_uniform;
    if (peripheral) defaults.peripheral = *peripheral;
    return defaults;
  }
};

// One design goal, resolved: `spec` is ready for ConstraintTerm::Create.
struct ConstraintGoal {
  ConstraintSpec spec;
  std::vector<std::string> surface_names;  // As given, parallel to spec.surfaces.
  // The file's "label", else generated: "DeskTop illuminance mean >= 150",
  // "A+B radiosity each in [10, 20]", "DeskTop illuminance max == 500".
  std::string label;
  std::string source;  // "goals.json: constraints[0]".
};

// A goal on a grid: `spec` is ready for GridGoalTerm::Create once its
// first_receiver is set (BuildDesignProblem stacks the grids' points).
struct GridGoal {
  GridGoalSpec spec;
  int grid = -1;       // Index into Goals::grids.
  std::string label;   // The file's "label", else GridGoalTerm's name.
  std::string source;  // "goals.json: constraints[3]".
};

struct PowerDensityGoal {
  double weight = 0.0;
  double area_m2 = 0.0;
  std::string area_source;  // "surface 'Office_floor'" or "area_m2".
};

struct Goals {
  // Free parameters in file order (an entry freeing several parameters
  // gives several specs, in the order emission, reflectance, flux,
  // direction, exponent); bounds are physical (lm/m², 1, lm, -, 1).
  std::vector<VariableSpec> variables;
  // Parallel to `variables`: "goals.json: variables[2].flux".
  std::vector<std::string> variable_sources;
  // Every name of kGoalObjectiveTerms with its signed weight (0 = unused).
  std::map<std::string, double> objective_weights;
  // Per impression name (only those given in the file).
  std::map<std::string, ImpressionOverride> impressions;
  // Surface index -> class, only for the surfaces the file names.
  std::map<int, SurfaceClass> classes;
  std::vector<ConstraintGoal> constraints;
  // Iterations, time and tolerances; `callback` and `cancel` are left empty.
  OptimizerOptions optimizer;
  // Weight of the BarrierTerm, >= 0.
  double barrier_weight = 1e-4;
  // BrightnessOptions::adaptation_varies ("adaptation": "varying").
  bool adaptation_varies = false;
  // Calculation grids, laid out on the scene, and the goals on them.
  std::vector<Grid> grids;
  std::vector<GridGoal> grid_goals;
  std::optional<PowerDensityGoal> power_density;

  // Weight of an objective term (0 for names it does not know).
  double ObjectiveWeight(const std::string& term) const {
    const auto it = objective_weights.find(term);
    return it == objective_weights.end() ? 0.0 : it->second;
  }
};

// Reads and parses goals.json at `path` (messages are prefixed with the
// path). NotFound if the file cannot be read, else as ParseGoals.
StatusOr<Goals> ReadGoalsFile(const std::string& path, const Scene& scene);

// Parses goals JSON text; `context` (usually the file name) prefixes every
// message. InvalidArgument listing every problem, one per line.
StatusOr<Goals> ParseGoals(const std::string& text, const std::string& context, const Scene& scene);

}  // namespace radiopt

#endif  // RADIOPT_OPTIMIZE_GOALS_H_
