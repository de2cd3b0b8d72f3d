// The state behind radiopt_studio (studio/): one scene, the current
// goals.json, the lighting of the current design per leaf, and an
// optimisation that runs on a background thread and can be stopped.
//
// Goals are validated with the same reader as radiopt_optimize
// (optimize/goals.h ParseGoals, context "goals.json"), so the messages a
// client sees are the tool's. A run builds the design problem for the
// current goals (BuildDesignProblem: solve, shadow rays, influence factors)
// on the scene's own design or on the last run's result (StudioStart), and
// publishes after every BFGS iteration an `iteration` event and a new
// lighting snapshot. At the end it does what radiopt_optimize does, with the
// same library calls: Optimize, CheckFinalDesign (a fresh solve that judges
// every goal), BuildOptimizationReport and WriteOptimizationOutputs into
// the run's folder (report.json, optimized.gltf, baked.glb, before.png,
// after.png, falsecolor_after.png, ...: RunFile), then a `done` event with
// the report. Events are text in
// Server-Sent-Events framing ("event: NAME\ndata: JSON\n\n"), kept for the
// current run so that a client that connects mid-run sees it from its start.
//
//   StatusOr<std::unique_ptr<StudioSession>> s = StudioSession::Create(options);
//   (*s)->SetGoals(text);  (*s)->StartRun();  ...  (*s)->Stop();
//
// Thread safety: every public member may be called from any thread (the
// HTTP server's workers); the design problem is used by the run thread only.
#ifndef RADIOPT_STUDIO_STUDIO_SESSION_H_
#define RADIOPT_STUDIO_STUDIO_SESSION_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "radiopt/base/status.h"
#include "radiopt/optimize/design_problem.h"
#include "radiopt/optimize/goals.h"
#include "radiopt/scene/scene.h"
#include "radiopt/solve/radiosity.h"

namespace radiopt {

struct StudioOptions {
  std::string scene_path;
  std::string goals_path;  // Empty: goals start as an empty document (no run possible until PUT).
  DesignProblemOptions problem;
  // Overrides goals.json's solver.max_iterations when >= 0 (tests, benches).
  int max_iterations = -1;
  // Optimisations per run, 1..10 (OptimizeInRounds, as radiopt_optimize
  // --rounds): a goal met in the model but not on the fresh solve is
  // optimised again on a hierarchy refined for the design.
  int rounds = 2;
  // Each run's files go to out_dir/run_N; empty = a temporary folder made by
  // Create and removed with the session.
  std::string out_dir;
};

// Where a run starts: the scene's own design, or the last finished run's
// result (the design in its optimized.gltf).
enum class StudioStart { kScene, kLastResult };
const char* ToString(StudioStart start);  // "scene", "last".
// InvalidArgument naming the value and the choices.
StatusOr<StudioStart> ParseStudioStart(const std::string& name);

// Per-leaf geometry of the hierarchy the lighting is given on: leaves in
// TransportOperator slot order, 9 coordinates (3 corners) each, metres.
struct StudioGeometry {
  std::vector<float> positions_m;
  std::vector<int> leaf_surface;
  std::vector<double> leaf_area_m2;
};

// The lighting of one design on the geometry.
struct StudioLighting {
  int run = 0;                        // 0 = before any run.
  int iteration = -1;                 // -1 = the initial design.
  std::vector<uint8_t> display_srgb;  // Leaves × 3: display-mapped, as the renders are.
  std::vector<float> illuminance_lux;
  std::vector<float> luminance_cd_per_m2;
};

class StudioSession {
 public:
  // Reads the scene and goals (messages as the tools print them) and
  // solves the initial lighting. The scene is not modified.
  static StatusOr<std::unique_ptr<StudioSession>> Create(const StudioOptions& options);
  ~StudioSession();  // Stops a run and joins its thread.

  // JSON documents for the API (README "radiopt studio").
  std::string SceneJson() const;
  std::string GeometryJson() const;
  std::string LightingJson() const;
  // The same lighting packed (a JSON of 13 000 leaves costs tens of ms to
  // write and parse; PackLighting): four little-endian int32 (run,
  // iteration, leaves, 0), then leaves float32 illuminance_lux, then
  // leaves × 3 uint8 display_srgb. The page gets it in the event stream
  // (`lighting` events, WaitForEvents) and fetches it only on loading.
  std::string LightingBinary() const;
  std::string GoalsText() const;
  // Validates `text` as goals.json for this scene; on success it becomes
  // the goals of the next run. InvalidArgument with the reader's messages.
  Status SetGoals(const std::string& text);

  // FailedPrecondition when a run is going on, the goals are empty, or
  // kLastResult is asked for before any run has finished.
  Status StartRun(StudioStart start = StudioStart::kScene);
  // Asks the run to stop after its current iteration; true if one was running.
  bool Stop();
  bool running() const;
  // Waits until the current run (if any) has finished.
  void WaitForRun();

  // report.json of the last finished run; NotFound before the first.
  StatusOr<std::string> ReportJson() const;
  // baked.glb of the last finished run's design (of the initial design
  // before), from its fresh solve (no solve per request).
  StatusOr<std::string> ModelGlb() const;
  // The same design as radiopt_optimize's optimized.gltf (the scene file
  // with the design written back, self-contained) and as after.png (the
  // scene's first camera, display-mapped).
  StatusOr<std::string> OptimizedGltf() const;
  StatusOr<std::string> AfterPng() const;
  // One file of the last finished run's folder, by name (kRunFiles; no
  // path): NotFound for another name or before the first run.
  StatusOr<std::string> RunFile(const std::string& name) const;
  static const std::vector<std::string>& RunFiles();
  // Whether a run has finished (and kLastResult can start from it).
  bool has_result() const;

  // Server-Sent Events: the index of the current run's first event, and a
  // wait for the newest `lighting` event if it is newer than *lighting_seen
  // (advancing it; 0 = none seen; a slow client skips lightings instead of
  // queueing them), followed by the events from *next on (advancing it).
  // Returns false once the session is shutting down.
  size_t FirstEventOfCurrentRun() const;
  bool WaitForEvents(size_t* next, uint64_t* lighting_seen, std::chrono::milliseconds timeout,
                     std::vector<std::string>* events);
  // Stops a run, joins it and releases every waiter (for Ctrl-C).
  void Shutdown();

 private:
  explicit StudioSession(const StudioOptions& options);
  void RunOptimisation(int run, Goals goals, StudioStart start);
  void Publish(const std::string& name, const std::string& json);
  // Makes `lighting` the one shown and its `lighting` event the newest;
  // wall_ms is when the iteration ended (the server's clock, ms since the
  // epoch), is_final whether it is the final design's rather than an iteration's.
  void PublishLighting(StudioLighting lighting, double wall_ms, bool is_final);
  StatusOr<StudioLighting> LightingAt(const DesignProblem& problem, const double* x, int run,
                                      int iteration) const;

  StudioOptions options_;
  Scene scene_;
  std::shared_ptr<const StudioGeometry> geometry_;

  mutable std::mutex mu_;
  std::condition_variable events_changed_;
  std::string goals_text_;
  std::optional<Goals> goals_;
  std::shared_ptr<const StudioLighting> lighting_;
  // The `lighting` event of each iteration's lighting (and of the final
  // design's), prepared once by the run thread: the lighting packed and
  // base64-encoded in JSON. lighting_seq_ counts them (0 = none yet).
  std::shared_ptr<const std::string> lighting_event_;
  uint64_t lighting_seq_ = 0;
  std::shared_ptr<const Scene> design_scene_;  // The last finished design.
  // Its solution: the initial solve, then each run's fresh solve.
  std::shared_ptr<const RadiositySolution> design_solution_;
  std::string out_dir_;
  bool remove_out_dir_ = false;
  std::string last_run_dir_;  // Empty before the first finished run.
  std::optional<std::string> report_json_;
  std::vector<std::string> events_;
  size_t run_first_event_ = 0;
  int runs_started_ = 0;
  bool running_ = false;
  bool shutting_down_ = false;
  std::atomic<bool> cancel_{false};
  std::thread run_thread_;
};

}  // namespace radiopt

#endif  // RADIOPT_STUDIO_STUDIO_SESSION_H_
