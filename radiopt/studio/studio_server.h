// The HTTP side of radiopt_studio (studio/): the JSON API over a
// StudioSession and the single-page app's static files (cpp-httplib).
//
//   GET  /api/scene         surfaces (area, mean/min/max lux and cd/m²), lights, cameras
//   GET  /api/geometry      leaf triangles (positions_m, 9 per leaf), their surface index
//   GET  /api/lighting      per leaf: display sRGB (3 bytes), lux of the latest design
//   GET  /api/lighting.bin  the same, packed (StudioSession::LightingBinary)
//   GET  /api/model.glb     baked.glb of the current design
//   GET  /api/optimized.gltf, /api/after.png   optimized.gltf and after.png of it
//   GET  /api/goals         the current goals.json; PUT replaces it (validated)
//   POST /api/run           starts an optimisation (202; 409 while one runs)
//   POST /api/stop          asks the run to stop after its current iteration
//   GET  /api/events        Server-Sent Events: status, iteration, lighting, done
//   GET  /api/report        report.json of the last run (404 before)
//   GET  /...               files of the app folder only; anything outside is 404
//
// Errors are JSON {"error": "message"} with 400 (bad document), 404
// (unknown path or nothing yet), 409 (a run is going on) or 500.
//
//   StudioServer server(session.get(), "web");
//   int port = server.Bind("127.0.0.1", 0);   // 0: an ephemeral port
//   server.Listen();                          // blocks until Stop()
//
// Thread safety: Stop() may be called from any thread.
#ifndef RADIOPT_STUDIO_STUDIO_SERVER_H_
#define RADIOPT_STUDIO_STUDIO_SERVER_H_

#include <memory>
#include <string>

#include "radiopt/base/status.h"
#include "radiopt/studio/studio_session.h"

namespace radiopt {

// The path of `url_path` inside `root` (both absolute after
// canonicalisation), or NotFound when it does not name a regular file
// inside it ("..", symbolic links out, absolute paths, NUL bytes).
StatusOr<std::string> ResolveStaticPath(const std::string& root, const std::string& url_path);

class StudioServer {
 public:
  // `web_root`: the folder of index.html (and node_modules/three).
  StudioServer(StudioSession* session, std::string web_root);
  ~StudioServer();
  // Binds; returns the port (an ephemeral one for port 0) or Unavailable.
  StatusOr<int> Bind(const std::string& host, int port);
  // Serves until Stop(); false if the server could not run.
  bool Listen();
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace radiopt

#endif  // RADIOPT_STUDIO_STUDIO_SERVER_H_
