// The solved room as a self-contained, pre-lit .glb (output/): open it in any
// glTF viewer and walk through the radiosity solution without a renderer.
//
// One mesh node per Scene surface (named after it), one primitive each: the
// leaf triangles of its element trees, unindexed (3 vertices per leaf), with
// POSITION, NORMAL and COLOR_0. COLOR_0 is the display-mapped colour of
// tone_map.h (Tumblin-Rushmeier or exposure), as LINEAR float RGB in [0, 1]
// (glTF requires linear vertex colours; viewers apply sRGB on output), from
// the same smoothed corner values the rasteriser uses (rasterizer.h
// SmoothLeafCornerValues), so the .glb and render.png agree. The material is
// white and KHR_materials_unlit, so viewers show the baked colours as they
// are. Lights are written as KHR_lights_punctual with their current output:
// intensity = on-axis candela (spot Φ (n+1)/(2π), point Φ/(4π), the glTF
// reader's convention), spot nodes turned so that their −Z is the beam axis,
// cones where cos^n θ = 0.9 (inner) and 0.1 (outer) and the exponent kept in
// node extras {"radiopt": {"exponent": n}}; the lights are informational
// (the colours already contain their light).
//
//   Status s = WriteBakedGlb(solution, "out/baked.glb", BakedGltfOptions());
//
// Errors: InvalidArgument when the path does not end in .glb or the tone
// map options are bad; Internal when tinygltf cannot serialise; Unavailable
// when writing fails (WriteFileAtomically). Messages start with the path.
// Thread safety: reentrant.
#ifndef RADIOPT_OUTPUT_BAKED_GLTF_H_
#define RADIOPT_OUTPUT_BAKED_GLTF_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/output/tone_map.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct BakedGltfOptions {
  ToneMapOptions tone_map;
  // false: flat colour per leaf (shows the element mesh).
  bool smooth_shading = true;
};

// The .glb file contents.
StatusOr<std::string> BakedGlb(const RadiositySolution& solution, const BakedGltfOptions& options);
// Writes BakedGlb atomically to `path` (must end in .glb).
Status WriteBakedGlb(const RadiositySolution& solution, const std::string& path,
                     const BakedGltfOptions& options);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_BAKED_GLTF_H_
