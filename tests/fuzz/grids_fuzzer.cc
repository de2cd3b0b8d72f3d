// libFuzzer target for ParseGrids and LayOutGrids (radiopt/solve/grids_file.h)
// against the goals fuzzer's fixed room (its surface names: Floor, Ceiling,
// WallNorth, ...), so that floor outlines and wall grids get laid out.
//
// Oracles beyond "no crash": a failure is a clean error naming the context;
// every grid laid out has 1 .. 1e6 points, each with a finite position and a
// finite unit normal, cells no larger than the limit they were sized by,
// and cell indices inside the nx × nz raster.
//
//   build/sanitize/tests/fuzz/fuzz_grids -max_total_time=600 \
//       -dict=testdata/fuzz/json.dict build/sanitize/fuzz-corpus/grids testdata/fuzz/grids
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "radiopt/solve/grids_file.h"
#include "tests/fuzz/fuzz_checks.h"
#include "tests/fuzz/goals_fuzz_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const radiopt::Scene scene = radiopt_fuzz::GoalsFuzzScene();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto definitions = radiopt::ParseGrids(text, "grids.json");
  radiopt_fuzz::CheckCleanError(definitions.status(), "grids.json");
  if (!definitions.ok()) return 0;
  const auto grids = radiopt::LayOutGrids(scene, *definitions);
  radiopt_fuzz::CheckCleanError(grids.status(), "grids.json");
  if (!grids.ok()) return 0;
  for (const radiopt::Grid& g : *grids) {
    if (g.points.empty() || g.points.size() > 1000000 || g.cell.size() != g.points.size())
      radiopt_fuzz::Fail("grid '" + g.name + "': point count out of range");
    if (!(g.spacing_u_m <= g.max_cell_m * (1 + 1e-9)) ||
        !(g.spacing_v_m <= g.max_cell_m * (1 + 1e-9)))
      radiopt_fuzz::Fail("grid '" + g.name + "': a cell is larger than its limit");
    for (size_t i = 0; i < g.points.size(); ++i) {
      const radiopt::CalculationPoint& p = g.points[i];
      if (!p.position_m.allFinite()) radiopt_fuzz::Fail("grid '" + g.name + "': non-finite point");
      if (!p.normal.allFinite() || std::abs(p.normal.norm() - 1.0) > 1e-9)
        radiopt_fuzz::Fail("grid '" + g.name + "': normal is not a finite unit vector");
      if (g.cell[i] < 0 || g.cell[i] >= g.nx * g.nz)
        radiopt_fuzz::Fail("grid '" + g.name + "': cell index outside the raster");
    }
  }
  return 0;
}
