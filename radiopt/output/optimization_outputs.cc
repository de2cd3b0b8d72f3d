#include "radiopt/output/optimization_outputs.h"

#include "radiopt/base/file_util.h"
#include "radiopt/output/gltf_writer.h"
#include "radiopt/output/grid_picture.h"
#include "radiopt/output/solution_json.h"
#include "radiopt/output/view_outputs.h"

namespace radiopt {

Status WriteOptimizationOutputs(const std::string& dir, const DesignProblem& problem,
                                const FinalDesignCheck& fresh, const OptimizationReport& report,
                                const OptimizationOutputOptions& options) {
  RADIOPT_RETURN_IF_ERROR(MakeDirectories(dir));
  RADIOPT_RETURN_IF_ERROR(WriteReportJson(dir + "/report.json", report));
  RADIOPT_RETURN_IF_ERROR(WriteSolutionJson(dir + "/solution.json", fresh.solution,
                                            fresh.solve_summary, {}, fresh.grids));
  RADIOPT_RETURN_IF_ERROR(
      WriteOptimizedGltf(options.source_scene_path, fresh.design, dir + "/optimized.gltf"));
  if (!options.images) return OkStatus();
  RADIOPT_RETURN_IF_ERROR(
      WriteViewOutputs(problem.model->solution(), {dir + "/before.png", "", ""}, options.raster));
  RADIOPT_RETURN_IF_ERROR(WriteViewOutputs(
      fresh.solution, {dir + "/after.png", dir + "/falsecolor_after.png", dir + "/baked.glb"},
      options.raster));
  if (!fresh.grids.empty()) RADIOPT_RETURN_IF_ERROR(WriteGridPictures(fresh.grids, dir).status());
  return OkStatus();
}

}  // namespace radiopt
