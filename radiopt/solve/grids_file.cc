#include "radiopt/solve/grids_file.h"

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "radiopt/base/error_list.h"
#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"

namespace radiopt {
namespace {

using nlohmann::json;

bool ReadPair(const json& j, Eigen::Vector2d* out) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) return false;
  *out = Eigen::Vector2d(j[0].get<double>(), j[1].get<double>());
  return out->allFinite();
}

bool ReadFinite(const json& j, double* out) {
  if (!j.is_number()) return false;
  *out = j.get<double>();
  return std::isfinite(*out);
}

bool NonEmptyString(const json& j, std::string* out) {
  if (!j.is_string() || j.get<std::string>().empty()) return false;
  *out = j.get<std::string>();
  return true;
}

void CheckKeys(const json& object, const std::string& where,
               std::initializer_list<const char*> known, ErrorList* errors) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool found = false;
    for (const char* k : known) found = found || it.key() == k;
    if (!found) errors->Add(where, "unknown key '" + it.key() + "'");
  }
}

}  // namespace

StatusOr<std::vector<GridDefinition>> ParseGrids(const std::string& text,
                                                 const std::string& context) {
  ErrorList errors(context);
  RADIOPT_ASSIGN_OR_RETURN(const json list, ParseJsonList<json>(text, context, "grids"));
  std::vector<GridDefinition> grids;
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "grids[" + std::to_string(i) + "]";
    const json& g = list[i];
    if (!g.is_object()) {
      errors.Add(where, "must be an object");
      continue;
    }
    const size_t before = errors.size();
    CheckKeys(g, where,
              {"name", "type", "height_m", "rectangle", "area", "exclude", "surface", "spacing_m",
               "border_m"},
              &errors);
    GridDefinition d;
    d.source = context + ": " + where;
    if (!g.contains("name") || !NonEmptyString(g["name"], &d.name)) {
      errors.Add(where + ".name", "must be a non-empty string");
    } else if (!names.insert(d.name).second) {
      errors.Add(where + ".name", "grid '" + d.name + "' is defined twice");
    }
    if (g.contains("type")) {
      if (!g["type"].is_string() || !ParseGridType(g["type"].get<std::string>(), &d.type))
        errors.Add(where + ".type", "must be \"horizontal\", \"vertical\" or \"surface\"");
    }
    if (d.type == GridType::kHorizontal) {
      if (g.contains("height_m") && !ReadFinite(g["height_m"], &d.height_m))
        errors.Add(where + ".height_m", "must be a finite number (metres)");
      if (g.contains("surface"))
        errors.Add(where + ".surface",
                   "belongs to vertical and surface grids; a horizontal grid "
                   "takes 'rectangle' or 'area'");
      if (g.contains("exclude")) {
        const json& r = g["exclude"];
        Eigen::Vector2d lo, hi;
        if (!r.is_object() || !r.contains("min") || !r.contains("max") || r.size() != 2 ||
            !ReadPair(r["min"], &lo) || !ReadPair(r["max"], &hi) ||
            !(lo.array() < hi.array()).all()) {
          errors.Add(where + ".exclude",
                     "must be {\"min\": [x, z], \"max\": [x, z]} with min below max (metres)");
        } else {
          d.exclude_xz = std::make_pair(lo, hi);
        }
      }
      if (g.contains("rectangle") == g.contains("area")) {
        errors.Add(where, "a horizontal grid needs exactly one of 'rectangle' and 'area'");
      } else if (g.contains("rectangle")) {
        const json& r = g["rectangle"];
        if (!r.is_object()) {
          errors.Add(where + ".rectangle", "must be an object {\"min\": [x, z], \"max\": [x, z]}");
        } else {
          CheckKeys(r, where + ".rectangle", {"min", "max"}, &errors);
          if (!r.contains("min") || !ReadPair(r["min"], &d.rectangle_min_xz))
            errors.Add(where + ".rectangle.min", "must be [x, z], two finite numbers (metres)");
          if (!r.contains("max") || !ReadPair(r["max"], &d.rectangle_max_xz))
            errors.Add(where + ".rectangle.max", "must be [x, z], two finite numbers (metres)");
          if (!(d.rectangle_min_xz.array() < d.rectangle_max_xz.array()).all())
            errors.Add(where + ".rectangle", "min must be below max in x and in z");
        }
      } else {
        const json& a = g["area"];
        if (!a.is_object()) {
          errors.Add(where + ".area", "must be an object {\"surface\": \"<floor surface>\"}");
        } else {
          CheckKeys(a, where + ".area", {"surface"}, &errors);
          if (!a.contains("surface") || !NonEmptyString(a["surface"], &d.area_surface))
            errors.Add(where + ".area.surface", "must name a surface");
        }
      }
    } else {
      for (const char* key : {"height_m", "rectangle", "area", "exclude"})
        if (g.contains(key))
          errors.Add(where + "." + key, "belongs to horizontal grids; a " +
                                            std::string(ToString(d.type)) +
                                            " grid lies on its 'surface'");
      if (!g.contains("surface") || !NonEmptyString(g["surface"], &d.surface))
        errors.Add(where + ".surface", "must name the surface the grid lies on");
    }
    if (g.contains("spacing_m")) {
      const json& s = g["spacing_m"];
      double v = 0.0;
      if (s.is_string() && s.get<std::string>() == "en12464") {
        d.spacing_m.reset();
      } else if (ReadFinite(s, &v) && v > 0.0) {
        d.spacing_m = v;
      } else {
        errors.Add(where + ".spacing_m", "must be a number > 0 (metres) or \"en12464\"");
      }
    }
    if (g.contains("border_m") && !(ReadFinite(g["border_m"], &d.border_m) && d.border_m >= 0.0))
      errors.Add(where + ".border_m", "must be a finite number >= 0 (metres)");
    if (errors.size() == before) grids.push_back(d);
  }
  if (!errors.empty()) return errors.ToStatus();
  return grids;
}

StatusOr<std::vector<GridDefinition>> ReadGridsFile(const std::string& path) {
  RADIOPT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParseGrids(text, path);
}

StatusOr<std::vector<Grid>> LayOutGrids(const Scene& scene,
                                        const std::vector<GridDefinition>& definitions) {
  ErrorList errors("");
  std::vector<Grid> grids;
  for (const GridDefinition& d : definitions) {
    StatusOr<Grid> grid = LayOutGrid(scene, d);
    if (grid.ok()) {
      grids.push_back(std::move(grid).value());
    } else {
      errors.AddLinesOf(grid.status());
    }
  }
  if (!errors.empty()) return errors.ToStatus();
  return grids;
}

}  // namespace radiopt
