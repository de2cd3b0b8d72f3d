#include "radiopt/studio/studio_server.h"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>
#include <vector>

#include "radiopt/base/file_util.h"
#include "radiopt/base/json_parse.h"

// Last, after Eigen (through studio_server.h): httplib pulls in <resolv.h>,
// whose _res macro breaks Eigen's headers (.clang-format keeps it last).
#include <httplib.h>

namespace radiopt {
namespace {

namespace fs = std::filesystem;

// Content types with a parameter: httplib brotli-compresses bare
// "application/json" and "application/javascript" at its highest quality
// when the browser accepts br, which took seconds per lighting update (and
// for three.js) on two cores. Loopback needs no compression.
constexpr char kJson[] = "application/json; charset=utf-8";

void SendError(httplib::Response& res, int http_status, const std::string& message) {
  res.status = http_status;
  res.set_content(nlohmann::json({{"error", message}}).dump(), kJson);
}

int HttpStatusOf(const Status& status) {
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
      return 400;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kFailedPrecondition:
      return 409;
    default:
      return 500;
  }
}

std::string ContentTypeOf(const std::string& path) {
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".js", "application/javascript; charset=utf-8"},
      {".mjs", "application/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", kJson},
      {".png", "image/png"},
      {".svg", "image/svg+xml"}};
  const auto it = kTypes.find(fs::path(path).extension().string());
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

}  // namespace

StatusOr<std::string> ResolveStaticPath(const std::string& root, const std::string& url_path) {
  const Status not_found = NotFoundError("no file '" + url_path + "' in the app folder");
  if (url_path.find('\0') != std::string::npos || url_path.find('\\') != std::string::npos)
    return not_found;
  std::error_code error;
  const fs::path base = fs::canonical(root, error);
  if (error) return NotFoundError("app folder '" + root + "': " + error.message());
  std::string relative = url_path;
  while (!relative.empty() && relative.front() == '/') relative.erase(0, 1);
  if (relative.empty() || relative.back() == '/') relative += "index.html";
  for (const fs::path& part : fs::path(relative))
    if (part == "..") return not_found;
  // canonical resolves symbolic links, so a link out of the folder is caught too.
  const fs::path file = fs::canonical(base / relative, error);
  if (error || !fs::is_regular_file(file, error)) return not_found;
  const std::string base_text = base.string() + "/", file_text = file.string();
  if (file_text.compare(0, base_text.size(), base_text) != 0) return not_found;
  return file_text;
}

struct StudioServer::Impl {
  StudioSession* session;
  std::string web_root;
  httplib::Server http;
};

StudioServer::StudioServer(StudioSession* session, std::string web_root)
    : impl_(std::make_unique<Impl>()) {
  impl_->session = session;
  impl_->web_root = std::move(web_root);
  httplib::Server& http = impl_->http;
  // Short keep-alive, so that Stop() does not wait long on idle connections.
  http.set_keep_alive_timeout(1);
  // A browser opens spare connections that send nothing; each holds a
  // worker until the read timeout. With httplib's default 8 workers and 5 s
  // that queued the page's requests for ~5 s: more workers, a shorter wait.
  http.set_read_timeout(1);
  http.new_task_queue = [] { return new httplib::ThreadPool(32); };
  http.set_payload_max_length(16 << 20);
  // TCP_NODELAY (httplib's default is off): a small write such as an event
  // goes out at once instead of waiting, behind an unacknowledged segment,
  // for the client's delayed ACK (Nagle's algorithm).
  http.set_tcp_nodelay(true);
  auto json = [](httplib::Response& res, const std::string& body) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(body, kJson);
  };

  http.Get("/api/scene", [=](const httplib::Request&, httplib::Response& res) {
    json(res, session->SceneJson());
  });
  http.Get("/api/geometry", [=](const httplib::Request&, httplib::Response& res) {
    json(res, session->GeometryJson());
  });
  http.Get("/api/lighting", [=](const httplib::Request&, httplib::Response& res) {
    json(res, session->LightingJson());
  });
  http.Get("/api/lighting.bin", [=](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(session->LightingBinary(), "application/octet-stream");
  });
  http.Get("/api/goals", [=](const httplib::Request&, httplib::Response& res) {
    json(res, session->GoalsText());
  });
  http.Put("/api/goals", [=](const httplib::Request& req, httplib::Response& res) {
    const Status set = session->SetGoals(req.body);
    if (!set.ok()) return SendError(res, HttpStatusOf(set), set.message());
    json(res, R"({"ok": true})");
  });
  http.Post("/api/run", [=](const httplib::Request& req, httplib::Response& res) {
    // Optional body {"start": "scene" | "last"}; no body = "scene".
    StudioStart start = StudioStart::kScene;
    if (!req.body.empty()) {
      const StatusOr<nlohmann::json> parsed = ParseJson(req.body, "POST /api/run");
      if (!parsed.ok() || !parsed->is_object())
        return SendError(res, 400,
                         "POST /api/run: the body is not a JSON object ({\"start\": \"scene\"})");
      const nlohmann::json& body = *parsed;
      for (const auto& [key, value] : body.items())
        if (key != "start")
          return SendError(res, 400, "POST /api/run: unknown key '" + key + "' (start)");
      if (body.contains("start")) {
        if (!body["start"].is_string())
          return SendError(res, 400, "POST /api/run: start must be \"scene\" or \"last\"");
        StatusOr<StudioStart> parsed = ParseStudioStart(body["start"].get<std::string>());
        if (!parsed.ok()) return SendError(res, 400, "POST /api/run: " + parsed.status().message());
        start = *parsed;
      }
    }
    const Status started = session->StartRun(start);
    if (!started.ok()) return SendError(res, HttpStatusOf(started), started.message());
    res.status = 202;
    json(res, R"({"started": true})");
  });
  http.Post("/api/stop", [=](const httplib::Request&, httplib::Response& res) {
    json(res, session->Stop() ? R"({"stopping": true})" : R"({"stopping": false})");
  });
  http.Get("/api/report", [=](const httplib::Request&, httplib::Response& res) {
    StatusOr<std::string> report = session->ReportJson();
    if (!report.ok())
      return SendError(res, HttpStatusOf(report.status()), report.status().message());
    res.set_header("Content-Disposition", "attachment; filename=\"report.json\"");
    json(res, *report);
  });
  http.Get("/api/model.glb", [=](const httplib::Request&, httplib::Response& res) {
    StatusOr<std::string> glb = session->ModelGlb();
    if (!glb.ok()) return SendError(res, HttpStatusOf(glb.status()), glb.status().message());
    res.set_header("Content-Disposition", "attachment; filename=\"baked.glb\"");
    res.set_content(*glb, "model/gltf-binary");
  });
  http.Get("/api/optimized.gltf", [=](const httplib::Request&, httplib::Response& res) {
    StatusOr<std::string> gltf = session->OptimizedGltf();
    if (!gltf.ok()) return SendError(res, HttpStatusOf(gltf.status()), gltf.status().message());
    res.set_header("Content-Disposition", "attachment; filename=\"optimized.gltf\"");
    res.set_content(*gltf, "model/gltf+json");
  });
  http.Get("/api/after.png", [=](const httplib::Request&, httplib::Response& res) {
    StatusOr<std::string> png = session->AfterPng();
    if (!png.ok()) return SendError(res, HttpStatusOf(png.status()), png.status().message());
    res.set_content(*png, "image/png");
  });
  http.Get(R"(/api/download/([^/]+))", [=](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    StatusOr<std::string> file = session->RunFile(name);
    if (!file.ok()) return SendError(res, HttpStatusOf(file.status()), file.status().message());
    const auto ends = [&](const char* tail) {
      const std::string t = tail;
      return name.size() >= t.size() && name.compare(name.size() - t.size(), t.size(), t) == 0;
    };
    const char* type = ends(".png")    ? "image/png"
                       : ends(".glb")  ? "model/gltf-binary"
                       : ends(".gltf") ? "model/gltf+json"
                                       : kJson;
    res.set_header("Cache-Control", "no-store");
    res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
    res.set_content(*file, type);
  });
  http.Get("/api/events", [=](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    const size_t first = session->FirstEventOfCurrentRun();
    res.set_chunked_content_provider(
        "text/event-stream", [session, next = first, lighting_seen = uint64_t{0}](
                                 size_t, httplib::DataSink& sink) mutable {
          std::vector<std::string> events;
          if (!session->WaitForEvents(&next, &lighting_seen, std::chrono::milliseconds(500),
                                      &events)) {
            sink.done();
            return true;
          }
          // A comment line when idle: writing is how a closed client is noticed.
          if (events.empty()) events.push_back(": idle\n\n");
          for (const std::string& e : events)
            if (!sink.write(e.data(), e.size())) return false;
          return true;
        });
  });
  http.Get("/api/.*", [](const httplib::Request& req, httplib::Response& res) {
    SendError(res, 404, "no API endpoint GET " + req.path);
  });
  http.Get("/.*", [this](const httplib::Request& req, httplib::Response& res) {
    StatusOr<std::string> path = ResolveStaticPath(impl_->web_root, req.path);
    if (!path.ok()) return SendError(res, 404, path.status().message());
    StatusOr<std::string> body = ReadFileToString(*path);
    if (!body.ok()) return SendError(res, 404, body.status().message());
    res.set_content(*body, ContentTypeOf(*path).c_str());
  });
}

StudioServer::~StudioServer() { Stop(); }

StatusOr<int> StudioServer::Bind(const std::string& host, int port) {
  const int bound = port == 0 ? impl_->http.bind_to_any_port(host)
                              : (impl_->http.bind_to_port(host, port) ? port : -1);
  if (bound <= 0)
    return UnavailableError("cannot listen on " + host + ":" + std::to_string(port) +
                            " (in use, or not an address of this machine)");
  return bound;
}

bool StudioServer::Listen() { return impl_->http.listen_after_bind(); }

void StudioServer::Stop() {
  if (impl_ && impl_->http.is_running()) impl_->http.stop();
}

}  // namespace radiopt
