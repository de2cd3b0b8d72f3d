// radiopt_reference: an unbiased Monte Carlo reference for a glTF scene
// (forward light tracing, reference/light_tracer.h), and radiopt's error
// against it. Writes DIR/reference.json (reference/reference_json.h).
//
//   radiopt_reference --scene=room.gltf --photons=40000000 --out=out/truth
//   radiopt_solve --scene=room.gltf --out=out/room
//   radiopt_reference --scene=room.gltf --compare=out/room/solution.json
//   radiopt_reference --scene=office.gltf --grids=office_grids.json \
//                     --compare=out/office/solution.json     # calculation points too
//
// Exit codes: 0 traced (and compared); 1 the scene, the solution or the
// output failed; 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/output/points_file.h"
#include "radiopt/reference/light_tracer.h"
#include "radiopt/reference/reference_json.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/grids_file.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "glTF 2.0 scene (.gltf or .glb).");
DEFINE_string(compare, "",
              "Optional solution.json of radiopt_solve for the same scene: adds each surface's "
              "engine value and relative error, and the area-weighted relative L1 error.");
DEFINE_string(points, "",
              "Optional points.json (the radiopt_solve format): also estimates the illuminance "
              "at these points by backward path tracing.");
DEFINE_string(grids, "",
              "Optional grids.json (the radiopt_solve format): also estimates the illuminance at "
              "every grid point.");
DEFINE_int64(paths_per_point, 65536, "Paths per calculation point over all batches; >= batches.");
DEFINE_string(out, "out/reference", "Output folder for reference.json (created if missing).");
DEFINE_int64(photons, 4000000, "Photons over all batches; >= batches.");
DEFINE_int32(batches, 32, "Independent batches for the standard errors; 2..1024.");
DEFINE_uint64(seed, 1, "Seed; the same seed, photons and batches repeat every tally exactly.");
DEFINE_int32(threads, 0, "Worker threads; 0 = all hardware threads; 0..1024.");

namespace {

const radiopt_tools::ToolHelp kHelp{
    "radiopt_reference",
    "an unbiased Monte Carlo light-tracing reference for a scene, and radiopt's error against it.",
    "radiopt_reference [--scene=FILE] [--compare=solution.json] [--points=FILE] [--grids=FILE] "
    "[--out=DIR] [--photons=N] [--paths_per_point=N]",
    {{"Inputs", {"scene", "compare", "points", "grids"}},
     {"Accuracy", {"photons", "batches", "seed", "paths_per_point"}},
     {"Outputs", {"out"}},
     {"Machine", {"threads"}}},
    {"radiopt_reference --scene=room.gltf --compare=out/solve/solution.json --photons=40000000"}};

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_reference", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_reference: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  radiopt::LightTracerOptions options;
  options.photons = FLAGS_photons;
  options.batches = FLAGS_batches;
  options.seed = FLAGS_seed;
  options.threads = FLAGS_threads;
  options.paths_per_point = FLAGS_paths_per_point;
  if (FLAGS_batches < 2 || FLAGS_batches > 1024) {
    std::cerr << "radiopt_reference: --batches=" << FLAGS_batches << " must be in 2..1024\n";
    return 2;
  }
  if (FLAGS_photons < FLAGS_batches) {
    std::cerr << "radiopt_reference: --photons=" << FLAGS_photons << " must be >= --batches ("
              << FLAGS_batches << ")\n";
    return 2;
  }
  if (FLAGS_paths_per_point < FLAGS_batches) {
    std::cerr << "radiopt_reference: --paths_per_point=" << FLAGS_paths_per_point
              << " must be >= --batches (" << FLAGS_batches << ")\n";
    return 2;
  }
  if (FLAGS_threads < 0 || FLAGS_threads > 1024) {
    std::cerr << "radiopt_reference: --threads=" << FLAGS_threads << " must be in 0..1024\n";
    return 2;
  }
  if (FLAGS_out.empty()) {
    std::cerr << "radiopt_reference: --out must not be empty\n";
    return 2;
  }
  const radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(FLAGS_scene);
  if (!scene.ok()) {
    std::cerr << "radiopt_reference: cannot read --scene=" << FLAGS_scene << ":\n"
              << scene.status().message() << "\n";
    return 1;
  }
  std::vector<radiopt::ReferencePoint> points;
  auto add_points = [&points](const std::vector<radiopt::CalculationPoint>& from) {
    for (const radiopt::CalculationPoint& p : from)
      points.push_back(radiopt::ReferencePoint{p.name, p.position_m, p.normal});
  };
  if (!FLAGS_points.empty()) {
    const radiopt::StatusOr<std::vector<radiopt::CalculationPoint>> read =
        radiopt::ReadPointsFile(FLAGS_points);
    if (!read.ok()) {
      std::cerr << "radiopt_reference: --points=" << FLAGS_points << ": " << read.status().message()
                << "\n";
      return 1;
    }
    add_points(*read);
  }
  if (!FLAGS_grids.empty()) {
    const radiopt::StatusOr<std::vector<radiopt::GridDefinition>> definitions =
        radiopt::ReadGridsFile(FLAGS_grids);
    if (!definitions.ok()) {
      std::cerr << "radiopt_reference: --grids=" << FLAGS_grids << ": "
                << definitions.status().message() << "\n";
      return 1;
    }
    const radiopt::StatusOr<std::vector<radiopt::Grid>> grids =
        radiopt::LayOutGrids(*scene, *definitions);
    if (!grids.ok()) {
      std::cerr << "radiopt_reference: --grids=" << FLAGS_grids << ": " << grids.status().message()
                << "\n";
      return 1;
    }
    for (const radiopt::Grid& grid : *grids) add_points(grid.points);
  }
  const radiopt::StatusOr<radiopt::ReferenceResult> reference =
      radiopt::TraceReference(*scene, options, points);
  if (!reference.ok()) {
    std::cerr << "radiopt_reference: " << reference.status().message() << "\n";
    return 1;
  }
  std::vector<double> engine_lux;
  radiopt::ReferenceComparison comparison;
  const bool compare = !FLAGS_compare.empty();
  if (compare) {
    radiopt::StatusOr<std::vector<double>> lux =
        radiopt::ReadSolutionSurfaceLux(FLAGS_compare, *reference);
    if (!lux.ok()) {
      std::cerr << "radiopt_reference: --compare: " << lux.status().message() << "\n";
      return 1;
    }
    engine_lux = std::move(lux).value();
    radiopt::StatusOr<radiopt::ReferenceComparison> c =
        radiopt::CompareWithReference(*reference, engine_lux);
    if (!c.ok()) {
      std::cerr << "radiopt_reference: --compare=" << FLAGS_compare << ": " << c.status().message()
                << "\n";
      return 1;
    }
    comparison = *c;
  }
  std::vector<double> engine_point_lux;
  radiopt::PointComparison point_comparison;
  const bool compare_points = compare && !reference->points.empty();
  if (compare_points) {
    radiopt::StatusOr<std::vector<double>> lux =
        radiopt::ReadSolutionPointLux(FLAGS_compare, *reference);
    if (!lux.ok()) {
      std::cerr << "radiopt_reference: --compare: " << lux.status().message() << "\n";
      return 1;
    }
    engine_point_lux = std::move(lux).value();
    radiopt::StatusOr<radiopt::PointComparison> c =
        radiopt::ComparePointsWithReference(*reference, engine_point_lux);
    if (!c.ok()) {
      std::cerr << "radiopt_reference: --compare=" << FLAGS_compare << ": " << c.status().message()
                << "\n";
      return 1;
    }
    point_comparison = *c;
  }
  const std::string path = FLAGS_out + "/reference.json";
  radiopt::Status written = radiopt::MakeDirectories(FLAGS_out);
  if (written.ok())
    written = radiopt::WriteFileAtomically(
        path,
        radiopt::ReferenceToJson(
            *reference, options,
            radiopt::EngineValues{compare ? &engine_lux : nullptr, compare ? &comparison : nullptr,
                                  compare_points ? &engine_point_lux : nullptr,
                                  compare_points ? &point_comparison : nullptr}));
  if (!written.ok()) {
    std::cerr << "radiopt_reference: " << written.message() << "\n";
    return 1;
  }
  const radiopt::ReferenceResult& r = *reference;
  std::printf(
      "reference: %lld photons, %.2f s; emitted %.6g lm, absorbed %.6g lm front + %.6g lm "
      "back, escaped %.6g lm (absorbed/emitted %.5f ± %.5f)\n",
      static_cast<long long>(r.photons), r.time_s, r.emitted_flux_lm, r.absorbed_front_lm,
      r.absorbed_back_lm, r.escaped_lm, r.absorbed_front_lm / r.emitted_flux_lm,
      r.absorbed_fraction_standard_error);
  if (compare)
    std::printf(
        "radiopt vs reference: area-weighted L1 %.3f %%, signed %+.3f %% (reference's own "
        "error %.4f %%)\n",
        100.0 * comparison.l1_relative, 100.0 * comparison.signed_relative,
        100.0 * comparison.reference_standard_error_relative);
  if (!r.points.empty())
    std::printf("reference points: %zu, %lld paths each\n", r.points.size(),
                static_cast<long long>(options.paths_per_point));
  if (compare_points)
    std::printf(
        "radiopt points vs reference: RMS %.3f %%, max %.3f %% at '%s' (%d points; "
        "reference's own error %.3f %% RMS)\n",
        100.0 * point_comparison.rms_relative, 100.0 * point_comparison.max_abs_relative,
        point_comparison.max_point.c_str(), point_comparison.compared,
        100.0 * point_comparison.reference_standard_error_rms_relative);
  std::printf("wrote %s\n", path.c_str());
  return 0;
}
