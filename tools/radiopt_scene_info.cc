// radiopt_scene_info: reads a glTF scene the way radiopt does and prints what
// it found: surfaces (triangles, area, reflectance, emission), lights (type,
// position, aim, exponent, flux, on-axis intensity, efficacy), cameras and
// totals. Use it to check a scene before optimising it.
//
//   radiopt_scene_info --scene=testdata/default/conference_room.gltf
//
// Exit codes: 0 the scene is valid; 1 the scene could not be read (every
// problem is printed on stderr, one per line); 2 bad command line.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/scene.h"
#include "tools/flag_syntax.h"
#include "tools/tool_help.h"

DEFINE_string(scene, RADIOPT_TESTDATA_DIR "/default/conference_room.gltf",
              "glTF 2.0 scene to describe (.gltf or .glb).");

namespace {

// Rounds values that would print as "-0.000" to zero.
double Tidy(double x) { return std::abs(x) < 5e-4 ? 0.0 : x; }

std::string Vec(const radiopt::Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", Tidy(v.x()), Tidy(v.y()), Tidy(v.z()));
  return buf;
}

std::string Rgb3(const radiopt::Rgb& c) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", c[0], c[1], c[2]);
  return buf;
}

void PrintScene(const std::string& path, const radiopt::Scene& scene) {
  using radiopt::Luminance;
  std::printf("scene: %s\n", path.c_str());
  std::printf("\nsurfaces (%zu):\n", scene.surfaces.size());
  std::printf("  %-24s %9s %11s  %-24s %14s %12s\n", "name", "triangles", "area_m2",
              "reflectance_rgb", "exitance_lm/m2", "flux_lm");
  for (const radiopt::Surface& s : scene.surfaces) {
    const radiopt::Material& m = scene.materials[s.material];
    std::printf("  %-24s %9zu %11.4f  %-24s", s.name.c_str(), s.triangles.size(), s.AreaM2(),
                Rgb3(m.reflectance).c_str());
    if (m.IsEmitter()) {
      const double exitance = Luminance(m.EmittedExitanceLmPerM2());
      std::printf(" %14.3f %12.3f", exitance, exitance * s.AreaM2());
    }
    if (s.twin >= 0) std::printf("  double-sided, %s side", s.back_side ? "back" : "front");
    std::printf("\n");
  }
  std::printf("\nlights (%zu):\n", scene.lights.size());
  for (const radiopt::Light& l : scene.lights) {
    std::printf("  %s: %s at %s m", l.name.c_str(), radiopt::ToString(l.type),
                Vec(l.position_m).c_str());
    if (l.type == radiopt::LightType::kSpot)
      std::printf(", direction %s, exponent %.3f", Vec(l.direction).c_str(), l.exponent);
    if (l.type == radiopt::LightType::kPhotometric && l.photometry) {
      const radiopt::PhotometricTable& t = *l.photometry;
      std::printf(
          ", nadir %s, C0 %s, file %s (%s, %s; symmetry %s): integrated flux %.2f lm, "
          "power %.2f W, multiplier %.4g",
          Vec(l.direction).c_str(), Vec(l.photometry_c0).c_str(), l.photometry_file.c_str(),
          t.format.c_str(), t.luminaire.c_str(), radiopt::ToString(t.symmetry), t.flux_lm,
          t.input_power_w, radiopt::PhotometricMultiplier(l));
      if (!t.tilt.empty()) std::printf(", tilt factor %.4g at this aim", l.photometry_tilt_factor);
    }
    std::printf(", flux %.3f lm, on-axis %.3f cd", l.flux_lm, l.OnAxisIntensityCd());
    if (l.luminous_efficacy_lm_per_w) {
      std::printf(", efficacy %.1f lm/W (%.2f W)", *l.luminous_efficacy_lm_per_w,
                  l.flux_lm / *l.luminous_efficacy_lm_per_w);
    }
    std::printf("\n");
  }
  std::printf("\ncameras (%zu):\n", scene.cameras.size());
  for (const radiopt::Camera& c : scene.cameras) {
    std::printf("  %s: at %s m, forward %s, up %s, yfov %.3f rad", c.name.c_str(),
                Vec(c.position_m).c_str(), Vec(c.forward).c_str(), Vec(c.up).c_str(), c.yfov_rad);
    if (c.aspect_ratio > 0.0) std::printf(", aspect %.3f", c.aspect_ratio);
    std::printf("\n");
  }
  if (!scene.warnings.empty()) {
    std::printf("\nwarnings (%zu):\n", scene.warnings.size());
    for (const std::string& w : scene.warnings) std::printf("  %s\n", w.c_str());
  }
  std::printf("\ntotals: %zu surfaces, %d triangles, %.4f m2, emitted flux %.3f lm\n",
              scene.surfaces.size(), scene.TriangleCount(), scene.TotalAreaM2(),
              scene.EmittedFluxLm());
}

}  // namespace

// --help (tools/tool_help.h).
const radiopt_tools::ToolHelp kHelp{
    "radiopt_scene_info",
    "prints a glTF scene's surfaces, lights, cameras and totals as radiopt reads them.",
    "radiopt_scene_info [--scene=FILE.gltf|.glb]",
    {{"Input", {"scene"}}},
    {"radiopt_scene_info --scene=testdata/default/conference_room.gltf"}};

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  gflags::SetUsageMessage("radiopt_scene_info --scene=FILE.gltf|.glb");
  if (radiopt_tools::PrintHelpIfAsked(kHelp, __FILE__, argc, argv)) return 0;
  if (!radiopt_tools::CheckFlagSyntax("radiopt_scene_info", argc, argv)) return 2;
  gflags::ParseCommandLineFlags(&argc, &argv, /*remove_flags=*/true);
  if (argc > 1) {
    std::cerr << "radiopt_scene_info: unexpected argument '" << argv[1]
              << "'; pass the scene as --scene=FILE\n";
    return 2;
  }
  if (FLAGS_scene.empty()) {
    std::cerr << "radiopt_scene_info: --scene is empty; pass --scene=FILE.gltf or .glb\n";
    return 2;
  }
  const radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(FLAGS_scene);
  if (!scene.ok()) {
    std::cerr << "radiopt_scene_info: cannot read --scene=" << FLAGS_scene << " ("
              << radiopt::StatusCodeToString(scene.status().code()) << "):\n"
              << scene.status().message() << "\n";
    return 1;
  }
  PrintScene(FLAGS_scene, *scene);
  return 0;
}
