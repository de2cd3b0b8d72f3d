// radiopt_optimize: goal-based lighting design. Reads a glTF scene and a
// goals.json, finds the light outputs, reflectances, spot aims and beam
// widths that best meet the goals (Ceres line-search BFGS on influence-factor
// gradients), and writes DIR/report.json, DIR/solution.json (the final design
// solved on a freshly refined hierarchy, with goals.json's grids),
// DIR/optimized.gltf and, unless --noimages, DIR/before.png, after.png,
// falsecolor_after.png, baked.glb and one grid_<name>.png per grid;
// with --frames=FRAMES, FRAMES/frame_0000.png, frame_0001.png, ... one render
// per BFGS iteration (0 = the initial design), for watching the run or
// making a video.
//
//   radiopt_optimize                      # default scene and goals
//   radiopt_optimize --scene=room.glb --goals=goals.json --out=out/room
//   radiopt_optimize --frames=out/frames && \
//     ffmpeg -framerate 10 -i out/frames/frame_%04d.png -pix_fmt yuv420p run.mp4
//
// When a goal holds in the optimiser's model but not on the fresh solve, the
// design is optimised again on a hierarchy refined for it (--rounds).
//
// Progress (refinement, shadow rays, influence factors, BFGS iterations)
// goes to stderr: one line rewritten in place on a terminal, plain lines
// otherwise (base/progress.h); --quiet silences it. Ctrl-C stops at the end
// of the current iteration and writes the best design so far.
// Exit codes: 0 done (also when a goal stays unmet: the report says which);
// 1 bad scene/goals or a failed write; 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/base/progress.h"
#include "radiopt/base/timing.h"
#include "radiopt/hierarchy/links.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/frame_renderer.h"
#include "radiopt/output/optimization_outputs.h"
#include "radiopt/output/optimization_rounds.h"
#include "radiopt/output/report_json.h"
#include "radiopt/output/view_outputs.h"
#include "radiopt/scene/crop.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/energy_balance.h"
#include "tools/design_problem_flags.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "glTF 2.0 scene (.gltf or .glb).");
DEFINE_string(goals, RADIOPT_TESTDATA_DIR "/goals/default.json",
              "goals.json with the design goals.");
DEFINE_string(crop_box, "",
              "Optimise only the part of the scene inside the box x0,y0,z0,x1,y1,z1 (m; one room "
              "of a building, scene/crop.h); empty = the whole scene.");
DEFINE_string(out, "out/optimize", "Output folder (created if missing).");
DEFINE_int32(max_iterations, -1,
             "BFGS iterations; -1 = goals.json's solver.max_iterations; 0..100000.");
DEFINE_int32(rounds, 2,
             "Optimisations at most: when a goal holds in the optimiser's model but not on the "
             "fresh solve of its design, optimise again from that design on a hierarchy refined "
             "for it; 1 = never; 1..10.");
DEFINE_double(bf_threshold, 1e-4,
              "BF refinement threshold (fraction of radiated flux); in (0, 1).");
DEFINE_double(min_element_area, 1e-3, "Smallest element area to split, m^2; > 0.");
DEFINE_bool(clustering, radiopt::RefinementOptions().clustering,
            "Link from one cluster hierarchy over the input triangles (far groups of flat "
            "triangles share a link; Monte Carlo cluster coefficients; README \"Scaling\"); "
            "false pairs every facing pair of input triangles first.");
DEFINE_int64(max_links, 0,
             "Budget on element and cluster links; when reached, links stay coarser (a "
             "warning says so); 0 = none; >= 0.");
DEFINE_double(cluster_source_error_factor, radiopt::RefinementOptions().cluster_source_error_factor,
              "With --clustering: a cluster whose triangles face different ways may send its "
              "mean radiosity where the bound on that mean's error is within this fraction of "
              "the threshold, and receive where half the flux bound is (README \"Scaling\"); "
              "0 = flat clusters only; 0..1.");
DEFINE_double(near_occluder_bf_factor, radiopt::RefinementOptions().near_occluder_bf_factor,
              "Split a link's end that something covers in part within 0.1 m in front of it "
              "(a wall behind a painting, a ceiling above a lamp) while its BF, weighed by "
              "4 f (1 - f) for a covered fraction f, exceeds this fraction of the threshold "
              "(radiopt_solve's flag); 0 = off; 0..1.");
DEFINE_int32(threads, 0, "Worker threads; 0 = all hardware threads; 0..1024.");
DEFINE_bool(quiet, false, "No progress output (refinement, influence factors, iterations).");
DEFINE_bool(images, true, "Also write before.png, after.png, falsecolor_after.png and baked.glb.");
DEFINE_int32(image_width, 640, "Image width in pixels (pictures and frames); 16..8192.");
DEFINE_int32(image_height, 480, "Image height in pixels (pictures and frames); 16..8192.");
DEFINE_string(frames, "",
              "Folder for one render per BFGS iteration, frame_0000.png (the initial design), "
              "frame_0001.png, ...; empty = none.");

namespace {

std::atomic<bool> g_cancel{false};

void HandleInterrupt(int) { g_cancel.store(true); }

}  // namespace

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_optimize",
    "finds the light outputs, reflectances, aims and beams that best meet goals.json.",
    "radiopt_optimize [--scene=FILE] [--goals=FILE] [--out=DIR] [--max_iterations=N] "
    "[--frames=DIR]",
    {{"Inputs", {"scene", "goals", "crop_box"}},
     {"Optimiser and accuracy",
      {"max_iterations", "rounds", "bf_threshold", "min_element_area", "clustering",
       "cluster_source_error_factor", "max_links", "near_occluder_bf_factor"}},
     {"Outputs", {"out", "images", "image_width", "image_height", "frames", "quiet"}},
     {"Machine", {"threads"}}},
    {"radiopt_optimize --goals=testdata/goals/clear.json --out=out/clear",
     "radiopt_optimize --scene=room.glb --goals=room_goals.json --frames=out/frames"}};

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage(
      "radiopt_optimize --scene=FILE --goals=FILE [--out=DIR] [--max_iterations=N] [--frames=DIR]");
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_optimize", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_optimize: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  if (FLAGS_scene.empty() || FLAGS_goals.empty() || FLAGS_out.empty()) {
    std::cerr << "radiopt_optimize: --scene, --goals and --out must not be empty\n";
    return 2;
  }
  radiopt::DesignProblemOptions options;
  if (!radiopt_tools::DesignProblemOptionsFromFlags(
          "radiopt_optimize",
          {FLAGS_max_iterations, FLAGS_bf_threshold, FLAGS_min_element_area, FLAGS_threads,
           FLAGS_clustering, FLAGS_max_links, FLAGS_cluster_source_error_factor,
           FLAGS_near_occluder_bf_factor},
          &options))
    return 2;
  if (FLAGS_rounds < 1 || FLAGS_rounds > 10) {
    std::cerr << "radiopt_optimize: --rounds=" << FLAGS_rounds << " must be in 1..10\n";
    return 2;
  }
  if (FLAGS_image_width < 16 || FLAGS_image_width > 8192) {
    std::cerr << "radiopt_optimize: --image_width=" << FLAGS_image_width
              << " must be in 16..8192\n";
    return 2;
  }
  if (FLAGS_image_height < 16 || FLAGS_image_height > 8192) {
    std::cerr << "radiopt_optimize: --image_height=" << FLAGS_image_height
              << " must be in 16..8192\n";
    return 2;
  }
  radiopt::RasterOptions raster;
  raster.width_px = FLAGS_image_width;
  raster.height_px = FLAGS_image_height;
  radiopt::ProgressPrinter::Options print_options;
  print_options.terminal = radiopt::ProgressPrinter::StderrIsTerminal();
  print_options.quiet = FLAGS_quiet;
  radiopt::ProgressPrinter printer(stderr, print_options);
  const auto start = std::chrono::steady_clock::now();

  radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(FLAGS_scene);
  if (!scene.ok()) {
    std::cerr << scene.status().message() << "\n";
    return 1;
  }
  if (!FLAGS_crop_box.empty()) {
    radiopt::AxisAlignedBox box;
    double* c[6] = {&box.min_m.x(), &box.min_m.y(), &box.min_m.z(),
                    &box.max_m.x(), &box.max_m.y(), &box.max_m.z()};
    char tail = 0;
    if (std::sscanf(FLAGS_crop_box.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf%c", c[0], c[1], c[2], c[3],
                    c[4], c[5], &tail) != 6) {
      std::cerr << "radiopt_optimize: --crop_box='" << FLAGS_crop_box
                << "' must be six numbers x0,y0,z0,x1,y1,z1\n";
      return 2;
    }
    radiopt::CropSummary cropped;
    scene = radiopt::CropScene(*scene, box, FLAGS_scene + " --crop_box", &cropped);
    if (!scene.ok()) {
      std::cerr << scene.status().message() << "\n";
      return 1;
    }
    std::cerr << "radiopt_optimize: cropped to " << radiopt::ToString(box) << ": "
              << cropped.surfaces_kept << " surfaces kept (" << cropped.triangles_clipped
              << " triangles clipped), " << cropped.surfaces_dropped << " dropped; "
              << cropped.lights_kept << " lights kept, " << cropped.lights_dropped
              << " dropped; light crossing the box is ignored\n";
  }
  radiopt::StatusOr<radiopt::Goals> goals = radiopt::ReadGoalsFile(FLAGS_goals, *scene);
  if (!goals.ok()) {
    std::cerr << goals.status().message() << "\n";
    return 1;
  }
  radiopt::OptimizerOptions optimizer = goals->optimizer;
  if (FLAGS_max_iterations >= 0) optimizer.max_iterations = FLAGS_max_iterations;

  options.radiosity.progress = printer.Callback();
  options.model.progress = printer.Callback();
  radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> built =
      radiopt::BuildDesignProblem(*scene, *goals, options);
  printer.Finish();
  if (!built.ok()) {
    std::cerr << FLAGS_goals << ": " << built.status() << "\n";
    return 1;
  }
  // The first round's problem keeps the initial design (before.png).
  const radiopt::DesignProblem& first = **built;
  const radiopt::DesignProblem* current = &first;
  const radiopt::DesignSpace& space = first.model->space();
  {
    char line[256];
    std::snprintf(line, sizeof line,
                  "%zu variables (%d design entries), %zu terms, %d leaves, %lld links",
                  space.variables().size(), space.size(), first.objective->terms().size(),
                  first.model->leaf_count(), static_cast<long long>(first.initial_solve.links));
    printer.Message(line);
  }

  // Frames: the view's geometry is rasterised once here; each iteration
  // only re-shades it with the lighting model's per-channel radiosity at
  // the accepted design (memoised: no extra solve).
  std::unique_ptr<radiopt::FrameRenderer> frames;
  if (!FLAGS_frames.empty()) {
    radiopt::Status made = radiopt::MakeDirectories(FLAGS_frames);
    if (!made.ok()) {
      std::cerr << "radiopt_optimize: --frames: " << made << "\n";
      return 1;
    }
    radiopt::StatusOr<radiopt::FrameRenderer> renderer = radiopt::FrameRenderer::Create(
        first.model->solution(), radiopt::ViewCamera(*scene), raster, radiopt::ToneMapOptions());
    if (!renderer.ok()) {
      std::cerr << "radiopt_optimize: --frames: " << renderer.status() << "\n";
      return 1;
    }
    frames = std::make_unique<radiopt::FrameRenderer>(std::move(renderer).value());
  }
  int frames_written = 0, last_frame = -1;
  double frame_time_s = 0.0;
  radiopt::Status frame_error;

  optimizer.cancel = &g_cancel;
  optimizer.callback = [&](const radiopt::IterationReport& it) {
    // Frames show the first round (later rounds have other leaves).
    if (frames && current == &first && it.iteration > last_frame) {
      const auto frame_start = std::chrono::steady_clock::now();
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%04d.png", it.iteration);
      const std::string path = FLAGS_frames + name;
      radiopt::StatusOr<const radiopt::LightingState*> state =
          current->model->Evaluate(it.x, /*with_gradient=*/false);
      frame_error = state.ok() ? frames->WritePng((*state)->radiosity_rgb_lm_per_m2, path)
                               : radiopt::Status(state.status().code(),
                                                 path + ": " + state.status().message());
      if (!frame_error.ok()) return false;  // Stops the run; reported below.
      last_frame = it.iteration;
      ++frames_written;
      frame_time_s += radiopt::SecondsSince(frame_start);
    }
    if (FLAGS_quiet) return true;
    const std::string detail = current->ProgressLine(it);
    printer.Update({"BFGS iteration", it.iteration, optimizer.max_iterations, detail, false});
    return true;
  };
  std::signal(SIGINT, HandleInterrupt);
  radiopt::RoundsOptions rounds;
  rounds.max_rounds = FLAGS_rounds;
  rounds.on_round_start = [&](int round, const radiopt::DesignProblem& problem) {
    current = &problem;
    if (round > 1)
      printer.Message("round " + std::to_string(round) +
                      ": a goal holds in the optimiser's model but not on the fresh solve; "
                      "optimising again from this design on a hierarchy refined for it");
  };
  rounds.on_optimized = [&](int, const radiopt::OptimizerSummary& summary) {
    printer.Finish();
    if (summary.model_counters.unconverged_radiosity_solves +
            summary.model_counters.unconverged_influence_solves >
        0)
      std::cerr << "radiopt_optimize: warning: "
                << summary.model_counters.unconverged_radiosity_solves << " radiosity and "
                << summary.model_counters.unconverged_influence_solves
                << " influence solves stopped above their tolerance (max_solver_iterations); "
                   "the optimiser's values and gradients are less accurate than asked for "
                   "(report.json unconverged_*)\n";
  };
  rounds.on_round_end = [&](int round, const radiopt::OptimizerSummary& summary,
                            const radiopt::FinalDesignCheck& fresh) {
    printer.Finish();
    for (size_t g = 0; g < summary.goals.size(); ++g) {
      char line[256];
      std::snprintf(line, sizeof line, "%s%s: %.4g on the fresh solve (model %.4g) -> %s",
                    round > 1 ? ("round " + std::to_string(round) + ": ").c_str() : "",
                    fresh.goals[g].label.c_str(), fresh.goals[g].final_value,
                    summary.goals[g].final_value, fresh.goals[g].satisfied ? "met" : "NOT met");
      printer.Message(line);
    }
  };
  radiopt::StatusOr<radiopt::OptimizationRounds> done =
      radiopt::OptimizeInRounds(std::move(built).value(), *goals, options, optimizer, rounds);
  printer.Finish();
  std::signal(SIGINT, SIG_DFL);
  if (!frame_error.ok()) {
    std::cerr << "radiopt_optimize: --frames: " << frame_error << "\n";
    return 1;
  }
  if (!done.ok()) {
    std::cerr << "radiopt_optimize: " << done.status() << "\n";
    return 1;
  }
  const radiopt::OptimizerSummary& summary = done->summary;
  const radiopt::FinalDesignCheck& fresh = *done->fresh;
  if (frames_written > 0) {
    char line[160];
    std::snprintf(line, sizeof line, "wrote %d frames to %s, %.1f ms per frame", frames_written,
                  FLAGS_frames.c_str(), 1e3 * frame_time_s / frames_written);
    printer.Message(line);
  }
  radiopt::OptimizationReport& report = done->report;
  if (report.power_density_w_per_m2) {
    char line[160];
    std::snprintf(line, sizeof line, "power density %.3g W/m2 -> %.3g W/m2 over %.4g m2",
                  report.power_density_w_per_m2->first, report.power_density_w_per_m2->second,
                  current->power_density->area_m2());
    printer.Message(line);
  }
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  radiopt::OptimizationOutputOptions output_options;
  output_options.source_scene_path = FLAGS_scene;
  output_options.images = FLAGS_images;
  output_options.raster = raster;
  const radiopt::Status written =
      radiopt::WriteOptimizationOutputs(FLAGS_out, first, fresh, report, output_options);
  if (!written.ok()) {
    std::cerr << "radiopt_optimize: " << written << "\n";
    return 1;
  }
  if (report.rounds > 1) std::cerr << "round " << report.rounds << ": ";
  std::cerr << summary.BriefReport() << "\n";
  for (const std::string& w : report.warnings)
    std::cerr << "radiopt_optimize: warning: " << w << "\n";
  // Never silent: inside-out meshes, light that escapes, no convergence.
  for (const std::string& w : radiopt::SolveWarnings(fresh.solution, fresh.solve_summary,
                                                     radiopt::ComputeEnergyBalance(fresh.solution)))
    std::cerr << "radiopt_optimize: warning: " << w << "\n";
  std::cout << "wrote " << FLAGS_out << "/report.json, solution.json, optimized.gltf\n";
  return 0;
}
