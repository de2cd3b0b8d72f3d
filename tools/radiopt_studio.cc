// radiopt_studio: the interactive front end. Serves a single-page app (web/)
// and a JSON API over one scene: pick surfaces on the lit model, set goals,
// run the optimiser and watch every BFGS iteration in the browser.
//
//   radiopt_studio --scene=testdata/default/conference_room.gltf
//   --goals=testdata/goals/default.json # then open the printed URL, e.g. http://127.0.0.1:8080/
//
// Binds to loopback by default. Ctrl-C stops a run and exits cleanly (0).
// Exit codes: 0 stopped by Ctrl-C; 1 bad scene/goals or the port cannot be
// bound; 2 bad flags.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "radiopt/studio/studio_server.h"
#include "radiopt/studio/studio_session.h"
#include "tools/design_problem_flags.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "glTF 2.0 scene (.gltf or .glb).");
DEFINE_string(
    goals, RADIOPT_TESTDATA_DIR "/goals/default.json",
    "goals.json to start with (editable in the page); empty = none until the page sends one.");
DEFINE_string(host, "127.0.0.1", "Address to listen on (loopback by default).");
DEFINE_int32(port, 8080, "TCP port; 0 = any free port; 0..65535.");
DEFINE_string(web_dir, RADIOPT_WEB_DIR, "The app's folder (index.html, node_modules/three).");
DEFINE_int32(max_iterations, -1,
             "BFGS iterations per run; -1 = goals.json's solver.max_iterations.");
DEFINE_int32(rounds, 2,
             "Optimisations per run, 1..10: when a goal holds in the optimiser's model but not "
             "on the fresh solve, optimise again on a hierarchy refined for the design.");
DEFINE_double(bf_threshold, 1e-4,
              "BF refinement threshold (fraction of radiated flux); in (0, 1).");
DEFINE_double(min_element_area, 1e-3, "Smallest element area to split, m^2; > 0.");
DEFINE_int32(threads, 0, "Worker threads; 0 = all hardware threads; 0..1024.");
DEFINE_string(
    out, "",
    "Folder for each run's files (run_N/report.json, optimized.gltf, baked.glb, after.png, "
    "...); empty = a temporary folder removed on exit.");

namespace {
std::atomic<bool> g_interrupted{false};
void HandleInterrupt(int) { g_interrupted.store(true); }
}  // namespace

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_studio",
    "serves the interactive studio: pick surfaces, set goals, watch the optimiser in a browser.",
    "radiopt_studio --scene=FILE [--goals=goals.json] [--port=8080] [--host=127.0.0.1]",
    {{"Inputs", {"scene", "goals"}},
     {"Server", {"host", "port", "web_dir"}},
     {"Optimiser and accuracy", {"max_iterations", "rounds", "bf_threshold", "min_element_area"}},
     {"Outputs", {"out"}},
     {"Machine", {"threads"}}},
    {"radiopt_studio --scene=testdata/default/conference_room.gltf "
     "--goals=testdata/goals/default.json",
     "radiopt_studio --scene=room.glb --port=0"}};

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage(kHelp.usage);
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_studio", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_studio: unexpected argument '" << argv[1]
              << "' (flags are --name=value)\n";
    return 2;
  }
  if (FLAGS_scene.empty() || FLAGS_host.empty() || FLAGS_web_dir.empty()) {
    std::cerr << "radiopt_studio: --scene, --host and --web_dir must not be empty\n";
    return 2;
  }
  if (FLAGS_rounds < 1 || FLAGS_rounds > 10) {
    std::cerr << "radiopt_studio: --rounds=" << FLAGS_rounds << " must be in 1..10\n";
    return 2;
  }
  if (FLAGS_port < 0 || FLAGS_port > 65535) {
    std::cerr << "radiopt_studio: --port=" << FLAGS_port << " must be in 0..65535\n";
    return 2;
  }
  radiopt::StudioOptions options;
  if (!radiopt_tools::DesignProblemOptionsFromFlags(
          "radiopt_studio",
          {FLAGS_max_iterations, FLAGS_bf_threshold, FLAGS_min_element_area, FLAGS_threads},
          &options.problem))
    return 2;
  options.scene_path = FLAGS_scene;
  options.goals_path = FLAGS_goals;
  options.max_iterations = FLAGS_max_iterations;
  options.rounds = FLAGS_rounds;
  options.out_dir = FLAGS_out;
  std::cerr << "radiopt_studio: solving " << FLAGS_scene << " ...\n";
  radiopt::StatusOr<std::unique_ptr<radiopt::StudioSession>> session =
      radiopt::StudioSession::Create(options);
  if (!session.ok()) {
    std::cerr << session.status().message() << "\n";
    return 1;
  }
  radiopt::StudioServer server(session->get(), FLAGS_web_dir);
  radiopt::StatusOr<int> port = server.Bind(FLAGS_host, FLAGS_port);
  if (!port.ok()) {
    std::cerr << "radiopt_studio: " << port.status().message() << "\n";
    return 1;
  }
  std::signal(SIGINT, HandleInterrupt);
  std::signal(SIGTERM, HandleInterrupt);
  // The handler only sets a flag; this thread does the shutting down.
  std::atomic<bool> served{false};
  std::thread watcher([&] {
    while (!g_interrupted.load() && !served.load())
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    (*session)->Shutdown();
    server.Stop();
  });
  std::cout << "radiopt_studio: serving http://" << FLAGS_host << ":" << *port
            << "/ (Ctrl-C to stop)" << std::endl;
  const bool listened = server.Listen();
  served.store(true);
  watcher.join();
  if (!listened && !g_interrupted.load()) {
    std::cerr << "radiopt_studio: the server stopped unexpectedly\n";
    return 1;
  }
  std::cerr << "radiopt_studio: stopped\n";
  return 0;
}
