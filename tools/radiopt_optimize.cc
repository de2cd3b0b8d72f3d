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

#include "radiopt/base/file_util.h"
#include "radiopt/base/parallel.h"
#include "radiopt/base/progress.h"
#include "radiopt/base/timing.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/frame_renderer.h"
#include "radiopt/output/grid_picture.h"
#include "radiopt/output/gltf_writer.h"
#include "radiopt/output/report_json.h"
#include "radiopt/output/solution_json.h"
#include "radiopt/output/view_outputs.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/energy_balance.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "glTF 2.0 scene (.gltf or .glb).");
DEFINE_string(goals, RADIOPT_TESTDATA_DIR "/goals/default.json", "goals.json with the design goals.");
DEFINE_string(out, "out/optimize", "Output folder (created if missing).");
DEFINE_int32(max_iterations, -1, "BFGS iterations; -1 = goals.json's solver.max_iterations; 0..100000.");
DEFINE_double(bf_threshold, 1e-4, "BF refinement threshold (fraction of radiated flux); in (0, 1).");
DEFINE_double(min_element_area, 1e-3, "Smallest element area to split, m^2; > 0.");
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

// A goal holds when its normalised violation is below 1 % of its target.
constexpr double kSatisfiedViolation = 0.01;

std::vector<double> VariableValue(const radiopt::DesignSpace& space, const double* x, int v) {
  if (space.variables()[v].kind == radiopt::VariableKind::kDirection) {
    const radiopt::Vec3 d = space.Direction(x, v);
    return {d.x(), d.y(), d.z()};
  }
  return {space.Physical(x, v)};
}

std::string TargetName(const radiopt::Scene& scene, const radiopt::VariableSpec& spec) {
  const bool surface =
      spec.kind == radiopt::VariableKind::kEmission || spec.kind == radiopt::VariableKind::kReflectance;
  return surface ? scene.surfaces[spec.target].name : scene.lights[spec.target].name;
}

}  // namespace

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_optimize",
    "finds the light outputs, reflectances, aims and beams that best meet goals.json.",
    "radiopt_optimize [--scene=FILE] [--goals=FILE] [--out=DIR] [--max_iterations=N] "
    "[--frames=DIR]",
    {{"Inputs", {"scene", "goals"}},
     {"Optimiser and accuracy", {"max_iterations", "bf_threshold", "min_element_area"}},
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
    std::cerr << "radiopt_optimize: unexpected argument '" << argv[1] << "' (flags are --name=value)\n";
    return 2;
  }
  if (FLAGS_scene.empty() || FLAGS_goals.empty() || FLAGS_out.empty()) {
    std::cerr << "radiopt_optimize: --scene, --goals and --out must not be empty\n";
    return 2;
  }
  if (FLAGS_max_iterations < -1 || FLAGS_max_iterations > 100000) {
    std::cerr << "radiopt_optimize: --max_iterations=" << FLAGS_max_iterations << " must be -1 or in 0..100000\n";
    return 2;
  }
  if (!(FLAGS_bf_threshold > 0 && FLAGS_bf_threshold < 1)) {
    std::cerr << "radiopt_optimize: --bf_threshold=" << FLAGS_bf_threshold << " must be in (0, 1)\n";
    return 2;
  }
  if (!(FLAGS_min_element_area > 0)) {
    std::cerr << "radiopt_optimize: --min_element_area=" << FLAGS_min_element_area << " must be > 0\n";
    return 2;
  }
  if (FLAGS_threads < 0 || FLAGS_threads > 1024) {
    std::cerr << "radiopt_optimize: --threads=" << FLAGS_threads << " must be in 0..1024\n";
    return 2;
  }
  if (FLAGS_image_width < 16 || FLAGS_image_width > 8192) {
    std::cerr << "radiopt_optimize: --image_width=" << FLAGS_image_width << " must be in 16..8192\n";
    return 2;
  }
  if (FLAGS_image_height < 16 || FLAGS_image_height > 8192) {
    std::cerr << "radiopt_optimize: --image_height=" << FLAGS_image_height << " must be in 16..8192\n";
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
  radiopt::StatusOr<radiopt::Goals> goals = radiopt::ReadGoalsFile(FLAGS_goals, *scene);
  if (!goals.ok()) {
    std::cerr << goals.status().message() << "\n";
    return 1;
  }
  radiopt::OptimizerOptions optimizer = goals->optimizer;
  if (FLAGS_max_iterations >= 0) optimizer.max_iterations = FLAGS_max_iterations;

  radiopt::DesignProblemOptions options;
  options.radiosity.threads = FLAGS_threads == 0 ? radiopt::HardwareThreads() : FLAGS_threads;
  options.radiosity.refinement.bf_threshold_relative = FLAGS_bf_threshold;
  options.radiosity.refinement.min_element_area_m2 = FLAGS_min_element_area;
  options.radiosity.progress = printer.Callback();
  options.model.progress = printer.Callback();
  radiopt::StatusOr<std::unique_ptr<radiopt::DesignProblem>> built =
      radiopt::BuildDesignProblem(*scene, *goals, options);
  printer.Finish();
  if (!built.ok()) {
    std::cerr << FLAGS_goals << ": " << built.status() << "\n";
    return 1;
  }
  radiopt::DesignProblem& problem = **built;
  const radiopt::DesignSpace& space = problem.model->space();
  const Eigen::VectorXd x0 = space.InitialPoint();

  // Everything the report needs about the start.
  radiopt::OptimizationReport report;
  double initial_objective = 0.0;
  if (!problem.objective->Evaluate(x0.data(), &initial_objective, nullptr)) {
    std::cerr << "radiopt_optimize: the objective cannot be evaluated at the initial design\n";
    return 1;
  }
  std::vector<double> initial_achieved, initial_grid;
  {
    radiopt::StatusOr<radiopt::TermInput> input = problem.InputAt(x0.data());
    for (const auto& c : problem.constraints) initial_achieved.push_back(input.ok() ? c->Achieved(*input) : 0.0);
    for (const auto& g : problem.grid_goals) initial_grid.push_back(input.ok() ? g->TrueValue(*input) : 0.0);
  }
  {
    char line[256];
    std::snprintf(line, sizeof line, "%zu variables (%d design entries), %zu terms, %d leaves, %lld links",
                  space.variables().size(), space.size(), problem.objective->terms().size(),
                  problem.model->leaf_count(), static_cast<long long>(problem.initial_solve.links));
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
        problem.model->solution(), radiopt::ViewCamera(*scene), raster, radiopt::ToneMapOptions());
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
    if (frames && it.iteration > last_frame) {
      const auto frame_start = std::chrono::steady_clock::now();
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%04d.png", it.iteration);
      const std::string path = FLAGS_frames + name;
      radiopt::StatusOr<const radiopt::LightingState*> state =
          problem.model->Evaluate(it.x, /*with_gradient=*/false);
      frame_error = state.ok() ? frames->WritePng((*state)->radiosity_rgb_lm_per_m2, path)
                               : radiopt::Status(state.status().code(),
                                                 path + ": " + state.status().message());
      if (!frame_error.ok()) return false;  // Stops the run; reported below.
      last_frame = it.iteration;
      ++frames_written;
      frame_time_s += radiopt::SecondsSince(frame_start);
    }
    if (FLAGS_quiet) return true;
    char head[64];
    std::snprintf(head, sizeof head, "objective %.6g", it.objective);
    std::string detail = head;
    for (size_t t = 0; t < it.term_names.size(); ++t) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "  %s=%.5g", it.term_names[t].c_str(), it.term_values[t]);
      detail += buf;
    }
    char tail[96];
    const radiopt::StatusOr<double> worst = problem.WorstViolation(it.x);
    if (worst.ok()) {
      std::snprintf(tail, sizeof tail, "  worst_violation %.3g  %.2f s", *worst, it.time_s);
    } else {
      std::snprintf(tail, sizeof tail, "  worst_violation n/a (evaluation failed)  %.2f s", it.time_s);
    }
    detail += tail;
    const radiopt::LightingCounters& counters = problem.model->counters();
    if (counters.unconverged_radiosity_solves + counters.unconverged_influence_solves > 0)
      detail += "  unconverged solves " + std::to_string(counters.unconverged_radiosity_solves) + "+" +
                std::to_string(counters.unconverged_influence_solves);
    printer.Update({"BFGS iteration", it.iteration, optimizer.max_iterations, detail, false});
    return true;
  };
  std::signal(SIGINT, HandleInterrupt);
  radiopt::OptimizerSummary summary;
  radiopt::StatusOr<Eigen::VectorXd> best = radiopt::Optimize(problem.objective.get(), space, x0, optimizer, &summary);
  std::signal(SIGINT, SIG_DFL);
  printer.Finish();
  if (!frame_error.ok()) {
    std::cerr << "radiopt_optimize: --frames: " << frame_error << "\n";
    return 1;
  }
  if (frames_written > 0) {
    char line[160];
    std::snprintf(line, sizeof line, "wrote %d frames to %s, %.1f ms per frame", frames_written,
                  FLAGS_frames.c_str(), 1e3 * frame_time_s / frames_written);
    printer.Message(line);
  }
  if (!best.ok()) {
    std::cerr << "radiopt_optimize: " << best.status() << "\n";
    return 1;
  }
  const Eigen::VectorXd& x = *best;
  // Optimize leaves the barrier at its last stage's weight: both ends of the
  // report are evaluated with it, so that they compare what was minimised.
  if (!problem.objective->Evaluate(x0.data(), &initial_objective, nullptr)) {
    std::cerr << "radiopt_optimize: the objective cannot be evaluated at the initial design\n";
    return 1;
  }
  const std::vector<double> initial_terms = problem.objective->last_values();
  double final_objective = 0.0;
  if (!problem.objective->Evaluate(x.data(), &final_objective, nullptr)) {
    std::cerr << "radiopt_optimize: the objective cannot be evaluated at the final design\n";
    return 1;
  }
  const std::vector<double> final_terms = problem.objective->last_values();

  for (size_t v = 0; v < space.variables().size(); ++v) {
    radiopt::ReportVariable row;
    row.target = TargetName(*scene, space.variables()[v]);
    row.kind = radiopt::ToString(space.variables()[v].kind);
    row.initial_value = VariableValue(space, x0.data(), static_cast<int>(v));
    row.final_value = VariableValue(space, x.data(), static_cast<int>(v));
    report.variables.push_back(row);
  }
  report.initial_objective = initial_objective;
  report.final_objective = final_objective;
  for (size_t t = 0; t < problem.objective->terms().size(); ++t)
    report.terms.push_back({problem.objective->terms()[t].term->name(), initial_terms[t], final_terms[t]});
  radiopt::StatusOr<radiopt::TermInput> final_input = problem.InputAt(x.data());
  for (size_t c = 0; c < problem.constraints.size(); ++c) {
    const radiopt::ConstraintSpec& spec = problem.constraints[c]->spec();
    radiopt::ReportConstraint row;
    row.surfaces = problem.goals.constraints[c].surface_names;
    row.quantity = radiopt::ToString(spec.quantity);
    row.aggregate = radiopt::ToString(spec.aggregate);
    row.equal = spec.equal;
    row.min = spec.min;
    row.max = spec.max;
    row.initial_value = initial_achieved[c];
    if (final_input.ok()) {
      row.achieved = problem.constraints[c]->Achieved(*final_input);
      row.satisfied = problem.constraints[c]->Violation(*final_input) <= kSatisfiedViolation;
    }
    report.constraints.push_back(row);
  }
  report.iterations = summary.iterations;
  report.termination = std::string(radiopt::ToString(summary.outcome)) + ": " + summary.termination;
  report.evaluations = problem.model->counters().evaluations;
  report.radiosity_solves = problem.model->counters().radiosity_solves;
  report.influence_solves = problem.model->counters().influence_solves;
  report.unconverged_radiosity_solves = problem.model->counters().unconverged_radiosity_solves;
  report.unconverged_influence_solves = problem.model->counters().unconverged_influence_solves;
  if (report.unconverged_radiosity_solves + report.unconverged_influence_solves > 0)
    std::cerr << "radiopt_optimize: warning: " << report.unconverged_radiosity_solves
              << " radiosity and " << report.unconverged_influence_solves
              << " influence solves stopped above their tolerance (max_solver_iterations); "
                 "the optimiser's values and gradients are less accurate than asked for "
                 "(report.json unconverged_*)\n";

  // The final design, solved on a hierarchy refined for it.
  const radiopt::Scene optimized = space.Apply(x.data());
  radiopt::RadiositySummary final_summary;
  radiopt::StatusOr<radiopt::RadiositySolution> final_solution =
      radiopt::SolveRadiosity(optimized, options.radiosity, &final_summary);
  printer.Finish();
  if (!final_solution.ok()) {
    std::cerr << "radiopt_optimize: final solve: " << final_solution.status() << "\n";
    return 1;
  }
  // Grid goals judged on the fresh solve, as a designer's tool would.
  std::vector<radiopt::GridResult> grid_results;
  if (!problem.goals.grids.empty()) {
    radiopt::CalculationPointOptions point_options;
    point_options.threads = options.radiosity.threads;
    radiopt::StatusOr<std::vector<radiopt::GridResult>> computed =
        radiopt::EvaluateGrids(*final_solution, problem.goals.grids, point_options);
    if (!computed.ok()) {
      std::cerr << "radiopt_optimize: final grids: " << computed.status() << "\n";
      return 1;
    }
    grid_results = std::move(computed).value();
  }
  for (size_t g = 0; g < problem.grid_goals.size(); ++g) {
    const radiopt::GridGoalTerm& term = *problem.grid_goals[g];
    const radiopt::GridResult& fresh = grid_results[problem.goals.grid_goals[g].grid];
    radiopt::ReportGridGoal row;
    row.grid = term.spec().grid;
    row.quantity = radiopt::ToString(term.spec().quantity);
    row.min = term.spec().min;
    row.max = term.spec().max;
    row.maintenance_factor = term.spec().maintenance_factor;
    row.initial_value = initial_grid[g];
    row.model_value = final_input.ok() ? term.TrueValue(*final_input) : 0.0;
    row.achieved = term.TrueValue(fresh.illuminance_lux);
    row.satisfied = term.ViolationOf(row.achieved) <= kSatisfiedViolation;
    row.mean_lux = fresh.statistics.mean_lux;
    row.min_lux = fresh.statistics.min_lux;
    row.u0 = fresh.statistics.u0;
    report.grid_goals.push_back(row);
    char line[256];
    std::snprintf(line, sizeof line, "%s: %.4g on the fresh solve (model %.4g) -> %s",
                  problem.goals.grid_goals[g].label.c_str(), row.achieved, row.model_value,
                  row.satisfied ? "met" : "NOT met");
    printer.Message(line);
  }
  if (problem.power_density) {
    report.power_density_w_per_m2 = {problem.power_density->Of(*scene), problem.power_density->Of(optimized)};
    char line[160];
    std::snprintf(line, sizeof line, "power density %.3g W/m2 -> %.3g W/m2 over %.4g m2",
                  report.power_density_w_per_m2->first, report.power_density_w_per_m2->second,
                  problem.power_density->area_m2());
    printer.Message(line);
  }
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  radiopt::Status written = radiopt::MakeDirectories(FLAGS_out);
  if (written.ok()) written = radiopt::WriteReportJson(FLAGS_out + "/report.json", report);
  if (written.ok())
    written = radiopt::WriteSolutionJson(FLAGS_out + "/solution.json", *final_solution, final_summary, {},
                                         grid_results);
  if (written.ok()) written = radiopt::WriteOptimizedGltf(FLAGS_scene, optimized, FLAGS_out + "/optimized.gltf");
  if (written.ok() && FLAGS_images) {
    written = radiopt::WriteViewOutputs(problem.model->solution(), {FLAGS_out + "/before.png", "", ""},
                                        raster);
    if (written.ok())
      written = radiopt::WriteViewOutputs(
          *final_solution,
          {FLAGS_out + "/after.png", FLAGS_out + "/falsecolor_after.png", FLAGS_out + "/baked.glb"},
          raster);
    if (written.ok() && !grid_results.empty())
      written = radiopt::WriteGridPictures(grid_results, FLAGS_out).status();
  }
  if (!written.ok()) {
    std::cerr << "radiopt_optimize: " << written << "\n";
    return 1;
  }
  std::cerr << summary.BriefReport() << "\n";
  // Never silent: inside-out meshes, light that escapes, no convergence.
  for (const std::string& w : radiopt::SolveWarnings(
           *final_solution, final_summary, radiopt::ComputeEnergyBalance(*final_solution)))
    std::cerr << "radiopt_optimize: warning: " << w << "\n";
  std::cout << "wrote " << FLAGS_out << "/report.json, solution.json, optimized.gltf\n";
  return 0;
}
