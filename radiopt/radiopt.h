// radiopt: the public API in one header.
//
//   #include <radiopt/radiopt.h>
//   find_package(radiopt REQUIRED)
//   target_link_libraries(app PRIVATE radiopt::radiopt)
//
// Stages in pipeline order: base (Status, Eigen aliases), scene (Scene,
// SceneBuilder, glTF reader), hierarchy (element trees, form factors,
// visibility, links), solve (hierarchical radiosity, calculation points).
#ifndef RADIOPT_RADIOPT_H_
#define RADIOPT_RADIOPT_H_

#include "radiopt/base/status.h"
#include "radiopt/base/types.h"
#include "radiopt/scene/scene.h"

#endif  // RADIOPT_RADIOPT_H_
