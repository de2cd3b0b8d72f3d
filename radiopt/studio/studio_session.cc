#include "radiopt/studio/studio_session.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "radiopt/base/file_util.h"
#include "radiopt/base/types.h"
#include "radiopt/optimize/optimizer.h"
#include "radiopt/output/baked_gltf.h"
#include "radiopt/output/frame_renderer.h"
#include "radiopt/output/gltf_writer.h"
#include "radiopt/output/image.h"
#include "radiopt/output/optimization_outputs.h"
#include "radiopt/output/optimization_rounds.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/output/report_json.h"
#include "radiopt/output/tone_map.h"
#include "radiopt/output/view_outputs.h"
#include "radiopt/scene/gltf_reader.h"
#include "radiopt/solve/radiosity.h"
#include "radiopt/studio/studio_report.h"

namespace radiopt {
namespace {

using Json = nlohmann::json;

// Non-finite numbers become null (JSON has no NaN).
Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

double EpochMilliseconds() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Standard base64 with padding (RFC 4648 §4), as the page's atob reads it.
std::string Base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve(4 * ((bytes.size() + 2) / 3));
  const auto byte = [&bytes](size_t i) -> uint32_t {
    return i < bytes.size() ? static_cast<unsigned char>(bytes[i]) : 0u;
  };
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t v = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    const size_t left = bytes.size() - i;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(left > 1 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back(left > 2 ? kAlphabet[v & 63] : '=');
  }
  return out;
}

// StudioSession::LightingBinary's layout.
std::string PackLighting(const StudioLighting& lighting) {
  const size_t leaves = lighting.illuminance_lux.size();
  std::string body;
  body.reserve(16 + leaves * 7);
  // Little-endian whatever the host, as the page's typed arrays read it.
  auto put32 = [&body](uint32_t v) {
    for (int b = 0; b < 4; ++b) body.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
  };
  put32(static_cast<uint32_t>(lighting.run));
  put32(static_cast<uint32_t>(lighting.iteration));
  put32(static_cast<uint32_t>(leaves));
  put32(0);
  for (float lux : lighting.illuminance_lux) {
    uint32_t bits;
    std::memcpy(&bits, &lux, sizeof bits);
    put32(bits);
  }
  body.append(reinterpret_cast<const char*>(lighting.display_srgb.data()),
              lighting.display_srgb.size());
  return body;
}

std::shared_ptr<const StudioGeometry> GeometryOf(const RadiositySolution& solution) {
  auto geometry = std::make_shared<StudioGeometry>();
  const ElementForest& forest = solution.forest();
  for (int id : solution.transport().leaves()) {
    const Element& e = forest[id];
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        geometry->positions_m.push_back(static_cast<float>(e.triangle.vertex(k)[c]));
    geometry->leaf_surface.push_back(e.surface);
    geometry->leaf_area_m2.push_back(e.area_m2);
  }
  return geometry;
}

// Display colours (tone_map.h, adapted to this design's own radiosity, as
// the frames of radiopt_optimize are) and photometric values per leaf.
StatusOr<StudioLighting> LightingOf(const Eigen::MatrixX3d& radiosity_rgb_lm_per_m2,
                                    const Eigen::VectorXd& illuminance_lux,
                                    const std::vector<double>& leaf_area_m2) {
  const Eigen::VectorXd area = Eigen::Map<const Eigen::VectorXd>(
      leaf_area_m2.data(), static_cast<Eigen::Index>(leaf_area_m2.size()));
  RADIOPT_ASSIGN_OR_RETURN(ToneMapper mapper, ToneMapper::ForLeafRadiosity(radiosity_rgb_lm_per_m2,
                                                                           area, ToneMapOptions()));
  StudioLighting lighting;
  const Eigen::Index leaves = radiosity_rgb_lm_per_m2.rows();
  lighting.display_srgb.reserve(3 * leaves);
  for (Eigen::Index i = 0; i < leaves; ++i) {
    const Rgb luminance = Rgb(radiosity_rgb_lm_per_m2.row(i).transpose().array()) / M_PI;
    const Rgb display = mapper.MapLinear(luminance);
    for (int c = 0; c < 3; ++c) lighting.display_srgb.push_back(SrgbByte(display[c]));
    lighting.illuminance_lux.push_back(static_cast<float>(illuminance_lux[i]));
    lighting.luminance_cd_per_m2.push_back(static_cast<float>(Luminance(luminance)));
  }
  return lighting;
}

}  // namespace

StudioSession::StudioSession(const StudioOptions& options) : options_(options) {}

StudioSession::~StudioSession() {
  Shutdown();
  if (remove_out_dir_) {
    std::error_code ignored;
    std::filesystem::remove_all(out_dir_, ignored);
  }
}

const char* ToString(StudioStart start) { return start == StudioStart::kScene ? "scene" : "last"; }

StatusOr<StudioStart> ParseStudioStart(const std::string& name) {
  if (name == "scene") return StudioStart::kScene;
  if (name == "last") return StudioStart::kLastResult;
  return InvalidArgumentError("start: '" + name +
                              "' is not one of \"scene\" (the scene's design) or "
                              "\"last\" (the last run's result)");
}

const std::vector<std::string>& StudioSession::RunFiles() {
  static const std::vector<std::string> names = {
      "report.json", "solution.json", "optimized.gltf",      "baked.glb",
      "before.png",  "after.png",     "falsecolor_after.png"};
  return names;
}

StatusOr<std::unique_ptr<StudioSession>> StudioSession::Create(const StudioOptions& options) {
  std::unique_ptr<StudioSession> session(new StudioSession(options));
  RADIOPT_ASSIGN_OR_RETURN(session->scene_, ReadGltfScene(options.scene_path));
  if (!options.goals_path.empty()) {
    RADIOPT_ASSIGN_OR_RETURN(std::string text, ReadFileToString(options.goals_path));
    RADIOPT_ASSIGN_OR_RETURN(Goals goals, ParseGoals(text, options.goals_path, session->scene_));
    session->goals_text_ = std::move(text);
    session->goals_ = std::move(goals);
  }
  if (options.out_dir.empty()) {
    std::string folder =
        (std::filesystem::temp_directory_path() / "radiopt_studio_XXXXXX").string();
    if (mkdtemp(folder.data()) == nullptr)
      return UnavailableError("cannot make a temporary folder for the runs' files");
    session->out_dir_ = folder;
    session->remove_out_dir_ = true;
  } else {
    RADIOPT_RETURN_IF_ERROR(MakeDirectories(options.out_dir));
    session->out_dir_ = options.out_dir;
  }
  RadiositySummary summary;
  RADIOPT_ASSIGN_OR_RETURN(RadiositySolution solved,
                           SolveRadiosity(session->scene_, options.problem.radiosity, &summary));
  auto shared_solution = std::make_shared<const RadiositySolution>(std::move(solved));
  const RadiositySolution& solution = *shared_solution;
  session->design_solution_ = shared_solution;
  session->geometry_ = GeometryOf(solution);
  Eigen::VectorXd illuminance(solution.leaf_irradiance().rows());
  for (Eigen::Index i = 0; i < illuminance.size(); ++i)
    illuminance[i] = Luminance(Rgb(solution.leaf_irradiance().row(i).transpose().array()));
  RADIOPT_ASSIGN_OR_RETURN(
      StudioLighting lighting,
      LightingOf(solution.leaf_radiosity(), illuminance, session->geometry_->leaf_area_m2));
  session->lighting_ = std::make_shared<const StudioLighting>(std::move(lighting));
  session->design_scene_ = std::make_shared<const Scene>(session->scene_);
  return session;
}

std::string StudioSession::SceneJson() const {
  std::shared_ptr<const StudioLighting> lighting;
  std::shared_ptr<const StudioGeometry> geometry;
  {
    std::lock_guard<std::mutex> lock(mu_);
    lighting = lighting_;
    geometry = geometry_;
  }
  // Per surface: area-weighted mean, min and max over its leaves.
  const size_t n = scene_.surfaces.size();
  std::vector<double> area(n, 0.0), lux_sum(n, 0.0), cd_sum(n, 0.0);
  std::vector<double> lux_min(n, std::numeric_limits<double>::infinity()), lux_max(n, -lux_min[0]);
  std::vector<double> cd_min(n, lux_min[0]), cd_max(n, -lux_min[0]);
  for (size_t i = 0; i < geometry->leaf_surface.size(); ++i) {
    const int s = geometry->leaf_surface[i];
    const double a = geometry->leaf_area_m2[i], e = lighting->illuminance_lux[i],
                 l = lighting->luminance_cd_per_m2[i];
    area[s] += a;
    lux_sum[s] += a * e;
    cd_sum[s] += a * l;
    lux_min[s] = std::min(lux_min[s], e);
    lux_max[s] = std::max(lux_max[s], e);
    cd_min[s] = std::min(cd_min[s], l);
    cd_max[s] = std::max(cd_max[s], l);
  }
  Json surfaces = Json::array();
  for (size_t s = 0; s < n; ++s) {
    const bool lit = area[s] > 0;
    surfaces.push_back({{"index", s},
                        {"name", scene_.surfaces[s].name},
                        {"area_m2", scene_.surfaces[s].AreaM2()},
                        {"illuminance_lux",
                         {{"mean", Number(lit ? lux_sum[s] / area[s] : NAN)},
                          {"min", Number(lux_min[s])},
                          {"max", Number(lux_max[s])}}},
                        {"luminance_cd_per_m2",
                         {{"mean", Number(lit ? cd_sum[s] / area[s] : NAN)},
                          {"min", Number(cd_min[s])},
                          {"max", Number(cd_max[s])}}}});
  }
  Json lights = Json::array();
  for (const Light& l : scene_.lights)
    lights.push_back({{"name", l.name},
                      {"type", ToString(l.type)},
                      {"position_m", {l.position_m.x(), l.position_m.y(), l.position_m.z()}},
                      {"direction", {l.direction.x(), l.direction.y(), l.direction.z()}},
                      {"flux_lm", l.flux_lm},
                      {"exponent", l.exponent}});
  Json cameras = Json::array();
  for (const Camera& c : scene_.cameras)
    cameras.push_back({{"name", c.name},
                       {"position_m", {c.position_m.x(), c.position_m.y(), c.position_m.z()}},
                       {"forward", {c.forward.x(), c.forward.y(), c.forward.z()}},
                       {"up", {c.up.x(), c.up.y(), c.up.z()}},
                       {"yfov_rad", c.yfov_rad}});
  return Json({{"surfaces", surfaces},
               {"lights", lights},
               {"cameras", cameras},
               {"objective_terms", kGoalObjectiveTerms},
               {"run", lighting->run},
               {"iteration", lighting->iteration},
               {"running", running()},
               {"has_result", has_result()}})
      .dump();
}

std::string StudioSession::GeometryJson() const {
  std::shared_ptr<const StudioGeometry> geometry;
  {
    std::lock_guard<std::mutex> lock(mu_);
    geometry = geometry_;
  }
  return Json({{"leaves", geometry->leaf_surface.size()},
               {"positions_m", geometry->positions_m},
               {"leaf_surface", geometry->leaf_surface}})
      .dump();
}

std::string StudioSession::LightingJson() const {
  std::shared_ptr<const StudioLighting> lighting;
  {
    std::lock_guard<std::mutex> lock(mu_);
    lighting = lighting_;
  }
  return Json({{"run", lighting->run},
               {"iteration", lighting->iteration},
               {"leaves", lighting->illuminance_lux.size()},
               {"display_srgb", lighting->display_srgb},
               {"illuminance_lux", lighting->illuminance_lux}})
      .dump();
}

std::string StudioSession::LightingBinary() const {
  std::shared_ptr<const StudioLighting> lighting;
  {
    std::lock_guard<std::mutex> lock(mu_);
    lighting = lighting_;
  }
  return PackLighting(*lighting);
}

std::string StudioSession::GoalsText() const {
  std::lock_guard<std::mutex> lock(mu_);
  return goals_text_.empty() ? std::string("{}") : goals_text_;
}

Status StudioSession::SetGoals(const std::string& text) {
  RADIOPT_ASSIGN_OR_RETURN(Goals goals, ParseGoals(text, "goals.json", scene_));
  std::lock_guard<std::mutex> lock(mu_);
  goals_text_ = text;
  goals_ = std::move(goals);
  return OkStatus();
}

Status StudioSession::StartRun(StudioStart start) {
  std::lock_guard<std::mutex> lock(mu_);
  if (shutting_down_) return FailedPreconditionError("the studio is shutting down");
  if (running_)
    return FailedPreconditionError("an optimisation is already running; POST /api/stop first");
  if (!goals_)
    return FailedPreconditionError("no goals yet: PUT /api/goals a goals.json document first");
  if (start == StudioStart::kLastResult && last_run_dir_.empty())
    return FailedPreconditionError("start \"last\": no run has finished yet; start from \"scene\"");
  if (run_thread_.joinable()) run_thread_.join();  // The last run has finished.
  running_ = true;
  cancel_.store(false);
  const int run = ++runs_started_;
  run_first_event_ = events_.size();
  run_thread_ = std::thread(&StudioSession::RunOptimisation, this, run, *goals_, start);
  return OkStatus();
}

bool StudioSession::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!running_) return false;
  cancel_.store(true);
  return true;
}

bool StudioSession::running() const {
  std::lock_guard<std::mutex> lock(mu_);
  return running_;
}

void StudioSession::WaitForRun() {
  std::unique_lock<std::mutex> lock(mu_);
  events_changed_.wait(lock, [&] { return !running_; });
}

StatusOr<std::string> StudioSession::ReportJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!report_json_) return NotFoundError("no report yet: no optimisation has finished");
  return *report_json_;
}

StatusOr<std::string> StudioSession::ModelGlb() const {
  std::shared_ptr<const RadiositySolution> solution;
  {
    std::lock_guard<std::mutex> lock(mu_);
    solution = design_solution_;
  }
  return BakedGlb(*solution, BakedGltfOptions());
}

StatusOr<std::string> StudioSession::OptimizedGltf() const {
  std::shared_ptr<const Scene> design;
  std::string run_dir;
  {
    std::lock_guard<std::mutex> lock(mu_);
    design = design_scene_;
    run_dir = last_run_dir_;
  }
  if (!run_dir.empty()) return ReadFileToString(run_dir + "/optimized.gltf");
  // Before a run: the scene's own design, written back the same way. The
  // writer writes a file (atomically): a private folder, read back, removed.
  std::string folder = (std::filesystem::temp_directory_path() / "radiopt_studio_XXXXXX").string();
  if (mkdtemp(folder.data()) == nullptr)
    return UnavailableError("cannot make a temporary folder for optimized.gltf");
  const std::string path = folder + "/optimized.gltf";
  Status written = WriteOptimizedGltf(options_.scene_path, *design, path);
  StatusOr<std::string> text =
      written.ok() ? ReadFileToString(path) : StatusOr<std::string>(written);
  std::error_code ignored;
  std::filesystem::remove_all(folder, ignored);
  return text;
}

StatusOr<std::string> StudioSession::AfterPng() const {
  std::shared_ptr<const Scene> design;
  std::shared_ptr<const RadiositySolution> solution;
  {
    std::lock_guard<std::mutex> lock(mu_);
    design = design_scene_;
    solution = design_solution_;
  }
  RADIOPT_ASSIGN_OR_RETURN(
      FrameRenderer renderer,
      FrameRenderer::Create(*solution, ViewCamera(*design), RasterOptions(), ToneMapOptions()));
  RADIOPT_ASSIGN_OR_RETURN(Image image, renderer.Render(solution->leaf_radiosity()));
  return EncodePng(image);
}

StatusOr<std::string> StudioSession::RunFile(const std::string& name) const {
  const std::vector<std::string>& names = RunFiles();
  if (std::find(names.begin(), names.end(), name) == names.end())
    return NotFoundError("no run file '" + name +
                         "' (report.json, solution.json, optimized.gltf, "
                         "baked.glb, before.png, after.png, falsecolor_after.png)");
  std::string run_dir;
  {
    std::lock_guard<std::mutex> lock(mu_);
    run_dir = last_run_dir_;
  }
  if (run_dir.empty()) return NotFoundError("no run has finished yet: no " + name);
  return ReadFileToString(run_dir + "/" + name);
}

bool StudioSession::has_result() const {
  std::lock_guard<std::mutex> lock(mu_);
  return !last_run_dir_.empty();
}

size_t StudioSession::FirstEventOfCurrentRun() const {
  std::lock_guard<std::mutex> lock(mu_);
  return run_first_event_;
}

bool StudioSession::WaitForEvents(size_t* next, uint64_t* lighting_seen,
                                  std::chrono::milliseconds timeout,
                                  std::vector<std::string>* events) {
  std::unique_lock<std::mutex> lock(mu_);
  events_changed_.wait_for(lock, timeout, [&] {
    return shutting_down_ || events_.size() > *next || lighting_seq_ > *lighting_seen;
  });
  if (shutting_down_) return false;
  // The lighting first: the page draws it before the iteration's other
  // figures, and the final design's comes before the done event.
  if (lighting_seq_ > *lighting_seen) {
    events->push_back(*lighting_event_);
    *lighting_seen = lighting_seq_;
  }
  for (; *next < events_.size(); ++*next) events->push_back(events_[*next]);
  return true;
}

void StudioSession::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutting_down_ = true;
    cancel_.store(true);
  }
  events_changed_.notify_all();
  if (run_thread_.joinable()) run_thread_.join();
}

void StudioSession::Publish(const std::string& name, const std::string& json) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    events_.push_back("event: " + name + "\ndata: " + json + "\n\n");
  }
  events_changed_.notify_all();
}

void StudioSession::PublishLighting(StudioLighting lighting, double wall_ms, bool is_final) {
  const std::string packed = Base64(PackLighting(lighting));
  // sent_ms: the studio's own work on the iteration is done (the page
  // reports it as a part of the latency).
  const Json header = {{"run", lighting.run},
                       {"iteration", lighting.iteration},
                       {"leaves", lighting.illuminance_lux.size()},
                       {"final", is_final},
                       {"wall_ms", wall_ms},
                       {"sent_ms", EpochMilliseconds()}};
  // The header's closing brace makes room for the packed bytes.
  std::string text = header.dump();
  text.pop_back();
  auto event = std::make_shared<std::string>("event: lighting\ndata: " + text + ",\"packed\":\"" +
                                             packed + "\"}\n\n");
  {
    std::lock_guard<std::mutex> lock(mu_);
    lighting_ = std::make_shared<const StudioLighting>(std::move(lighting));
    lighting_event_ = std::move(event);
    ++lighting_seq_;
  }
  events_changed_.notify_all();
}

StatusOr<StudioLighting> StudioSession::LightingAt(const DesignProblem& problem, const double* x,
                                                   int run, int iteration) const {
  RADIOPT_ASSIGN_OR_RETURN(const LightingState* state,
                           problem.model->Evaluate(x, /*with_gradient=*/false));
  const Eigen::VectorXd& area = problem.model->leaf_area_m2();
  RADIOPT_ASSIGN_OR_RETURN(StudioLighting lighting,
                           LightingOf(state->radiosity_rgb_lm_per_m2, state->illuminance_lux,
                                      std::vector<double>(area.data(), area.data() + area.size())));
  lighting.run = run;
  lighting.iteration = iteration;
  return lighting;
}

void StudioSession::RunOptimisation(int run, Goals goals, StudioStart start) {
  // The done event and the end of `running` together: a client that saw
  // the event can start the next run.
  const auto finish = [&](const Json& done) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      events_.push_back("event: done\ndata: " + done.dump() + "\n\n");
      running_ = false;
    }
    events_changed_.notify_all();
  };
  const auto fail = [&](const Status& status) {
    finish({{"run", run}, {"start", ToString(start)}, {"error", status.message()}});
  };
  Publish("status", Json({{"run", run}, {"phase", "building"}, {"start", ToString(start)}}).dump());
  std::shared_ptr<const Scene> start_scene;
  {
    std::lock_guard<std::mutex> lock(mu_);
    start_scene = start == StudioStart::kLastResult ? design_scene_ : nullptr;
  }
  // The last result has the scene's surfaces and lights (only the free
  // variables' values differ), so the goals read for the scene apply to it.
  StatusOr<std::unique_ptr<DesignProblem>> built =
      BuildDesignProblem(start_scene ? *start_scene : scene_, goals, options_.problem);
  if (!built.ok())
    return fail(Status(built.status().code(), "goals.json: " + built.status().message()));
  // The round under way: its problem (whose hierarchy the lighting is
  // given on), and the iterations of the rounds before it, so that a run's
  // iterations count on across rounds.
  const DesignProblem* problem = built->get();
  int iterations_before = 0;
  const auto show_round = [&](int round, const DesignProblem& p) {
    problem = &p;
    std::shared_ptr<const StudioGeometry> geometry = GeometryOf(p.model->solution());
    {
      std::lock_guard<std::mutex> lock(mu_);
      geometry_ = std::move(geometry);
    }
    Publish("status", Json({{"run", run},
                            {"phase", "optimising"},
                            {"round", round},
                            {"start", ToString(start)},
                            {"leaves", p.model->leaf_count()},
                            {"design_entries", p.model->space().size()}})
                          .dump());
  };

  OptimizerOptions optimizer = goals.optimizer;
  if (options_.max_iterations >= 0) optimizer.max_iterations = options_.max_iterations;
  optimizer.cancel = &cancel_;
  Status callback_error;
  optimizer.callback = [&](const IterationReport& it) {
    // The iteration's end, from which the page's latency counts (README
    // "Interactive rates"): before the studio's own work on it.
    const double wall_ms = EpochMilliseconds();
    const int iteration = iterations_before + it.iteration;
    StatusOr<StudioLighting> lighting = LightingAt(*problem, it.x, run, iteration);
    if (!lighting.ok()) {
      callback_error = lighting.status();
      return false;
    }
    Json terms = Json::object();
    for (size_t t = 0; t < it.term_names.size(); ++t)
      terms[it.term_names[t]] = Number(it.term_values[t]);
    const StatusOr<double> worst = problem->WorstViolation(it.x);
    Json event = {{"run", run},
                  {"iteration", iteration},
                  {"stage", it.stage},
                  {"objective", Number(it.objective)},
                  {"terms", terms},
                  {"worst_violation", worst.ok() ? Number(*worst) : Json(nullptr)},
                  {"elapsed_s", it.time_s},
                  {"goals", GoalProgressJson(*problem, it.x)},
                  {"variables", VariableValuesJson(problem->model->space(), it.x)},
                  {"wall_ms", wall_ms}};
    // The lighting first: a client that reads the iteration event and then
    // GET /api/lighting gets this iteration's.
    PublishLighting(std::move(lighting).value(), wall_ms, /*is_final=*/false);
    Publish("iteration", event.dump());
    return !cancel_.load();
  };
  // radiopt_optimize's steps, with its library calls.
  RoundsOptions rounds;
  rounds.max_rounds = options_.rounds;
  rounds.on_round_start = show_round;
  rounds.on_optimized = [&](int, const OptimizerSummary& summary) {
    iterations_before += summary.iterations + 1;  // Iteration 0 is the start.
    Publish("status",
            Json({{"run", run}, {"phase", "checking"}, {"start", ToString(start)}}).dump());
  };
  StatusOr<OptimizationRounds> done =
      OptimizeInRounds(std::move(built).value(), goals, options_.problem, optimizer, rounds);
  if (!callback_error.ok()) return fail(callback_error);
  if (!done.ok()) return fail(done.status());
  const std::shared_ptr<const FinalDesignCheck>& fresh = done->fresh;
  const OptimizationReport& report = done->report;
  const std::string run_dir = out_dir_ + "/run_" + std::to_string(run);
  OptimizationOutputOptions output_options;
  output_options.source_scene_path = options_.scene_path;
  const Status written =
      WriteOptimizationOutputs(run_dir, *done->problems.front(), *fresh, report, output_options);
  if (!written.ok()) return fail(written);
  StatusOr<std::string> report_json = OptimizationReportToJson(report);
  if (!report_json.ok()) return fail(report_json.status());
  StatusOr<StudioLighting> lighting =
      LightingAt(*problem, done->summary.final_x.data(), run, iterations_before - 1);
  if (!lighting.ok()) return fail(lighting.status());
  {
    std::lock_guard<std::mutex> lock(mu_);
    report_json_ = *report_json;
    design_scene_ = std::shared_ptr<const Scene>(fresh, &fresh->design);
    design_solution_ = std::shared_ptr<const RadiositySolution>(fresh, &fresh->solution);
    last_run_dir_ = run_dir;
  }
  // Before the done event, so that a client has the final lighting with it.
  PublishLighting(std::move(lighting).value(), EpochMilliseconds(), /*is_final=*/true);
  Json downloads = Json::array();
  for (const std::string& name : RunFiles()) downloads.push_back("/api/download/" + name);
  finish({{"run", run},
          {"start", ToString(start)},
          {"outcome", ToString(done->summary.outcome)},
          {"rounds", report.rounds},
          {"iterations", report.iterations},
          {"downloads", downloads},
          {"warnings", report.warnings},
          {"report", Json::parse(*report_json)}});
}

}  // namespace radiopt
