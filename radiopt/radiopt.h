// radiopt: the public API in one header.
//
//   #include <radiopt/radiopt.h>
//   find_package(radiopt REQUIRED)
//   target_link_libraries(app PRIVATE radiopt::radiopt)
//
// Stages in pipeline order: base (Status, Eigen aliases, files), photometry
// (IES LM-63 and EULUMDAT readers, intensity tables I(C, γ)), scene
// (Scene, SceneBuilder, glTF reader), hierarchy (element trees, form
// factors, visibility, links), solve (hierarchical radiosity, calculation
// points, surface statistics), reference (an unbiased Monte Carlo light
// tracer to check the engine against), perception (luminance -> brightness,
// adaptation), objective (design space, lighting model with influence
// factors, objective terms), optimize (goals.json, design problem, Ceres
// BFGS), output (points.json, solution.json, report.json, glTF write-back,
// images, false colour, baked .glb, frames), batch (manifests, task runs,
// merge, Slurm / Kubernetes job scripts), bench (the benchmark harness:
// suites, error metrics, targets), studio (the HTTP API and background
// optimisation behind radiopt_studio).
#ifndef RADIOPT_RADIOPT_H_
#define RADIOPT_RADIOPT_H_

#include "radiopt/base/file_util.h"
#include "radiopt/base/format.h"
#include "radiopt/base/progress.h"
#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/batch/cluster_scripts.h"
#include "radiopt/batch/manifest.h"
#include "radiopt/batch/merge.h"
#include "radiopt/batch/task_run.h"
#include "radiopt/bench/bench.h"
#include "radiopt/bench/child_process.h"
#include "radiopt/bench/metrics.h"
#include "radiopt/bench/targets.h"
#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/objective/design_space.h"
#include "radiopt/objective/gradient_check.h"
#include "radiopt/objective/grid_terms.h"
#include "radiopt/objective/lighting_model.h"
#include "radiopt/objective/objective_terms.h"
#include "radiopt/objective/terms.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/baked_gltf.h"
#include "radiopt/output/false_colour.h"
#include "radiopt/output/frame_renderer.h"
#include "radiopt/output/gltf_writer.h"
#include "radiopt/output/grid_picture.h"
#include "radiopt/output/image.h"
#include "radiopt/output/optimization_outputs.h"
#include "radiopt/output/points_file.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/output/report_json.h"
#include "radiopt/output/solution_json.h"
#include "radiopt/output/tone_map.h"
#include "radiopt/output/view_outputs.h"
#include "radiopt/perception/brightness.h"
#include "radiopt/photometry/photometric_table.h"
#include "radiopt/photometry/photometry_reader.h"
#include "radiopt/reference/light_tracer.h"
#include "radiopt/reference/reference_json.h"
#include "radiopt/scene/crop.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/block_solver.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/dense_reference.h"
#include "radiopt/solve/grids.h"
#include "radiopt/solve/grids_file.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"
#include "radiopt/solve/transport.h"
#include "radiopt/studio/studio_server.h"
#include "radiopt/studio/studio_session.h"

#endif  // RADIOPT_RADIOPT_H_
