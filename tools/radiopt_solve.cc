// radiopt_solve: hierarchical radiosity for a glTF scene, with optional
// calculation points and EN 12464-1 grids. Writes DIR/solution.json (schema
// in the README) and, unless --noimages, DIR/render.png, DIR/falsecolor.png,
// DIR/baked.glb and one DIR/grid_<name>.png per grid.
//
//   radiopt_solve                       # the bundled default scene
//   radiopt_solve --scene=room.glb --points=points.json --out=out/room
//   radiopt_solve --scene=office.gltf --grids=office_grids.json
//
// Progress of the refinement passes and the final solve goes to stderr: one
// line rewritten in place on a terminal, plain lines otherwise
// (base/progress.h); --quiet silences it.
// Exit codes: 0 solved (also when the solver did not reach its tolerance:
// the summary says so); 1 the scene, points or output failed; 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "radiopt/base/file_util.h"
#include "radiopt/base/parallel.h"
#include "radiopt/base/progress.h"
#include "radiopt/output/grid_picture.h"
#include "radiopt/output/points_file.h"
#include "radiopt/output/solution_json.h"
#include "radiopt/output/view_outputs.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/calculation_points.h"
#include "radiopt/solve/energy_balance.h"
#include "radiopt/solve/grids_file.h"
#include "radiopt/solve/radiosity.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "glTF 2.0 scene (.gltf or .glb).");
DEFINE_string(out, "out/solve", "Output folder for solution.json (created if missing).");
DEFINE_string(points, "", "Optional points.json with calculation points.");
DEFINE_string(grids, "", "Optional grids file (EN 12464-1 calculation grids, README).");
DEFINE_double(bf_threshold, 1e-4,
              "BF refinement threshold, as a fraction of the radiated flux; in (0, 1).");
DEFINE_double(min_element_area, 1e-3, "Smallest element area to split, m^2; > 0.");
DEFINE_bool(clustering, radiopt::RefinementOptions().clustering,
            "Link from one cluster hierarchy over the input triangles (far groups of flat "
            "triangles share a link; Monte Carlo cluster coefficients; README \"Scaling\"); "
            "false pairs every facing pair of input triangles first.");
DEFINE_double(cluster_source_error_factor, radiopt::RefinementOptions().cluster_source_error_factor,
              "With --clustering: a cluster whose triangles face different ways may send its "
              "mean radiosity where the bound on that mean's error is within this fraction of "
              "the threshold, and receive where half the flux bound is (README \"Scaling\"); "
              "0 = flat clusters only; 0..1.");
DEFINE_int64(max_links, 0,
             "Budget on element and cluster links; when reached, links stay coarser (a "
             "warning says so); 0 = none; >= 0.");
DEFINE_int32(visibility_samples, 16, "Ray samples per element link; 1..1024.");
DEFINE_int32(quadrature_points, 3, "Receiver quadrature points per form factor; 1..12.");
DEFINE_double(tolerance, 1e-7, "Relative residual of the linear solve; in (0, 1).");
DEFINE_int32(max_refinement_passes, 6, "Refinement passes after the first linking; 0..100.");
DEFINE_bool(normalize_rows, true, "Normalise each leaf's row sum to its exact unoccluded value.");
DEFINE_bool(balance_columns, true,
            "Balance the transport's columns to its rows (energy conservation).");
DEFINE_int32(leaf_visibility_samples, 4,
             "Rays per (leaf, partly occluded ancestor link) for the leaves' own visibility; "
             "0 = leaves inherit the ancestor's; 0..1024.");
DEFINE_double(near_occluder_bf_factor, radiopt::RefinementOptions().near_occluder_bf_factor,
              "Split a link's end that something covers in part within 0.1 m in front of it "
              "(a wall behind a painting, a ceiling above a lamp) while its BF, with the "
              "source's brightest estimate and weighed by 4 f (1 - f) for a covered fraction "
              "f, exceeds this fraction of the threshold; 0 = off; 0..1.");
DEFINE_double(point_near_field_ratio, 1.0,
              "Calculation points and grids: split an element whose longest edge exceeds this "
              "multiple of its distance and gather its pieces' radiosity; 0 = off; >= 0.");
DEFINE_int32(point_near_field_levels, 2, "Most splits of a near element (4^levels pieces); 0..8.");
DEFINE_int32(threads, 0, "Worker threads; 0 = all hardware threads; 0..1024.");
DEFINE_bool(verbose, false, "Print the full solver summary.");
DEFINE_bool(quiet, false, "No progress output (refinement passes, final solve).");
DEFINE_bool(images, true, "Also write render.png, falsecolor.png and baked.glb.");
DEFINE_int32(image_width, 640, "Image width in pixels; 16..8192.");
DEFINE_int32(image_height, 480, "Image height in pixels; 16..8192.");

namespace {

// Every flag check, so a bad command line fails before any work is done.
bool ValidateFlags(radiopt::RadiosityOptions* options,
                   radiopt::CalculationPointOptions* point_options, std::string* error) {
  auto fail = [&](const std::string& message) {
    *error = message;
    return false;
  };
  if (FLAGS_scene.empty()) return fail("--scene must name a glTF file");
  if (FLAGS_out.empty()) return fail("--out must name a folder");
  if (!(FLAGS_bf_threshold > 0 && FLAGS_bf_threshold < 1))
    return fail("--bf_threshold=" + std::to_string(FLAGS_bf_threshold) + " must be in (0, 1)");
  if (!(FLAGS_min_element_area > 0) || !std::isfinite(FLAGS_min_element_area))
    return fail("--min_element_area=" + std::to_string(FLAGS_min_element_area) + " must be > 0");
  if (!(FLAGS_cluster_source_error_factor >= 0 && FLAGS_cluster_source_error_factor <= 1))
    return fail("--cluster_source_error_factor=" +
                std::to_string(FLAGS_cluster_source_error_factor) + " must be in [0, 1]");
  if (FLAGS_max_links < 0)
    return fail("--max_links=" + std::to_string(FLAGS_max_links) + " must be >= 0");
  if (FLAGS_visibility_samples < 1 || FLAGS_visibility_samples > 1024)
    return fail("--visibility_samples=" + std::to_string(FLAGS_visibility_samples) +
                " must be in 1..1024");
  if (FLAGS_quadrature_points < 1 || FLAGS_quadrature_points > 12)
    return fail("--quadrature_points=" + std::to_string(FLAGS_quadrature_points) +
                " must be in 1..12");
  if (!(FLAGS_tolerance > 0 && FLAGS_tolerance < 1))
    return fail("--tolerance=" + std::to_string(FLAGS_tolerance) + " must be in (0, 1)");
  if (FLAGS_max_refinement_passes < 0 || FLAGS_max_refinement_passes > 100)
    return fail("--max_refinement_passes=" + std::to_string(FLAGS_max_refinement_passes) +
                " must be in 0..100");
  if (FLAGS_leaf_visibility_samples < 0 || FLAGS_leaf_visibility_samples > 1024)
    return fail("--leaf_visibility_samples=" + std::to_string(FLAGS_leaf_visibility_samples) +
                " must be in 0..1024");
  if (!(FLAGS_near_occluder_bf_factor >= 0 && FLAGS_near_occluder_bf_factor <= 1))
    return fail("--near_occluder_bf_factor=" + std::to_string(FLAGS_near_occluder_bf_factor) +
                " must be in [0, 1]");
  if (!(FLAGS_point_near_field_ratio >= 0) || !std::isfinite(FLAGS_point_near_field_ratio))
    return fail("--point_near_field_ratio=" + std::to_string(FLAGS_point_near_field_ratio) +
                " must be a finite number >= 0");
  if (FLAGS_point_near_field_levels < 0 || FLAGS_point_near_field_levels > 8)
    return fail("--point_near_field_levels=" + std::to_string(FLAGS_point_near_field_levels) +
                " must be in 0..8");
  if (FLAGS_threads < 0 || FLAGS_threads > 1024)
    return fail("--threads=" + std::to_string(FLAGS_threads) + " must be in 0..1024");
  if (FLAGS_image_width < 16 || FLAGS_image_width > 8192)
    return fail("--image_width=" + std::to_string(FLAGS_image_width) + " must be in 16..8192");
  if (FLAGS_image_height < 16 || FLAGS_image_height > 8192)
    return fail("--image_height=" + std::to_string(FLAGS_image_height) + " must be in 16..8192");
  options->normalize_rows = FLAGS_normalize_rows;
  options->balance_columns = FLAGS_balance_columns;
  options->leaf_visibility_samples = FLAGS_leaf_visibility_samples;
  options->refinement.bf_threshold_relative = FLAGS_bf_threshold;
  options->refinement.min_element_area_m2 = FLAGS_min_element_area;
  options->refinement.clustering = FLAGS_clustering;
  options->refinement.cluster_source_error_factor = FLAGS_cluster_source_error_factor;
  options->refinement.near_occluder_bf_factor = FLAGS_near_occluder_bf_factor;
  options->refinement.max_links = FLAGS_max_links;
  options->refinement.visibility.samples = FLAGS_visibility_samples;
  options->refinement.form_factor_quadrature_points = FLAGS_quadrature_points;
  options->tolerance_relative = FLAGS_tolerance;
  options->max_refinement_passes = FLAGS_max_refinement_passes;
  options->threads = FLAGS_threads == 0 ? radiopt::HardwareThreads() : FLAGS_threads;
  point_options->near_field_ratio = FLAGS_point_near_field_ratio;
  point_options->near_field_levels = FLAGS_point_near_field_levels;
  point_options->threads = options->threads;
  return true;
}

}  // namespace

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_solve",
    "hierarchical radiosity for a glTF scene; writes solution.json and pictures.",
    "radiopt_solve [--scene=FILE] [--out=DIR] [--points=FILE] [--grids=FILE] [accuracy and output "
    "flags]",
    {{"Inputs", {"scene", "points", "grids"}},
     {"Accuracy",
      {"bf_threshold", "min_element_area", "clustering", "cluster_source_error_factor", "max_links",
       "visibility_samples", "quadrature_points", "tolerance", "max_refinement_passes",
       "normalize_rows", "balance_columns", "leaf_visibility_samples", "near_occluder_bf_factor",
       "point_near_field_ratio", "point_near_field_levels"}},
     {"Outputs", {"out", "images", "image_width", "image_height", "verbose", "quiet"}},
     {"Machine", {"threads"}}},
    {"radiopt_solve --scene=room.glb --points=points.json --out=out/room",
     "radiopt_solve --scene=testdata/office/en12464_office.gltf "
     "--grids=testdata/office/en12464_office_grids.json"}};

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage(
      "radiopt_solve --scene=FILE [--out=DIR] [--points=FILE] [--grids=FILE] [accuracy flags]");
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_solve", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_solve: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  radiopt::RadiosityOptions options;
  radiopt::CalculationPointOptions point_options;
  std::string flag_error;
  if (!ValidateFlags(&options, &point_options, &flag_error)) {
    std::cerr << "radiopt_solve: " << flag_error << "\n";
    return 2;
  }

  radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(FLAGS_scene);
  if (!scene.ok()) {
    std::cerr << scene.status().message() << "\n";
    return 1;
  }
  std::vector<radiopt::CalculationPoint> points;
  if (!FLAGS_points.empty()) {
    radiopt::StatusOr<std::vector<radiopt::CalculationPoint>> read =
        radiopt::ReadPointsFile(FLAGS_points);
    if (!read.ok()) {
      std::cerr << read.status().message() << "\n";
      return 1;
    }
    points = std::move(read).value();
  }

  std::vector<radiopt::Grid> grids;
  if (!FLAGS_grids.empty()) {
    radiopt::StatusOr<std::vector<radiopt::GridDefinition>> read =
        radiopt::ReadGridsFile(FLAGS_grids);
    if (!read.ok()) {
      std::cerr << read.status().message() << "\n";
      return 1;
    }
    radiopt::StatusOr<std::vector<radiopt::Grid>> laid_out = radiopt::LayOutGrids(*scene, *read);
    if (!laid_out.ok()) {
      std::cerr << laid_out.status().message() << "\n";
      return 1;
    }
    grids = std::move(laid_out).value();
  }

  radiopt::ProgressPrinter::Options print_options;
  print_options.terminal = radiopt::ProgressPrinter::StderrIsTerminal();
  print_options.quiet = FLAGS_quiet;
  radiopt::ProgressPrinter printer(stderr, print_options);
  options.progress = printer.Callback();
  radiopt::RadiositySummary summary;
  radiopt::StatusOr<radiopt::RadiositySolution> solution =
      radiopt::SolveRadiosity(*scene, options, &summary);
  printer.Finish();
  if (!solution.ok()) {
    std::cerr << FLAGS_scene << ": " << solution.status() << "\n";
    return 1;
  }
  std::vector<radiopt::PointIlluminance> illuminance;
  if (!points.empty()) {
    radiopt::StatusOr<std::vector<radiopt::PointIlluminance>> computed =
        radiopt::ComputePointIlluminance(*solution, points, point_options);
    if (!computed.ok()) {
      std::cerr << FLAGS_points << ": " << computed.status() << "\n";
      return 1;
    }
    illuminance = std::move(computed).value();
  }

  std::vector<radiopt::GridResult> grid_results;
  if (!grids.empty()) {
    radiopt::StatusOr<std::vector<radiopt::GridResult>> computed =
        radiopt::EvaluateGrids(*solution, grids, point_options);
    if (!computed.ok()) {
      std::cerr << FLAGS_grids << ": " << computed.status() << "\n";
      return 1;
    }
    grid_results = std::move(computed).value();
  }

  const std::string path = FLAGS_out + "/solution.json";
  radiopt::Status written = radiopt::MakeDirectories(FLAGS_out);
  if (written.ok())
    written = radiopt::WriteSolutionJson(path, *solution, summary, illuminance, grid_results);
  if (written.ok() && FLAGS_images && !grid_results.empty())
    written = radiopt::WriteGridPictures(grid_results, FLAGS_out).status();
  if (written.ok() && FLAGS_images) {
    radiopt::RasterOptions raster;
    raster.width_px = FLAGS_image_width;
    raster.height_px = FLAGS_image_height;
    written = radiopt::WriteViewOutputs(
        *solution,
        {FLAGS_out + "/render.png", FLAGS_out + "/falsecolor.png", FLAGS_out + "/baked.glb"},
        raster);
  }
  if (!written.ok()) {
    std::cerr << "radiopt_solve: " << written << "\n";
    return 1;
  }
  std::cerr << (FLAGS_verbose ? summary.FullReport() : summary.BriefReport() + "\n");
  if (summary.link_budget_reached)
    std::cerr << "radiopt_solve: warning: --max_links=" << FLAGS_max_links
              << " was reached; links were kept coarser than --bf_threshold asks\n";
  for (const radiopt::GridResult& g : grid_results) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "grid %s: %d points, mean %.1f lx, min %.1f lx, U0 %.3f, Ud %.3f\n",
                  g.grid.name.c_str(), g.statistics.points, g.statistics.mean_lux,
                  g.statistics.min_lux, g.statistics.u0, g.statistics.ud);
    std::cerr << line;
  }
  // Never silent: inside-out meshes, light that escapes, no convergence.
  for (const std::string& w :
       radiopt::SolveWarnings(*solution, summary, radiopt::ComputeEnergyBalance(*solution)))
    std::cerr << "radiopt_solve: warning: " << w << "\n";
  std::cout << "wrote " << path << "\n";
  return 0;
}
