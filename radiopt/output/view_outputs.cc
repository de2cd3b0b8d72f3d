#include "radiopt/output/view_outputs.h"

#include "radiopt/output/baked_gltf.h"
#include "radiopt/output/false_colour.h"
#include "radiopt/output/image.h"
#include "radiopt/output/tone_map.h"

namespace radiopt {

Camera ViewCamera(const Scene& scene) {
  return scene.cameras.empty() ? AutomaticCamera(scene) : scene.cameras.front();
}

Status WriteViewOutputs(const RadiositySolution& solution, const ViewOutputPaths& paths,
                        const RasterOptions& raster) {
  const Camera camera = ViewCamera(solution.scene());
  if (!paths.render_png.empty()) {
    RADIOPT_ASSIGN_OR_RETURN(
        RasterImage image,
        RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution), camera, raster));
    RADIOPT_ASSIGN_OR_RETURN(ToneMapper mapper,
                             ToneMapper::ForSolution(solution, ToneMapOptions()));
    RADIOPT_RETURN_IF_ERROR(WritePng(mapper.Apply(image), paths.render_png));
  }
  if (!paths.falsecolor_png.empty()) {
    RADIOPT_ASSIGN_OR_RETURN(FalseColourImage image,
                             RenderFalseColour(solution, camera, raster, FalseColourOptions()));
    RADIOPT_RETURN_IF_ERROR(WritePng(image.image, paths.falsecolor_png));
  }
  if (!paths.baked_glb.empty())
    RADIOPT_RETURN_IF_ERROR(WriteBakedGlb(solution, paths.baked_glb, BakedGltfOptions()));
  return OkStatus();
}

}  // namespace radiopt
