// The pictures the tools write beside their JSON (output/): a display-mapped
// render, a false-colour illuminance view with its lux legend and a baked
// .glb, from the scene's first camera (or an automatic one).
//
//   ViewOutputPaths paths;
//   paths.render_png = dir + "/render.png";
//   RADIOPT_RETURN_IF_ERROR(WriteViewOutputs(solution, paths, RasterOptions()));
//
// Every file is written atomically; an empty path skips that output.
#ifndef RADIOPT_OUTPUT_VIEW_OUTPUTS_H_
#define RADIOPT_OUTPUT_VIEW_OUTPUTS_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct ViewOutputPaths {
  std::string render_png;      // Tumblin–Rushmeier display mapping.
  std::string falsecolor_png;  // Illuminance false colour with legend.
  std::string baked_glb;       // Leaf mesh with COLOR_0.
};

// The scene's first camera, else AutomaticCamera(scene).
Camera ViewCamera(const Scene& scene);

Status WriteViewOutputs(const RadiositySolution& solution, const ViewOutputPaths& paths,
                        const RasterOptions& raster);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_VIEW_OUTPUTS_H_
