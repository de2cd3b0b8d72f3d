#include "radiopt/optimize/goals.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "radiopt/base/error_list.h"
#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/json_parse.h"
#include "radiopt/solve/grids_file.h"

namespace radiopt {
namespace {

using nlohmann::json;

// Lists of names in messages stop here: a SPLASH-2 scene has 300 surfaces.
constexpr size_t kMaxListedNames = 24;

// Defaults of bounds not given in a variables entry (see the header).
constexpr double kDefaultReflectanceMin = 0.05;
constexpr double kDefaultReflectanceMax = 0.9;

std::string Key(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// What a value is, for "must be a number (got string "200")".
std::string Describe(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return std::string("boolean ") + (j.get<bool>() ? "true" : "false");
    case json::value_t::string:
      return "string " + j.dump();
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "number " + j.dump();
  }
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < kMaxListedNames; ++i)
    out += (i ? ", " : "") + names[i];
  if (names.size() > kMaxListedNames) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

std::string JoinNames(std::initializer_list<const char*> names) {
  std::vector<std::string> v(names.begin(), names.end());
  return JoinNames(v);
}

// Levenshtein distance, for "did you mean" on mistyped names.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// "; did you mean 'DeskTop'?" when one name is close, else "". It goes at
// the end of a message so that the message's fixed part stays a prefix.
std::string Suggestion(const std::string& given, const std::vector<std::string>& names) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, given.size() / 4) + 1;
  for (const std::string& name : names) {
    const size_t d = EditDistance(given, name);
    if (d < best_distance) {
      best_distance = d;
      best = name;
    }
  }
  return best.empty() ? "" : "; did you mean '" + best + "'?";
}

// The objective stage's enum spellings (objective_terms.h ToString); kept
// here as tables so that parsing needs only that header.
const std::pair<const char*, SurfaceClass> kClasses[] = {{"wall", SurfaceClass::kWall},
                                                         {"horizontal", SurfaceClass::kHorizontal},
                                                         {"other", SurfaceClass::kOther}};
const std::pair<const char*, ConstraintQuantity> kQuantities[] = {
    {"illuminance", ConstraintQuantity::kIlluminance},
    {"radiosity", ConstraintQuantity::kRadiosity}};
const std::pair<const char*, ConstraintAggregate> kAggregates[] = {
    {"mean", ConstraintAggregate::kMean},
    {"each", ConstraintAggregate::kEach},
    {"min", ConstraintAggregate::kMin},
    {"max", ConstraintAggregate::kMax}};
const std::pair<const char*, PenaltyKind> kPenalties[] = {{"quadratic", PenaltyKind::kQuadratic},
                                                          {"quartic", PenaltyKind::kQuartic}};

class GoalsParser {
 public:
  GoalsParser(std::string context, const Scene& scene)
      : context_(std::move(context)), scene_(scene), errors_(context_) {
    for (const Surface& s : scene.surfaces) surface_names_.push_back(s.name);
    for (const Light& l : scene.lights) light_names_.push_back(l.name);
  }

  StatusOr<Goals> Parse(const std::string& text) {
    StatusOr<json> parsed = ParseJson<json>(text, context_);
    if (!parsed.ok()) return parsed.status();
    json root = std::move(parsed).value();
    if (!root.is_object()) {
      errors_.AddFileLevel("the top level must be a JSON object (got " + Describe(root) + ")");
      return errors_.ToStatus();
    }
    CheckKeys(root, "",
              {"description", "variables", "objective", "impressions", "classes", "constraints",
               "solver", "grids", "power_density"});
    for (const char* term : kGoalObjectiveTerms) goals_.objective_weights[term] = 0.0;

    if (root.contains("description") && !root["description"].is_string())
      Error("description", "must be a string (got " + Describe(root["description"]) + ")");
    if (!root.contains("variables")) {
      Error("variables", "is required: an array of the parameters to free");
    } else {
      ParseVariables(root["variables"]);
    }
    if (root.contains("objective")) ParseObjective(root["objective"]);
    if (root.contains("impressions")) ParseImpressions(root["impressions"]);
    if (root.contains("classes")) ParseClasses(root["classes"]);
    if (root.contains("grids")) ParseGridsKey(root["grids"]);
    if (root.contains("power_density")) ParsePowerDensity(root["power_density"]);
    if (root.contains("constraints")) ParseConstraints(root["constraints"]);
    if (root.contains("solver")) ParseSolver(root["solver"]);

    if (errors_.empty()) {
      bool any = !goals_.constraints.empty() || !goals_.grid_goals.empty() ||
                 goals_.power_density.has_value();
      for (const auto& [term, weight] : goals_.objective_weights) any |= weight != 0.0;
      if (!any)
        errors_.AddFileLevel(
            "nothing to minimise: every objective weight is 0 and there are no constraints");
    }
    if (!errors_.empty()) return errors_.ToStatus();
    return std::move(goals_);
  }

 private:
  void Error(const std::string& path, const std::string& what) {
    // Keys are user text: a key like "e\nergy" must not split the message
    // into lines that do not name the file (found by the goals fuzzer).
    errors_.Add(path, what);
  }

  // Reports every key of `object` not in `known`; true if there was none.
  bool CheckKeys(const json& object, const std::string& path,
                 std::initializer_list<const char*> known) {
    bool ok = true;
    for (auto it = object.begin(); it != object.end(); ++it) {
      bool found = false;
      for (const char* k : known) found |= it.key() == k;
      if (!found) {
        std::vector<std::string> names(known.begin(), known.end());
        Error(Key(path, it.key()),
              "unknown key (known keys: " + JoinNames(known) + ")" + Suggestion(it.key(), names));
        ok = false;
      }
    }
    return ok;
  }

  bool ExpectObject(const json& j, const std::string& path) {
    if (j.is_object()) return true;
    Error(path, "must be a JSON object (got " + Describe(j) + ")");
    return false;
  }

  bool ExpectArray(const json& j, const std::string& path) {
    if (j.is_array()) return true;
    Error(path, "must be an array (got " + Describe(j) + ")");
    return false;
  }

  // A finite JSON number (booleans and strings are not numbers).
  std::optional<double> Number(const json& j, const std::string& path) {
    if (!j.is_number()) {
      Error(path, "must be a number (got " + Describe(j) + ")");
      return std::nullopt;
    }
    const double v = j.get<double>();
    if (!std::isfinite(v)) {
      Error(path, "must be finite (got " + FormatNumber(v) + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::string> String(const json& j, const std::string& path) {
    if (!j.is_string()) {
      Error(path, "must be a string (got " + Describe(j) + ")");
      return std::nullopt;
    }
    return j.get<std::string>();
  }

  template <typename Enum, size_t N>
  std::optional<Enum> Choice(const json& j, const std::string& path,
                             const std::pair<const char*, Enum> (&table)[N], const char* what) {
    const std::optional<std::string> s = String(j, path);
    if (!s) return std::nullopt;
    std::vector<std::string> names;
    for (const auto& [name, value] : table) {
      if (*s == name) return value;
      names.push_back(name);
    }
    Error(path, "unknown " + std::string(what) + " '" + *s + "' (one of: " + JoinNames(names) +
                    ")" + Suggestion(*s, names));
    return std::nullopt;
  }

  // The optional "weight" (>= 0) and "label" of a surface or grid goal;
  // false (with the errors recorded) if either is given but bad.
  bool ParseWeightAndLabel(const json& c, const std::string& path, double* weight,
                           std::string* label) {
    bool ok = true;
    if (c.contains("weight")) {
      std::optional<double> w = Number(c["weight"], Key(path, "weight"));
      if (w && *w < 0.0) {
        Error(Key(path, "weight"), FormatNumber(*w) + " must be >= 0");
        w.reset();
      }
      ok &= w.has_value();
      if (w) *weight = *w;
    }
    if (c.contains("label")) {
      const std::optional<std::string> l = String(c["label"], Key(path, "label"));
      ok &= l.has_value();
      if (l) *label = *l;
    }
    return ok;
  }

  int ResolveSurface(const json& j, const std::string& path) {
    const std::optional<std::string> name = String(j, path);
    if (!name) return -1;
    const int s = scene_.FindSurface(*name);
    if (s < 0)
      Error(path, "no surface named '" + *name + "' (surfaces: " + JoinNames(surface_names_) + ")" +
                      Suggestion(*name, surface_names_));
    return s;
  }

  // The parts of a mesh node with several materials ("Room" -> "Room/Wall",
  // "Room/Floor", ...; the glTF reader names them so) when no surface has
  // exactly that name: their front sides, or their back sides for
  // "Room (back)" (double-sided parts). Empty if there are none.
  std::vector<int> NodeParts(const std::string& name) const {
    std::vector<int> parts;
    if (scene_.FindSurface(name) >= 0) return parts;
    const std::string suffix = kBackSideSuffix;
    const bool back = name.size() > suffix.size() &&
                      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    const std::string prefix = (back ? name.substr(0, name.size() - suffix.size()) : name) + "/";
    for (size_t s = 0; s < scene_.surfaces.size(); ++s) {
      const Surface& surface = scene_.surfaces[s];
      if (surface.name.compare(0, prefix.size(), prefix) == 0 && surface.back_side == back)
        parts.push_back(static_cast<int>(s));
    }
    return parts;
  }

  int ResolveLight(const json& j, const std::string& path) {
    const std::optional<std::string> name = String(j, path);
    if (!name) return -1;
    const int l = scene_.FindLight(*name);
    if (l < 0) {
      Error(path, "no light named '" + *name + "'" +
                      (light_names_.empty() ? " (the scene has no lights)"
                                            : " (lights: " + JoinNames(light_names_) + ")") +
                      Suggestion(*name, light_names_));
    }
    return l;
  }

  // ------------------------------------------------------------ variables.

  void ParseVariables(const json& list) {
    if (!ExpectArray(list, "variables")) return;
    if (list.empty()) Error("variables", "is empty: free at least one parameter");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Index("variables", i);
      const json& entry = list[i];
      if (!ExpectObject(entry, path)) continue;
      const bool has_surface = entry.contains("surface"), has_light = entry.contains("light");
      if (has_surface == has_light) {
        Error(path, has_surface ? "names both a 'surface' and a 'light'; give one target per entry"
                                : "needs a 'surface' or a 'light' to free parameters of");
        continue;
      }
      if (has_surface) {
        CheckKeys(entry, path, {"surface", "emission", "reflectance"});
        const int s = ResolveSurface(entry["surface"], Key(path, "surface"));
        bool frees = false;
        if (entry.contains("emission")) {
          frees = true;
          AddBounded(entry["emission"], Key(path, "emission"), VariableKind::kEmission, s);
        }
        if (entry.contains("reflectance")) {
          frees = true;
          AddBounded(entry["reflectance"], Key(path, "reflectance"), VariableKind::kReflectance, s);
        }
        if (!frees) Error(path, "frees nothing: give 'emission' and/or 'reflectance'");
      } else {
        CheckKeys(entry, path, {"light", "flux", "dimming", "direction", "exponent"});
        const int l = ResolveLight(entry["light"], Key(path, "light"));
        bool frees = false;
        if (entry.contains("flux")) {
          frees = true;
          AddBounded(entry["flux"], Key(path, "flux"), VariableKind::kFlux, l);
        }
        if (entry.contains("dimming")) {
          frees = true;
          AddDimming(entry["dimming"], Key(path, "dimming"), l);
        }
        if (entry.contains("direction")) {
          frees = true;
          const std::string dpath = Key(path, "direction");
          const json& d = entry["direction"];
          if (!d.is_boolean()) {
            Error(dpath, "must be true (free the spot's aim) or false (got " + Describe(d) + ")");
          } else if (d.get<bool>() && CheckSpot(l, dpath, "direction")) {
            VariableSpec spec;
            spec.kind = VariableKind::kDirection;
            spec.target = l;
            Add(spec, dpath);
          }
        }
        if (entry.contains("exponent")) {
          frees = true;
          const std::string epath = Key(path, "exponent");
          if (l < 0 || CheckSpot(l, epath, "exponent"))
            AddBounded(entry["exponent"], epath, VariableKind::kExponent, l);
        }
        if (!frees)
          Error(path, "frees nothing: give 'flux' (or 'dimming'), 'direction' and/or 'exponent'");
      }
    }
  }

  bool CheckSpot(int light, const std::string& path, const char* parameter) {
    if (light < 0) return false;  // Already reported.
    const Light& l = scene_.lights[light];
    const bool aim = std::string(parameter) == "direction";
    if (l.type == LightType::kSpot || (aim && l.type == LightType::kPhotometric)) return true;
    Error(path, "light '" + l.name + "' is a " + ToStringLocal(l.type) + " light; " + parameter +
                    (aim ? " applies only to spot lights and photometric luminaires"
                         : " applies only to spot lights"));
    return false;
  }

  static std::string ToStringLocal(LightType type) { return ToString(type); }

  // {"min", "max"}: fractions (default 0 and 1) of a photometric luminaire's
  // rated flux; becomes its flux variable within [min, max] × rated flux.
  void AddDimming(const json& j, const std::string& path, int light) {
    if (!ExpectObject(j, path)) return;
    CheckKeys(j, path, {"min", "max"});
    double bounds[2] = {0.0, 1.0};
    const char* const keys[2] = {"min", "max"};
    bool ok = true;
    for (int k = 0; k < 2; ++k) {
      if (!j.contains(keys[k])) continue;
      const std::optional<double> v = Number(j[keys[k]], Key(path, keys[k]));
      if (v && !(*v >= 0.0 && *v <= 1.0))
        Error(Key(path, keys[k]),
              FormatNumber(*v) + " is outside [0, 1] (a fraction of the rated flux)");
      ok &= v && *v >= 0.0 && *v <= 1.0;
      if (v) bounds[k] = *v;
    }
    if (!ok) return;
    if (!(bounds[0] < bounds[1])) {
      Error(Key(path, "min"),
            FormatNumber(bounds[0]) + " must be less than max " + FormatNumber(bounds[1]));
      return;
    }
    if (light < 0) return;
    const Light& l = scene_.lights[light];
    if (l.type != LightType::kPhotometric) {
      Error(path, "light '" + l.name + "' is a " + ToStringLocal(l.type) +
                      " light; dimming applies only to photometric luminaires "
                      "(extras.radiopt.photometry); free its 'flux' instead");
      return;
    }
    VariableSpec spec;
    spec.kind = VariableKind::kFlux;
    spec.target = light;
    spec.lower = bounds[0] * l.rated_flux_lm;
    spec.upper = bounds[1] * l.rated_flux_lm;
    Add(spec, path);
  }

  // A {"min", "max"} object for a scalar parameter of target `target`
  // (-1 if the target did not resolve: the bounds are still checked).
  void AddBounded(const json& j, const std::string& path, VariableKind kind, int target) {
    if (!ExpectObject(j, path)) return;
    CheckKeys(j, path, {"min", "max"});
    const bool reflectance = kind == VariableKind::kReflectance;
    std::optional<double> lo = reflectance ? kDefaultReflectanceMin : 0.0;
    std::optional<double> hi;
    if (reflectance) hi = kDefaultReflectanceMax;
    bool ok = true;
    if (j.contains("min")) {
      lo = Number(j["min"], Key(path, "min"));
      ok &= lo.has_value();
    }
    if (j.contains("max")) {
      hi = Number(j["max"], Key(path, "max"));
      ok &= hi.has_value();
    } else if (!reflectance) {
      Error(path, std::string("needs a 'max' (") + ToString(kind) + " has no natural upper bound)");
      ok = false;
    }
    if (!ok) return;
    if (reflectance) {
      for (const auto& [key, v] : {std::pair<const char*, double>{"min", *lo}, {"max", *hi}}) {
        if (!(v > 0.0 && v < 1.0)) {
          Error(Key(path, key), FormatNumber(v) +
                                    " is outside (0, 1): a reflectance bound must be strictly "
                                    "between 0 and 1");
          ok = false;
        }
      }
    } else {
      for (const auto& [key, v] : {std::pair<const char*, double>{"min", *lo}, {"max", *hi}}) {
        if (v < 0.0) {
          Error(Key(path, key),
                FormatNumber(v) + " must be >= 0 (" + ToString(kind) + " cannot be negative)");
          ok = false;
        }
      }
    }
    if (!ok) return;
    if (!(*lo < *hi)) {
      Error(Key(path, "min"), FormatNumber(*lo) + " must be less than max " + FormatNumber(*hi));
      return;
    }
    if (reflectance && target >= 0) {
      // DesignSpace keeps the surface's chromaticity (r × c / Y(c)); the
      // brightest channel must stay <= 1 at the upper bound.
      const Surface& s = scene_.surfaces[target];
      if (s.material >= 0 && s.material < static_cast<int>(scene_.materials.size())) {
        const Rgb c = scene_.materials[s.material].reflectance;
        const double y = Luminance(c);
        if (y > 0.0) {
          const double channel_max = *hi * c.maxCoeff() / y;
          if (channel_max > 1.0) {
            Error(Key(path, "max"), FormatNumber(*hi) + " would give surface '" + s.name +
                                        "' a channel reflectance of " + FormatNumber(channel_max) +
                                        " > 1 (its colour keeps its chromaticity); use max <= " +
                                        FormatNumber(y / c.maxCoeff()));
            return;
          }
        }
      }
    }
    if (target < 0) return;
    VariableSpec spec;
    spec.kind = kind;
    spec.target = target;
    spec.lower = *lo;
    spec.upper = *hi;
    Add(spec, path);
  }

  void Add(const VariableSpec& spec, const std::string& path) {
    for (size_t v = 0; v < goals_.variables.size(); ++v) {
      const VariableSpec& other = goals_.variables[v];
      if (other.kind == spec.kind && other.target == spec.target) {
        const bool surface =
            spec.kind == VariableKind::kEmission || spec.kind == VariableKind::kReflectance;
        const std::string target_name = surface ? "surface '" + scene_.surfaces[spec.target].name
                                                : "light '" + scene_.lights[spec.target].name;
        Error(path, std::string(ToString(spec.kind)) + " of " + target_name +
                        "' is already free (" + variable_paths_[v] + ")");
        return;
      }
    }
    goals_.variables.push_back(spec);
    goals_.variable_sources.push_back(context_ + ": " + path);
    variable_paths_.push_back(path);
  }

  // ------------------------------------------------------------ objective.

  void ParseObjective(const json& j) {
    if (!ExpectObject(j, "objective")) return;
    std::vector<std::string> names(std::begin(kGoalObjectiveTerms), std::end(kGoalObjectiveTerms));
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string path = Key("objective", it.key());
      if (std::find(names.begin(), names.end(), it.key()) == names.end()) {
        Error(path, "unknown objective term (terms: " + JoinNames(names) + ")" +
                        Suggestion(it.key(), names));
        continue;
      }
      if (const std::optional<double> w = Number(it.value(), path))
        goals_.objective_weights[it.key()] = *w;
    }
  }

  void ParseImpressions(const json& j) {
    if (!ExpectObject(j, "impressions")) return;
    const std::vector<std::string> impressions(std::begin(kGoalImpressions),
                                               std::end(kGoalImpressions));
    const std::vector<std::string> coefficients = {"brightness", "non_uniform", "peripheral"};
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string path = Key("impressions", it.key());
      if (std::find(impressions.begin(), impressions.end(), it.key()) == impressions.end()) {
        Error(path, "unknown impression (impressions: " + JoinNames(impressions) + ")" +
                        Suggestion(it.key(), impressions));
        continue;
      }
      if (!ExpectObject(it.value(), path)) continue;
      ImpressionOverride o;
      for (auto c = it.value().begin(); c != it.value().end(); ++c) {
        const std::string cpath = Key(path, c.key());
        std::optional<double>* slot = c.key() == "brightness"    ? &o.brightness
                                      : c.key() == "non_uniform" ? &o.non_uniform
                                      : c.key() == "peripheral"  ? &o.peripheral
                                                                 : nullptr;
        if (slot == nullptr) {
          Error(cpath, "unknown impression coefficient (coefficients: " + JoinNames(coefficients) +
                           ")" + Suggestion(c.key(), coefficients));
          continue;
        }
        *slot = Number(c.value(), cpath);
      }
      goals_.impressions[it.key()] = o;
    }
  }

  void ParseClasses(const json& j) {
    if (!ExpectObject(j, "classes")) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string path = Key("classes", it.key());
      const int s = scene_.FindSurface(it.key());
      if (s < 0)
        Error(path, "no surface named '" + it.key() + "' (surfaces: " + JoinNames(surface_names_) +
                        ")" + Suggestion(it.key(), surface_names_));
      const std::optional<SurfaceClass> c = Choice(it.value(), path, kClasses, "class");
      if (s >= 0 && c) goals_.classes[s] = *c;
    }
  }

  // ---------------------------------------------------------- constraints.

  void ParseConstraints(const json& list) {
    if (!ExpectArray(list, "constraints")) return;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Index("constraints", i);
      const json& c = list[i];
      if (!ExpectObject(c, path)) continue;
      if (c.contains("grid")) {
        ParseGridGoal(c, path);
        continue;
      }
      CheckKeys(c, path,
                {"surfaces", "quantity", "aggregate", "equal", "min", "max", "weight", "penalty",
                 "label"});
      ConstraintGoal goal;
      goal.source = context_ + ": " + path;
      bool ok = true;
      const std::string spath = Key(path, "surfaces");
      if (!c.contains("surfaces")) {
        Error(spath, "is required: the names of the surfaces the goal applies to");
        ok = false;
      } else if (!ExpectArray(c["surfaces"], spath)) {
        ok = false;
      } else if (c["surfaces"].empty()) {
        Error(spath, "is empty: name at least one surface");
        ok = false;
      } else {
        for (size_t k = 0; k < c["surfaces"].size(); ++k) {
          const std::string kpath = Index(spath, k);
          // A node with several materials names all its parts.
          std::vector<int> parts;
          if (c["surfaces"][k].is_string()) parts = NodeParts(c["surfaces"][k].get<std::string>());
          if (parts.empty()) {
            const int s = ResolveSurface(c["surfaces"][k], kpath);
            if (s < 0) {
              ok = false;
              continue;
            }
            parts.push_back(s);
          }
          for (const int s : parts) {
            if (std::find(goal.spec.surfaces.begin(), goal.spec.surfaces.end(), s) !=
                goal.spec.surfaces.end()) {
              Error(kpath, "surface '" + scene_.surfaces[s].name + "' is named twice");
              ok = false;
              continue;
            }
            goal.spec.surfaces.push_back(s);
            goal.surface_names.push_back(scene_.surfaces[s].name);
          }
        }
      }
      if (c.contains("quantity")) {
        const auto q = Choice(c["quantity"], Key(path, "quantity"), kQuantities, "quantity");
        ok &= q.has_value();
        if (q) goal.spec.quantity = *q;
      }
      if (c.contains("aggregate")) {
        const auto a = Choice(c["aggregate"], Key(path, "aggregate"), kAggregates, "aggregate");
        ok &= a.has_value();
        if (a) goal.spec.aggregate = *a;
      }
      if (c.contains("penalty")) {
        const auto p = Choice(c["penalty"], Key(path, "penalty"), kPenalties, "penalty");
        ok &= p.has_value();
        if (p) goal.spec.penalty = *p;
      }
      const char* unit = goal.spec.quantity == ConstraintQuantity::kIlluminance ? "lx" : "lm/m²";
      for (const char* key : {"equal", "min", "max"}) {
        if (!c.contains(key)) continue;
        const std::string kpath = Key(path, key);
        std::optional<double> v = Number(c[key], kpath);
        if (v && *v < 0.0) {
          Error(kpath, FormatNumber(*v) + " " + unit + " must be >= 0");
          v.reset();
        }
        if (!v) {
          ok = false;
          continue;
        }
        (std::string(key) == "equal" ? goal.spec.equal
         : std::string(key) == "min" ? goal.spec.min
                                     : goal.spec.max) = *v;
      }
      const bool has_equal = c.contains("equal"), has_min = c.contains("min"),
                 has_max = c.contains("max");
      if (!has_equal && !has_min && !has_max) {
        Error(path, "needs a target: 'equal', or 'min' and/or 'max'");
        ok = false;
      } else if (has_equal && (has_min || has_max)) {
        Error(Key(path, "equal"), "excludes 'min' and 'max' (give an equality or a range)");
        ok = false;
      } else if (goal.spec.min && goal.spec.max && *goal.spec.min > *goal.spec.max) {
        Error(Key(path, "min"), FormatNumber(*goal.spec.min) + " must not exceed max " +
                                    FormatNumber(*goal.spec.max));
        ok = false;
      }
      ok &= ParseWeightAndLabel(c, path, &goal.spec.weight, &goal.label);
      if (!ok) continue;
      if (goal.label.empty()) goal.label = GeneratedLabel(goal);
      goals_.constraints.push_back(std::move(goal));
    }
  }

  static std::string GeneratedLabel(const ConstraintGoal& goal) {
    std::string label;
    for (size_t k = 0; k < goal.surface_names.size(); ++k)
      label += (k ? "+" : "") + goal.surface_names[k];
    for (const auto& [name, value] : kQuantities)
      if (value == goal.spec.quantity) label += std::string(" ") + name;
    for (const auto& [name, value] : kAggregates)
      if (value == goal.spec.aggregate) label += std::string(" ") + name;
    const ConstraintSpec& s = goal.spec;
    if (s.equal) return label + " == " + FormatNumber(*s.equal);
    if (s.min && s.max)
      return label + " in [" + FormatNumber(*s.min) + ", " + FormatNumber(*s.max) + "]";
    if (s.min) return label + " >= " + FormatNumber(*s.min);
    return label + " <= " + FormatNumber(*s.max);
  }

  // ---------------------------------------------------------------- grids.

  // The grids_file reader on {"grids": ...}: its messages name this file
  // and grids[i].key; then the grids are laid out on the scene.
  void ParseGridsKey(const json& grids) {
    json wrapped = json::object();
    wrapped["grids"] = grids;
    StatusOr<std::vector<GridDefinition>> definitions = ParseGrids(wrapped.dump(), context_);
    if (!definitions.ok()) {
      errors_.AddLinesOf(definitions.status());
      grids_failed_ = true;
      return;
    }
    StatusOr<std::vector<Grid>> laid_out = LayOutGrids(scene_, *definitions);
    if (!laid_out.ok()) {
      errors_.AddLinesOf(laid_out.status());
      grids_failed_ = true;
      return;
    }
    goals_.grids = std::move(laid_out).value();
  }

  void ParseGridGoal(const json& c, const std::string& path) {
    CheckKeys(c, path, {"grid", "quantity", "min", "max", "maintenance_factor", "weight", "label"});
    GridGoal goal;
    goal.source = context_ + ": " + path;
    bool ok = true;
    const std::optional<std::string> name = String(c["grid"], Key(path, "grid"));
    std::vector<std::string> grid_names;
    for (size_t g = 0; g < goals_.grids.size(); ++g) {
      grid_names.push_back(goals_.grids[g].name);
      if (name && goals_.grids[g].name == *name) goal.grid = static_cast<int>(g);
    }
    if (name && goal.grid < 0 && !grids_failed_) {
      Error(Key(path, "grid"),
            "no grid named '" + *name + "'" +
                (grid_names.empty() ? " (the file defines no 'grids')"
                                    : " (grids: " + JoinNames(grid_names) + ")") +
                Suggestion(*name, grid_names));
    }
    ok &= goal.grid >= 0;
    static const std::pair<const char*, GridQuantity> kGridQuantities[] = {
        {"mean", GridQuantity::kMean},
        {"maintained_mean", GridQuantity::kMaintainedMean},
        {"uniformity", GridQuantity::kUniformity}};
    bool quantity_ok = false;
    if (!c.contains("quantity")) {
      Error(path, "a grid goal needs a 'quantity' (mean, maintained_mean or uniformity)");
    } else if (const auto q =
                   Choice(c["quantity"], Key(path, "quantity"), kGridQuantities, "quantity")) {
      goal.spec.quantity = *q;
      quantity_ok = true;
    }
    ok &= quantity_ok;
    const bool uniformity = goal.spec.quantity == GridQuantity::kUniformity;
    for (const char* key : {"min", "max"}) {
      if (!c.contains(key)) continue;
      const std::string kpath = Key(path, key);
      std::optional<double> v = Number(c[key], kpath);
      if (v && (*v < 0.0 || (uniformity && *v > 1.0))) {
        Error(kpath, FormatNumber(*v) +
                         (uniformity ? " must be in [0, 1] (U0 = Emin/mean)" : " lx must be >= 0"));
        v.reset();
      }
      ok &= v.has_value();
      (std::string(key) == "min" ? goal.spec.min : goal.spec.max) = v;
    }
    if (!c.contains("min") && !c.contains("max")) {
      Error(path, "needs a target: 'min' and/or 'max'");
      ok = false;
    }
    if (c.contains("maintenance_factor")) {
      const std::string mpath = Key(path, "maintenance_factor");
      std::optional<double> mf = Number(c["maintenance_factor"], mpath);
      if (mf && uniformity) {
        Error(mpath, "does not apply to uniformity (it cancels in Emin/mean)");
        mf.reset();
      } else if (mf && !(*mf > 0.0 && *mf <= 1.0)) {
        Error(mpath, FormatNumber(*mf) + " must be in (0, 1]");
        mf.reset();
      }
      ok &= mf.has_value();
      if (mf) goal.spec.maintenance_factor = *mf;
    } else if (quantity_ok && goal.spec.quantity == GridQuantity::kMaintainedMean) {
      Error(path, "maintained_mean needs a 'maintenance_factor' in (0, 1]");
      ok = false;
    }
    ok &= ParseWeightAndLabel(c, path, &goal.spec.weight, &goal.label);
    if (!ok) return;
    goal.spec.grid = goals_.grids[goal.grid].name;
    goal.spec.points = static_cast<int>(goals_.grids[goal.grid].points.size());
    StatusOr<std::shared_ptr<GridGoalTerm>> term = GridGoalTerm::Create(goal.spec);
    if (!term.ok()) {
      Error(path, std::string(term.status().message()));
      return;
    }
    if (goal.label.empty()) goal.label = (*term)->name();
    goals_.grid_goals.push_back(std::move(goal));
  }

  void ParsePowerDensity(const json& j) {
    const std::string path = "power_density";
    if (!ExpectObject(j, path)) return;
    CheckKeys(j, path, {"weight", "floor", "area_m2"});
    PowerDensityGoal goal;
    bool ok = true;
    if (!j.contains("weight")) {
      Error(path, "needs a 'weight' (>= 0)");
      ok = false;
    } else if (const std::optional<double> w = Number(j["weight"], Key(path, "weight"));
               w && *w >= 0.0) {
      goal.weight = *w;
    } else {
      if (w) Error(Key(path, "weight"), FormatNumber(*w) + " must be >= 0");
      ok = false;
    }
    if (j.contains("floor") == j.contains("area_m2")) {
      Error(path, "needs exactly one of 'floor' (a surface name) and 'area_m2'");
      ok = false;
    } else if (j.contains("floor")) {
      const int s = ResolveSurface(j["floor"], Key(path, "floor"));
      ok &= s >= 0;
      if (s >= 0) {
        goal.area_m2 = scene_.surfaces[s].AreaM2();
        goal.area_source = "surface '" + scene_.surfaces[s].name + "'";
      }
    } else if (const std::optional<double> a = Number(j["area_m2"], Key(path, "area_m2"));
               a && *a > 0.0) {
      goal.area_m2 = *a;
      goal.area_source = "area_m2";
    } else {
      if (a) Error(Key(path, "area_m2"), FormatNumber(*a) + " must be > 0");
      ok = false;
    }
    if (!ok) return;
    std::vector<std::string> unrated;
    for (const Light& light : scene_.lights) {
      double power_w = 0.0;
      if (!LightPowerW(light, light.flux_lm, &power_w, nullptr)) unrated.push_back(light.name);
    }
    if (!unrated.empty() || scene_.lights.empty()) {
      Error(path, scene_.lights.empty() ? "the scene has no lights"
                                        : "needs every light's power; without a rating "
                                          "(luminous_efficacy_lm_per_w): " +
                                              JoinNames(unrated));
      return;
    }
    goals_.power_density = goal;
  }

  // ---------------------------------------------------------------- solver.

  void ParseSolver(const json& j) {
    if (!ExpectObject(j, "solver")) return;
    CheckKeys(j, "solver",
              {"max_iterations", "max_time_s", "barrier_weight", "barrier_final_weight",
               "barrier_reduction", "adaptation", "function_tolerance", "gradient_tolerance",
               "parameter_tolerance"});
    OptimizerOptions& o = goals_.optimizer;
    if (j.contains("max_iterations")) {
      const json& v = j["max_iterations"];
      const std::string path = "solver.max_iterations";
      if (!v.is_number_integer()) {
        Error(path, "must be an integer (got " + Describe(v) + ")");
      } else if (v.get<long long>() < 0 || v.get<long long>() > 1000000000) {
        Error(path, v.dump() + " must be within [0, 1e9]");
      } else {
        o.max_iterations = v.get<int>();
      }
    }
    auto positive = [&](const char* key, double* out) {
      if (!j.contains(key)) return;
      const std::string path = Key("solver", key);
      const std::optional<double> v = Number(j[key], path);
      if (v && !(*v > 0.0)) {
        Error(path, FormatNumber(*v) + " must be > 0");
      } else if (v) {
        *out = *v;
      }
    };
    positive("max_time_s", &o.max_time_s);
    positive("function_tolerance", &o.function_tolerance);
    positive("gradient_tolerance", &o.gradient_tolerance);
    positive("parameter_tolerance", &o.parameter_tolerance);
    if (j.contains("barrier_weight")) {
      const std::optional<double> v = Number(j["barrier_weight"], "solver.barrier_weight");
      if (v && *v < 0.0) {
        Error("solver.barrier_weight", FormatNumber(*v) + " must be >= 0");
      } else if (v) {
        goals_.barrier_weight = *v;
      }
    }
    if (j.contains("barrier_final_weight")) {
      const std::optional<double> v =
          Number(j["barrier_final_weight"], "solver.barrier_final_weight");
      if (v && *v < 0.0) {
        Error("solver.barrier_final_weight", FormatNumber(*v) + " must be >= 0");
      } else if (v) {
        o.barrier_final_weight = *v;
      }
    }
    if (j.contains("barrier_reduction")) {
      const std::optional<double> v = Number(j["barrier_reduction"], "solver.barrier_reduction");
      if (v && !(*v > 0.0 && *v < 1.0)) {
        Error("solver.barrier_reduction", FormatNumber(*v) + " must be in (0, 1)");
      } else if (v) {
        o.barrier_reduction = *v;
      }
    }
    if (j.contains("adaptation")) {
      static const std::pair<const char*, bool> kAdaptation[] = {{"fixed", false},
                                                                 {"varying", true}};
      const auto a = Choice(j["adaptation"], "solver.adaptation", kAdaptation, "adaptation");
      if (a) goals_.adaptation_varies = *a;
    }
  }

  std::string context_;
  const Scene& scene_;
  std::vector<std::string> surface_names_, light_names_;
  ErrorList errors_;
  std::vector<std::string> variable_paths_;  // Parallel to goals_.variables.
  bool grids_failed_ = false;                // The grids key had errors (reported).
  Goals goals_;
};

}  // namespace

StatusOr<Goals> ParseGoals(const std::string& text, const std::string& context,
                           const Scene& scene) {
  return GoalsParser(context, scene).Parse(text);
}

StatusOr<Goals> ReadGoalsFile(const std::string& path, const Scene& scene) {
  RADIOPT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParseGoals(text, path, scene);
}

}  // namespace radiopt
