// The files of one optimisation (output/): what radiopt_optimize writes to
// --out and what radiopt_studio offers for download, from the same call.
//
//   DIR/report.json        BuildOptimizationReport (report_json.h)
//   DIR/solution.json      the fresh solve of the final design, with goals.json's grids
//   DIR/optimized.gltf     the source scene with the design written back
//   with images:
//   DIR/before.png         the initial design (the model's hierarchy)
//   DIR/after.png, DIR/falsecolor_after.png, DIR/baked.glb   of the fresh solve
//   DIR/grid_<name>.png    one per grid
//
//   Status s = WriteOptimizationOutputs("out/run", problem, *fresh, *report, options);
//
// Every file is written atomically; on an error the files written before it
// stay (each whole) and the error names the file.
//
// Thread safety: reads its arguments only.
#ifndef RADIOPT_OUTPUT_OPTIMIZATION_OUTPUTS_H_
#define RADIOPT_OUTPUT_OPTIMIZATION_OUTPUTS_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/output/report_json.h"

namespace radiopt {

struct OptimizationOutputOptions {
  // The scene file the design came from (optimized.gltf is written back
  // into a copy of it).
  std::string source_scene_path;
  bool images = true;
  RasterOptions raster;
};

// Creates `dir` if missing and writes the files above.
Status WriteOptimizationOutputs(const std::string& dir, const DesignProblem& problem,
                                const FinalDesignCheck& fresh, const OptimizationReport& report,
                                const OptimizationOutputOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_OPTIMIZATION_OUTPUTS_H_
