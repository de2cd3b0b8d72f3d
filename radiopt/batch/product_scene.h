// A task's scene with its products (batch/): a copy of the task's glTF in
// which the lights of each photometry selector use the task's product file.
//
// Written into the task's folder F (files written atomically; the folder
// itself is the task's attempt folder, renamed whole when the task ends):
//   F/scene.gltf             the glTF with extras.radiopt.photometry of the
//                            chosen lights set to "products/K/<file name>"
//                            (K = the selector's place in the manifest)
//   F/products/K/<file>      the product file, and its tilt file if an IES
//                            file names one (TILT=<file>)
//   F/<uri>                  every other file the glTF refers to (buffers,
//                            images, the other lights' photometry and tilt
//                            files), copied to the same relative path, since
//                            the glTF reader reads only files beside the glTF
// Only .gltf (JSON) scenes; a .glb is an error (PlanBatch says so first).
// optimized.gltf, written beside scene.gltf by radiopt_optimize, refers to
// the same products/K/ files, so it reads back from the task folder.
//
// Thread safety: reentrant; different tasks may write concurrently.
#ifndef RADIOPT_BATCH_PRODUCT_SCENE_H_
#define RADIOPT_BATCH_PRODUCT_SCENE_H_

#include <string>

#include "radiopt/base/status.h"
#include "radiopt/batch/manifest.h"

namespace radiopt {

// Writes the task's scene as above and returns the path of F/scene.gltf.
// Errors name the scene, the selector or the file that could not be used.
StatusOr<std::string> WriteProductScene(const BatchTask& task, const std::string& folder);

}  // namespace radiopt

#endif  // RADIOPT_BATCH_PRODUCT_SCENE_H_
