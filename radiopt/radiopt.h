// radiopt: the public API in one header.
//
//   #include <radiopt/radiopt.h>
//   find_package(radiopt REQUIRED)
//   target_link_libraries(app PRIVATE radiopt::radiopt)
//
// Stages in pipeline order: base (Status, Eigen aliases, files), scene
// (Scene, SceneBuilder, glTF reader), hierarchy (element trees, form
// factors, visibility, links), solve (hierarchical radiosity, calculation
// points, surface statistics), perception (luminance -> brightness,
// adaptation), output (points.json, solution.json).
#ifndef RADIOPT_RADIOPT_H_
#define RADIOPT_RADIOPT_H_

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/base/file_util.h"
#include "radiopt/scene/scene.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/hierarchy/element_tree.h"
#include "radiopt/hierarchy/form_factor.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/hierarchy/visibility.h"
#include "radiopt/solve/block_solver.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/dense_reference.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/solve/surface_statistics.h"
#include "radiopt/solve/transport.h"
#include "radiopt/perception/brightness.h"
#include "radiopt/output/points_file.h"
#include "radiopt/output/solution_json.h"

#endif  // RADIOPT_RADIOPT_H_
