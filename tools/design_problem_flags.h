// The design-problem flags radiopt_optimize and radiopt_studio share
// (--max_iterations, --bf_threshold, --min_element_area, --threads,
// --clustering, --cluster_source_error_factor, --max_links,
// --near_occluder_bf_factor): one check with
// one message per flag, and the DesignProblemOptions they give. The
// refinement flags a tool does not define keep RefinementOptions' defaults.
// Each tool DEFINEs the flags itself (tools/tool_help.h lists a tool's own
// flags) and passes their values here.
//
//   radiopt::DesignProblemOptions options;
//   if (!radiopt_tools::DesignProblemOptionsFromFlags("radiopt_studio", {FLAGS_max_iterations,
//       FLAGS_bf_threshold, FLAGS_min_element_area, FLAGS_threads}, &options)) return 2;
#ifndef RADIOPT_TOOLS_DESIGN_PROBLEM_FLAGS_H_
#define RADIOPT_TOOLS_DESIGN_PROBLEM_FLAGS_H_

#include <cstdint>
#include <iostream>

#include "radiopt/base/parallel.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/optimize/design_problem.h"

namespace radiopt_tools {

struct DesignProblemFlags {
  int max_iterations;       // -1 = goals.json's, else 0..100000.
  double bf_threshold;      // (0, 1).
  double min_element_area;  // m², > 0.
  int threads;              // 0 = all hardware threads, else 1..1024.
  bool clustering = radiopt::RefinementOptions().clustering;
  int64_t max_links = 0;  // >= 0, 0 = none.
  // RefinementOptions::cluster_source_error_factor, in [0, 1].
  double cluster_source_error_factor = radiopt::RefinementOptions().cluster_source_error_factor;
  // RefinementOptions::near_occluder_bf_factor, in [0, 1].
  double near_occluder_bf_factor = radiopt::RefinementOptions().near_occluder_bf_factor;
};

// False (after printing "TOOL: --flag=value must be ..." to stderr) for a
// value out of range; the tool then exits 2.
inline bool DesignProblemOptionsFromFlags(const char* tool, const DesignProblemFlags& flags,
                                          radiopt::DesignProblemOptions* options) {
  if (flags.max_iterations < -1 || flags.max_iterations > 100000) {
    std::cerr << tool << ": --max_iterations=" << flags.max_iterations
              << " must be -1 or in 0..100000\n";
    return false;
  }
  if (!(flags.bf_threshold > 0 && flags.bf_threshold < 1)) {
    std::cerr << tool << ": --bf_threshold=" << flags.bf_threshold << " must be in (0, 1)\n";
    return false;
  }
  if (!(flags.min_element_area > 0)) {
    std::cerr << tool << ": --min_element_area=" << flags.min_element_area << " must be > 0\n";
    return false;
  }
  if (flags.threads < 0 || flags.threads > 1024) {
    std::cerr << tool << ": --threads=" << flags.threads << " must be in 0..1024\n";
    return false;
  }
  if (flags.max_links < 0) {
    std::cerr << tool << ": --max_links=" << flags.max_links << " must be >= 0\n";
    return false;
  }
  if (!(flags.cluster_source_error_factor >= 0 && flags.cluster_source_error_factor <= 1)) {
    std::cerr << tool << ": --cluster_source_error_factor=" << flags.cluster_source_error_factor
              << " must be in [0, 1]\n";
    return false;
  }
  if (!(flags.near_occluder_bf_factor >= 0 && flags.near_occluder_bf_factor <= 1)) {
    std::cerr << tool << ": --near_occluder_bf_factor=" << flags.near_occluder_bf_factor
              << " must be in [0, 1]\n";
    return false;
  }
  options->radiosity.refinement.clustering = flags.clustering;
  options->radiosity.refinement.max_links = flags.max_links;
  options->radiosity.refinement.cluster_source_error_factor = flags.cluster_source_error_factor;
  options->radiosity.refinement.near_occluder_bf_factor = flags.near_occluder_bf_factor;
  options->radiosity.threads = flags.threads == 0 ? radiopt::HardwareThreads() : flags.threads;
  options->radiosity.refinement.bf_threshold_relative = flags.bf_threshold;
  options->radiosity.refinement.min_element_area_m2 = flags.min_element_area;
  return true;
}

}  // namespace radiopt_tools

#endif  // RADIOPT_TOOLS_DESIGN_PROBLEM_FLAGS_H_
