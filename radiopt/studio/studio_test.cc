// The studio's HTTP API against a real server on an ephemeral loopback
// port, driven by cpp-httplib's client: every endpoint, bad documents,
// a second run while one runs, stopping mid-run, a client that goes away,
// and static paths that try to leave the app folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "radiopt/studio/studio_server.h"
#include "radiopt/studio/studio_session.h"
// After Eigen: httplib pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace radiopt {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::string kScene = RADIOPT_TESTDATA_DIR "/default/conference_room.gltf";

// Only light outputs free: the lighting is linear in the design, so a run
// is quick; at least 500 lx on the table for the least energy.
const char kEmissionGoals[] = R"({
  "variables": [
    {"surface": "CeilingLight1", "emission": {"max": 20000}},
    {"surface": "CeilingLight2", "emission": {"max": 20000}},
    {"light": "Spot1", "flux": {"max": 5000}}
  ],
  "objective": {"energy": 1e-4},
  "constraints": [{"surfaces": ["DeskTop"], "min": 500, "weight": 10, "label": "desk"}]
})";

// Aims and beams free too (nonlinear, many iterations): for stopping.
const char kLongGoals[] = R"({
  "variables": [
    {"light": "Spot1", "flux": {"max": 5000}, "direction": true, "exponent": {"min": 1, "max": 200}},
    {"light": "Spot2", "flux": {"max": 5000}, "direction": true, "exponent": {"min": 1, "max": 200}}
  ],
  "objective": {"energy": 1e-4, "non_uniform": 1},
  "constraints": [{"surfaces": ["DeskTop"], "min": 2000, "weight": 10}],
  "solver": {"max_iterations": 100000, "function_tolerance": 1e-15, "gradient_tolerance": 1e-30,
             "parameter_tolerance": 1e-30}
})";

struct Event {
  std::string name;
  Json data;
};

// Reads Server-Sent Events from `client` until `enough` says so (or the
// stream ends / times out).
std::vector<Event> ReadEvents(httplib::Client& client,
                              const std::function<bool(const std::vector<Event>&)>& enough) {
  std::vector<Event> events;
  std::string buffer;
  client.Get("/api/events", [&](const char* data, size_t size) {
    buffer.append(data, size);
    for (size_t end; (end = buffer.find("\n\n")) != std::string::npos;) {
      const std::string block = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      if (block.rfind("event: ", 0) != 0) continue;  // A comment (idle).
      const size_t newline = block.find('\n');
      Event e{block.substr(7, newline - 7), Json::parse(block.substr(newline + 7))};
      events.push_back(e);
      if (enough(events)) return false;
    }
    return true;
  });
  return events;
}

// A little-endian uint32 at `offset` (StudioSession::LightingBinary's layout).
uint32_t Read32(const std::string& bytes, size_t offset) {
  uint32_t v = 0;
  for (int b = 0; b < 4; ++b)
    v |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[offset + b])) << (8 * b);
  return v;
}

// RFC 4648 base64 with padding; "!" marks a character outside the alphabet.
std::string Base64Decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  if (text.size() % 4 != 0) return "!";
  std::string out;
  for (size_t i = 0; i < text.size(); i += 4) {
    uint32_t v = 0;
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      const size_t d = alphabet.find(c);
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        ++pad;
      } else if (d == std::string::npos || pad > 0) {
        return "!";
      }
      v = (v << 6) | (c == '=' ? 0u : static_cast<uint32_t>(d));
    }
    out.push_back(static_cast<char>(v >> 16));
    if (pad < 2) out.push_back(static_cast<char>((v >> 8) & 0xff));
    if (pad < 1) out.push_back(static_cast<char>(v & 0xff));
  }
  return out;
}

class StudioApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    web_root_ =
        new fs::path(fs::temp_directory_path() / ("studio_test_web_" + std::to_string(::getpid())));
    fs::create_directories(*web_root_ / "app" / "sub");
    std::ofstream(*web_root_ / "app" / "index.html") << "<title>studio</title>";
    std::ofstream(*web_root_ / "app" / "sub" / "page.js") << "export {};";
    std::ofstream(*web_root_ / "secret.txt") << "outside the app folder";
    fs::create_symlink(*web_root_ / "secret.txt", *web_root_ / "app" / "link.txt");

    StudioOptions options;
    options.scene_path = kScene;
    options.goals_path = RADIOPT_TESTDATA_DIR "/goals/emission_only.json";
    // A coarse hierarchy: the API, not the lighting, is under test.
    options.problem.radiosity.refinement.bf_threshold_relative = 3e-3;
    options.problem.radiosity.refinement.min_element_area_m2 = 0.05;
    options.problem.radiosity.threads = 2;
    StatusOr<std::unique_ptr<StudioSession>> session = StudioSession::Create(options);
    ASSERT_TRUE(session.ok()) << session.status();
    session_ = session->release();
    server_ = new StudioServer(session_, (*web_root_ / "app").string());
    StatusOr<int> port = server_->Bind("127.0.0.1", 0);
    ASSERT_TRUE(port.ok()) << port.status();
    port_ = *port;
    listener_ = new std::thread([] { server_->Listen(); });
  }
  static void TearDownTestSuite() {
    session_->Shutdown();
    server_->Stop();
    listener_->join();
    delete listener_;
    delete server_;
    delete session_;
    fs::remove_all(*web_root_);
    delete web_root_;
  }
  void TearDown() override {
    session_->Stop();
    session_->WaitForRun();
  }
  static httplib::Client Client() {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(std::chrono::seconds(120));
    return client;
  }
  static Json Body(const httplib::Result& r) { return Json::parse(r->body); }

  static fs::path* web_root_;
  static StudioSession* session_;
  static StudioServer* server_;
  static std::thread* listener_;
  static int port_;
};
fs::path* StudioApi::web_root_ = nullptr;
StudioSession* StudioApi::session_ = nullptr;
StudioServer* StudioApi::server_ = nullptr;
std::thread* StudioApi::listener_ = nullptr;
int StudioApi::port_ = 0;

TEST_F(StudioApi, SceneSummaryNamesSurfacesLightsAndCameras) {
  httplib::Client client = Client();
  const httplib::Result r = client.Get("/api/scene");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json; charset=utf-8");
  const Json scene = Body(r);
  bool desk = false;
  for (const Json& s : scene["surfaces"]) {
    if (s["name"] != "DeskTop") continue;
    desk = true;
    EXPECT_GT(s["area_m2"].get<double>(), 0.5);
    const Json& lux = s["illuminance_lux"];
    EXPECT_GT(lux["mean"].get<double>(), 0.0);
    EXPECT_LE(lux["min"].get<double>(), lux["mean"].get<double>());
    EXPECT_GE(lux["max"].get<double>(), lux["mean"].get<double>());
    EXPECT_GT(s["luminance_cd_per_m2"]["mean"].get<double>(), 0.0);
  }
  EXPECT_TRUE(desk) << scene["surfaces"].dump();
  ASSERT_EQ(scene["lights"].size(), 3u);
  EXPECT_EQ(scene["lights"][0]["name"], "Spot1");
  EXPECT_GE(scene["cameras"].size(), 1u);
  EXPECT_EQ(scene["objective_terms"].size(), 7u);
}

TEST_F(StudioApi, GeometryAndLightingCoverTheSameLeaves) {
  httplib::Client client = Client();
  // As a browser asks: the per-iteration lighting must not be compressed
  // (brotli at httplib's quality took seconds per update).
  const httplib::Result compressed =
      client.Get("/api/lighting", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_EQ(compressed->status, 200);
  EXPECT_EQ(compressed->get_header_value("Content-Encoding"), "");
  const Json geometry = Body(client.Get("/api/geometry"));
  const Json lighting = Body(client.Get("/api/lighting"));
  const size_t leaves = geometry["leaves"].get<size_t>();
  ASSERT_GT(leaves, 100u);
  EXPECT_EQ(geometry["positions_m"].size(), 9 * leaves);
  EXPECT_EQ(geometry["leaf_surface"].size(), leaves);
  EXPECT_EQ(lighting["display_srgb"].size(), 3 * leaves);
  EXPECT_EQ(lighting["illuminance_lux"].size(), leaves);
  EXPECT_EQ(lighting["iteration"], -1);
  // The lit room is not black.
  int bright = 0;
  for (const Json& v : lighting["display_srgb"]) bright += v.get<int>() > 64;
  EXPECT_GT(bright, static_cast<int>(leaves));
}

TEST_F(StudioApi, PackedLightingHoldsTheSameValuesAsTheJson) {
  httplib::Client client = Client();
  const Json lighting = Body(client.Get("/api/lighting"));
  const httplib::Result packed = client.Get("/api/lighting.bin", {{"Accept-Encoding", "gzip, br"}});
  ASSERT_EQ(packed->status, 200);
  EXPECT_EQ(packed->get_header_value("Content-Encoding"), "");
  const std::string& body = packed->body;
  const size_t leaves = lighting["leaves"].get<size_t>();
  ASSERT_EQ(body.size(), 16 + 7 * leaves);
  auto read32 = [&body](size_t offset) { return Read32(body, offset); };
  EXPECT_EQ(static_cast<int32_t>(read32(0)), lighting["run"].get<int>());
  EXPECT_EQ(static_cast<int32_t>(read32(4)), lighting["iteration"].get<int>());
  EXPECT_EQ(read32(8), leaves);
  EXPECT_EQ(read32(12), 0u);
  for (size_t i = 0; i < leaves; ++i) {
    const uint32_t bits = read32(16 + 4 * i);
    float lux;
    std::memcpy(&lux, &bits, sizeof lux);
    ASSERT_EQ(lux, lighting["illuminance_lux"][i].get<float>()) << "leaf " << i;
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(static_cast<unsigned char>(body[16 + 4 * leaves + 3 * i + c]),
                lighting["display_srgb"][3 * i + c].get<int>())
          << "leaf " << i;
  }
}

// Each iteration's lighting comes in the stream (the page makes no request
// per iteration): a `lighting` event with /api/lighting.bin's bytes in
// base64, stamped with its iteration event's end time; the last one, the
// final design's, comes before the done event and is what
// /api/lighting.bin serves after the run.
TEST_F(StudioApi, LightingEventsCarryEachIterationsPackedLighting) {
  httplib::Client client = Client();
  ASSERT_EQ(client.Put("/api/goals", kEmissionGoals, "application/json")->status, 200);
  ASSERT_EQ(client.Post("/api/run")->status, 202);
  httplib::Client events_client = Client();
  const std::vector<Event> events = ReadEvents(
      events_client, [](const std::vector<Event>& e) { return e.back().name == "done"; });
  ASSERT_EQ(events.back().name, "done");
  std::map<int, double> wall_ms_of_iteration;
  for (const Event& e : events)
    if (e.name == "iteration")
      wall_ms_of_iteration[e.data["iteration"].get<int>()] = e.data["wall_ms"].get<double>();
  const Event* last = nullptr;
  int iteration_lightings = 0;
  for (const Event& e : events) {
    if (e.name != "lighting") continue;
    const std::string packed = Base64Decode(e.data["packed"].get<std::string>());
    const size_t leaves = e.data["leaves"].get<size_t>();
    ASSERT_EQ(packed.size(), 16 + 7 * leaves) << e.data["iteration"];
    const int iteration = e.data["iteration"].get<int>();
    EXPECT_EQ(static_cast<int32_t>(Read32(packed, 0)), e.data["run"].get<int>());
    EXPECT_EQ(static_cast<int32_t>(Read32(packed, 4)), iteration);
    EXPECT_EQ(Read32(packed, 8), leaves);
    EXPECT_LE(e.data["wall_ms"].get<double>(), e.data["sent_ms"].get<double>());
    if (!e.data["final"].get<bool>()) {
      ++iteration_lightings;
      ASSERT_EQ(wall_ms_of_iteration.count(iteration), 1u) << "lighting of iteration " << iteration;
      EXPECT_EQ(e.data["wall_ms"].get<double>(), wall_ms_of_iteration[iteration]);
    }
    last = &e;
  }
  EXPECT_GE(iteration_lightings, 1);
  ASSERT_NE(last, nullptr);
  EXPECT_TRUE(last->data["final"].get<bool>());
  EXPECT_EQ(last->data["iteration"].get<int>(), wall_ms_of_iteration.rbegin()->first);
  const httplib::Result bin = client.Get("/api/lighting.bin");
  ASSERT_EQ(bin->status, 200);
  EXPECT_EQ(Base64Decode(last->data["packed"].get<std::string>()), bin->body);
}

TEST_F(StudioApi, GoalsRoundTripAndBadDocumentsAreRefusedWithTheReadersMessage) {
  httplib::Client client = Client();
  const httplib::Result initial = client.Get("/api/goals");
  ASSERT_EQ(initial->status, 200);
  EXPECT_NE(initial->body.find("CeilingLight4"), std::string::npos) << "starts with --goals' file";

  const httplib::Result bad_json =
      client.Put("/api/goals", "{\"variables\": [", "application/json");
  ASSERT_EQ(bad_json->status, 400);
  EXPECT_NE(Body(bad_json)["error"].get<std::string>().find("goals.json: not valid JSON"),
            std::string::npos)
      << bad_json->body;

  const std::string unknown =
      R"({"variables": [{"surface": "NoSuchDesk", "emission": {"max": 10}}], "objective": {"energy": 1}})";
  const httplib::Result bad_name = client.Put("/api/goals", unknown, "application/json");
  ASSERT_EQ(bad_name->status, 400);
  EXPECT_NE(Body(bad_name)["error"].get<std::string>().find(
                "goals.json: variables[0].surface: no surface named 'NoSuchDesk'"),
            std::string::npos)
      << bad_name->body;
  EXPECT_EQ(client.Get("/api/goals")->body, initial->body) << "a refused document changes nothing";

  const httplib::Result put = client.Put("/api/goals", kEmissionGoals, "application/json");
  ASSERT_EQ(put->status, 200) << put->body;
  EXPECT_EQ(client.Get("/api/goals")->body, kEmissionGoals);
}

TEST_F(StudioApi, RunStreamsIterationsThenTheReport) {
  httplib::Client client = Client();
  ASSERT_EQ(client.Put("/api/goals", kEmissionGoals, "application/json")->status, 200);
  const httplib::Result none = client.Get("/api/report");
  ASSERT_EQ(none->status, 404);
  EXPECT_TRUE(Body(none).contains("error"));

  ASSERT_EQ(client.Post("/api/run")->status, 202);
  httplib::Client events_client = Client();
  const std::vector<Event> events = ReadEvents(
      events_client, [](const std::vector<Event>& e) { return e.back().name == "done"; });
  ASSERT_FALSE(events.empty());
  ASSERT_EQ(events.back().name, "done") << events.back().data.dump();
  int iterations = 0;
  double last_elapsed = -1.0;
  for (const Event& e : events) {
    if (e.name != "iteration") continue;
    EXPECT_EQ(e.data["iteration"].get<int>(), iterations)
        << "one event per BFGS iteration, in order";
    ++iterations;
    EXPECT_TRUE(e.data["objective"].is_number());
    EXPECT_TRUE(e.data["terms"].contains("energy")) << e.data.dump();
    EXPECT_TRUE(e.data["worst_violation"].is_number());
    EXPECT_GE(e.data["elapsed_s"].get<double>(), last_elapsed);
    last_elapsed = e.data["elapsed_s"].get<double>();
    ASSERT_EQ(e.data["goals"].size(), 1u);
    EXPECT_EQ(e.data["goals"][0]["label"], "desk");
    EXPECT_EQ(e.data["goals"][0]["constraint"], 0);
    EXPECT_EQ(e.data["variables"].size(), 3u);
  }
  EXPECT_GE(iterations, 3);
  const Json& report = events.back().data["report"];
  ASSERT_EQ(report["constraints"].size(), 1u);
  // 500 lx for the least energy: the goal ends met, at its bound.
  EXPECT_TRUE(report["constraints"][0]["satisfied"].get<bool>()) << report.dump(2);
  EXPECT_NEAR(report["constraints"][0]["achieved"].get<double>(), 500.0, 25.0) << report.dump(2);
  // radiopt_optimize's report: the fresh solve's value, the model's beside it.
  EXPECT_NEAR(report["constraints"][0]["model"].get<double>(), 500.0, 25.0) << report.dump(2);
  EXPECT_EQ(events.back().data["start"], "scene");
  EXPECT_EQ(report["iterations"].get<int>() + 1, iterations) << "iteration 0 is the start";

  const httplib::Result saved = client.Get("/api/report");
  ASSERT_EQ(saved->status, 200);
  EXPECT_EQ(Body(saved), report);
  // The page's lighting is now the final design's: the desk near 500 lx.
  const Json scene = Body(client.Get("/api/scene"));
  for (const Json& s : scene["surfaces"])
    if (s["name"] == "DeskTop")
      EXPECT_NEAR(s["illuminance_lux"]["mean"].get<double>(), 500.0, 25.0);

  const httplib::Result glb = client.Get("/api/model.glb");
  ASSERT_EQ(glb->status, 200);
  ASSERT_GT(glb->body.size(), 1000u);
  EXPECT_EQ(glb->body.substr(0, 4), "glTF");
  const httplib::Result gltf = client.Get("/api/optimized.gltf");
  ASSERT_EQ(gltf->status, 200) << gltf->body;
  const Json written = Json::parse(gltf->body);
  EXPECT_EQ(written["asset"]["version"], "2.0");
  EXPECT_EQ(gltf->body.find("\"uri\": \"conference_room"), std::string::npos) << "self-contained";
  const httplib::Result png = client.Get("/api/after.png");
  ASSERT_EQ(png->status, 200) << png->body;
  EXPECT_EQ(png->body.substr(1, 3), "PNG");
}

// What radiopt_optimize writes, offered for download; then a run from the
// last result starts at its final design.
TEST_F(StudioApi, RunFilesDownloadAndARunCanStartFromTheLastResult) {
  httplib::Client client = Client();
  ASSERT_EQ(client.Put("/api/goals", kEmissionGoals, "application/json")->status, 200);
  ASSERT_EQ(client.Post("/api/run", R"({"start": "scene"})", "application/json")->status, 202);
  httplib::Client events_client = Client();
  std::vector<Event> events = ReadEvents(
      events_client, [](const std::vector<Event>& e) { return e.back().name == "done"; });
  ASSERT_EQ(events.back().name, "done");
  const Json first = events.back().data["report"];
  ASSERT_EQ(events.back().data["downloads"].size(), StudioSession::RunFiles().size());

  const std::vector<std::pair<std::string, std::string>> files = {
      {"report.json", "{"},
      {"solution.json", "{"},
      {"optimized.gltf", "{"},
      {"baked.glb", "glTF"},
      {"before.png", "\x89PNG"},
      {"after.png", "\x89PNG"},
      {"falsecolor_after.png", "\x89PNG"}};
  for (const auto& [name, magic] : files) {
    const httplib::Result r = client.Get("/api/download/" + name);
    ASSERT_EQ(r->status, 200) << name << ": " << r->body;
    EXPECT_EQ(r->body.substr(0, magic.size()), magic) << name;
    EXPECT_NE(r->get_header_value("Content-Disposition").find(name), std::string::npos) << name;
  }
  EXPECT_EQ(Json::parse(client.Get("/api/download/report.json")->body), first);
  for (const char* bad :
       {"/api/download/secret.txt", "/api/download/..%2Fsecret.txt", "/api/download/"}) {
    const httplib::Result r = client.Get(bad);
    EXPECT_EQ(r->status, 404) << bad;
    EXPECT_TRUE(Body(r).contains("error")) << bad;
  }
  // Bad run requests: not JSON, an unknown key, an unknown start.
  for (const char* body :
       {"{not json", R"({"begin": "scene"})", R"({"start": "middle"})", R"({"start": 1})"}) {
    const httplib::Result r = client.Post("/api/run", body, "application/json");
    EXPECT_EQ(r->status, 400) << body;
    EXPECT_TRUE(Body(r).contains("error")) << body;
  }
  EXPECT_FALSE(session_->running());

  ASSERT_EQ(client.Post("/api/run", R"({"start": "last"})", "application/json")->status, 202);
  events = ReadEvents(events_client,
                      [](const std::vector<Event>& e) { return e.back().name == "done"; });
  ASSERT_EQ(events.back().name, "done") << events.back().data.dump();
  EXPECT_EQ(events.back().data["start"], "last");
  const Json& second = events.back().data["report"];
  ASSERT_EQ(second["variables"].size(), first["variables"].size());
  for (size_t v = 0; v < first["variables"].size(); ++v) {
    // A design starts at least 1e-6 of each range inside its bounds
    // (DesignSpace::InitialPoint), where an optimum may lie closer: the
    // ceiling lights' emission ends within 0.02 lm/m² of 0 on some hierarchies.
    const double range = first["variables"][v]["kind"] == "flux" ? 5000.0 : 20000.0;
    const double was = std::clamp(first["variables"][v]["final"].get<double>(), 1e-6 * range,
                                  range - 1e-6 * range);
    EXPECT_NEAR(second["variables"][v]["initial"].get<double>(), was, 1e-9 * std::abs(was) + 1e-9)
        << first["variables"][v]["target"];
  }
  // The second run's problem is solved on the hierarchy the first run's
  // fresh solve refined for the same design, so the desk starts at what
  // that solve achieved.
  const double achieved = first["constraints"][0]["achieved"].get<double>();
  EXPECT_NEAR(second["constraints"][0]["initial"].get<double>(), achieved, 1e-3 * achieved);
}

TEST_F(StudioApi, SecondRunIsRefusedAndStopEndsARunMidWay) {
  httplib::Client client = Client();
  ASSERT_EQ(client.Put("/api/goals", kLongGoals, "application/json")->status, 200);
  ASSERT_EQ(client.Post("/api/run")->status, 202);
  const httplib::Result again = client.Post("/api/run");
  ASSERT_EQ(again->status, 409);
  EXPECT_NE(Body(again)["error"].get<std::string>().find("already running"), std::string::npos);

  httplib::Client events_client = Client();
  bool stopped = false;
  const std::vector<Event> events = ReadEvents(events_client, [&](const std::vector<Event>& e) {
    if (e.back().name == "iteration" && e.back().data["iteration"] == 2 && !stopped) {
      stopped = true;
      EXPECT_EQ(Client().Post("/api/stop")->body, R"({"stopping": true})");
    }
    return e.back().name == "done";
  });
  ASSERT_TRUE(stopped);
  ASSERT_EQ(events.back().name, "done");
  EXPECT_EQ(events.back().data["outcome"], "cancelled") << events.back().data.dump();
  EXPECT_LE(events.back().data["iterations"].get<int>(), 4) << "stops after the current iteration";
  EXPECT_FALSE(session_->running());
  EXPECT_EQ(client.Post("/api/stop")->body, R"({"stopping": false})");
}

TEST_F(StudioApi, AClientThatGoesAwayMidStreamLeavesTheServerServing) {
  httplib::Client client = Client();
  ASSERT_EQ(client.Put("/api/goals", kLongGoals, "application/json")->status, 200);
  ASSERT_EQ(client.Post("/api/run")->status, 202);
  for (int i = 0; i < 3; ++i) {  // Each reader hangs up after its first event.
    httplib::Client reader = Client();
    const std::vector<Event> first =
        ReadEvents(reader, [](const std::vector<Event>&) { return true; });
    ASSERT_EQ(first.size(), 1u);
  }
  EXPECT_TRUE(session_->running());
  EXPECT_EQ(client.Get("/api/scene")->status, 200);
  httplib::Client reader = Client();
  const std::vector<Event> later = ReadEvents(reader, [](const std::vector<Event>& e) {
    return e.back().name == "iteration" && e.back().data["iteration"].get<int>() >= 1;
  });
  EXPECT_EQ(later.back().name, "iteration") << "the run went on";
}

TEST_F(StudioApi, StaticFilesComeFromTheAppFolderOnly) {
  httplib::Client client = Client();
  const httplib::Result index = client.Get("/");
  ASSERT_EQ(index->status, 200);
  EXPECT_EQ(index->body, "<title>studio</title>");
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const httplib::Result js = client.Get("/sub/page.js");
  ASSERT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
  for (const std::string path : {"/../secret.txt", "/%2e%2e/secret.txt", "/sub/../../secret.txt",
                                 "/sub/%2E%2E/%2E%2E/secret.txt", "/..%2fsecret.txt", "/link.txt",
                                 "/nothing.html", "//etc/passwd", "/%2fetc/passwd"}) {
    const httplib::Result r = client.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path << ": " << r->body;
    EXPECT_EQ(r->body.find("outside the app folder"), std::string::npos) << path;
  }
  const httplib::Result unknown = client.Get("/api/nothing");
  ASSERT_EQ(unknown->status, 404);
  EXPECT_NE(Body(unknown)["error"].get<std::string>().find("/api/nothing"), std::string::npos);
}

TEST(StudioSession, TheLastResultIsRefusedBeforeAnyRunAndStartNamesAreChecked) {
  StudioOptions options;
  options.scene_path = kScene;
  options.goals_path = RADIOPT_TESTDATA_DIR "/goals/emission_only.json";
  options.problem.radiosity.refinement.bf_threshold_relative = 3e-3;
  options.problem.radiosity.refinement.min_element_area_m2 = 0.05;
  StatusOr<std::unique_ptr<StudioSession>> session = StudioSession::Create(options);
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_FALSE((*session)->has_result());
  const Status last = (*session)->StartRun(StudioStart::kLastResult);
  EXPECT_EQ(last.code(), StatusCode::kFailedPrecondition) << last;
  EXPECT_FALSE((*session)->running());
  EXPECT_EQ((*session)->RunFile("report.json").status().code(), StatusCode::kNotFound);
  EXPECT_EQ((*session)->RunFile("../goals.json").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ParseStudioStart("scene").value(), StudioStart::kScene);
  EXPECT_EQ(ParseStudioStart("last").value(), StudioStart::kLastResult);
  EXPECT_FALSE(ParseStudioStart("Scene").ok());
}

TEST(ResolveStaticPath, RefusesEveryWayOut) {
  const fs::path root =
      fs::temp_directory_path() / ("studio_resolve_" + std::to_string(::getpid()));
  fs::create_directories(root / "app");
  std::ofstream(root / "app" / "index.html") << "x";
  std::ofstream(root / "app.txt") << "beside, shares the prefix";
  const std::string app = (root / "app").string();
  StatusOr<std::string> index = ResolveStaticPath(app, "/");
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_EQ(*index, fs::canonical(root / "app" / "index.html").string());
  for (const std::string& path : std::vector<std::string>{
           "/../app.txt", "/../app/../app.txt", "/./../app.txt", "/a\\..\\..\\app.txt",
           std::string("/index.html\0x", 13), "/app/"}) {
    EXPECT_FALSE(ResolveStaticPath(app, path).ok()) << path;
  }
  EXPECT_EQ(ResolveStaticPath(app + "/missing", "/").status().code(), StatusCode::kNotFound);
  fs::remove_all(root);
}

}  // namespace
}  // namespace radiopt
