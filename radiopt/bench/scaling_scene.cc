// WriteScalingScene (bench.h): a scaling-suite building as building.glb and
// a goals.json for radiopt_optimize (an optimisation on a whole floor).
#include <nlohmann/json.hpp>
#include <ostream>

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/bench/bench.h"
#include "radiopt/output/scene_glb.h"

namespace radiopt {

Status WriteScalingScene(const std::string& spec, const std::string& dir, std::ostream& log) {
  RADIOPT_ASSIGN_OR_RETURN(const ScalingSize size, ParseScalingSize(spec));
  RADIOPT_ASSIGN_OR_RETURN(const Scene scene, MakeFurnishedBuilding(size.building));
  RADIOPT_RETURN_IF_ERROR(MakeDirectories(dir));
  RADIOPT_RETURN_IF_ERROR(WriteSceneGlb(scene, dir + "/building.glb"));

  // The goal room: storey 0, room (0, 0); its first desk and its luminaires.
  const ProceduralBuildingOptions& b = size.building;
  const DeskTop desk = BuildingDeskTop(b, 0, 0, 0, 0);
  nlohmann::json variables = nlohmann::json::array();
  for (int p = 0; p < b.luminaires_x * b.luminaires_z; ++p)
    variables.push_back({{"surface", "S0_R0_0_Luminaire" + std::to_string(p)},
                         {"emission", {{"min", 0}, {"max", 20000}}}});
  const nlohmann::json grid = {{"name", "Desk"},
                               {"type", "horizontal"},
                               {"height_m", desk.y + 0.01},
                               {"rectangle",
                                {{"min", nlohmann::json::array({desk.x0, desk.z0})},
                                 {"max", nlohmann::json::array({desk.x1, desk.z1})}}},
                               {"spacing_m", "en12464"}};
  // The goal's quadratic penalty against the energy term leaves the mean
  // v below 500 lx at the optimum, v ∝ 1 / weight: weight 10 stopped 1.3 %
  // short on the two-room and the 100 000-triangle floors (not met: more
  // than GoalSatisfiedViolation's 1 %), 100 0.1–0.3 % short.
  const nlohmann::json constraint = {{"grid", "Desk"},
                                     {"quantity", "mean"},
                                     {"min", 500},
                                     {"weight", 100},
                                     {"label", "desk mean at least 500 lx"}};
  const nlohmann::json goals = {
      {"description",
       "Scaling-suite building " + spec + " (" + FormatNumber(static_cast<double>(size.triangles)) +
           " input triangles): minimum energy while the first desk of room S0_R0_0 keeps a "
           "mean of at least 500 lx; that room's luminaires' emission is free."},
      {"variables", variables},
      {"objective", {{"energy", 1e-5}}},
      {"grids", nlohmann::json::array({grid})},
      {"constraints", nlohmann::json::array({constraint})},
      {"solver", {{"max_iterations", 100}}}};
  RADIOPT_RETURN_IF_ERROR(WriteFileAtomically(dir + "/goals.json", goals.dump(1) + "\n"));
  log << "wrote " << dir << "/building.glb (" << spec << ": " << b.storeys << " storey(s) of "
      << b.rooms_x << " x " << b.rooms_z << " rooms, " << size.triangles << " triangles) and "
      << dir << "/goals.json\n"
      << "optimise: radiopt_optimize --scene=" << dir << "/building.glb --goals=" << dir
      << "/goals.json --out=" << dir << "/optimize\n";
  return OkStatus();
}

}  // namespace radiopt
