// radiopt_consumer: proves that an installed radiopt serves another project.
//
//   radiopt_consumer [scene.gltf]
//
// Builds a 2 m x 3 m floor with SceneBuilder and checks its area (6 m²) and
// surface count against the closed form; then, if the installed radiopt has
// the glTF reader, loads argv[1] and prints its surface count and total area
// in m²; and parses a tiny IES table from text against its closed-form flux.
// Exits 0 when everything worked, 1 on any error (printed to stderr).
#include <radiopt/radiopt.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

// The glTF reader may not be in this installation yet; the check is on the
// installed headers, which is what a real consumer sees.
#if __has_include(<radiopt/scene/gltf_reader.h>)
#include <radiopt/scene/gltf_reader.h>
#define RADIOPT_CONSUMER_HAS_GLTF_READER 1
#else
#define RADIOPT_CONSUMER_HAS_GLTF_READER 0
#endif

namespace {

// The builder scene: one 2 m x 3 m quad facing +Y and a 1000 lm bulb.
int CheckBuilderScene() {
  radiopt::SceneBuilder builder;
  const int grey = builder.AddMaterial("grey", radiopt::Rgb(0.5, 0.5, 0.5));
  const double width_m = 2.0, depth_m = 3.0;
  // u × v = (2,0,0) × (0,0,-3) points along +Y: the floor faces up.
  builder.AddQuad("Floor", grey, radiopt::Vec3(0, 0, 0), radiopt::Vec3(width_m, 0, 0),
                  radiopt::Vec3(0, 0, -depth_m));
  builder.AddPointLight("Bulb", radiopt::Vec3(1.0, 2.5, -1.5), /*flux_lm=*/1000.0);
  radiopt::StatusOr<radiopt::Scene> scene = std::move(builder).Build("consumer scene");
  if (!scene.ok()) {
    std::fprintf(stderr, "radiopt_consumer: %s\n", scene.status().ToString().c_str());
    return 1;
  }
  const double expected_area_m2 = width_m * depth_m;
  const double area_m2 = scene->TotalAreaM2();
  if (scene->surfaces.size() != 1 || scene->TriangleCount() != 2 ||
      std::abs(area_m2 - expected_area_m2) > 1e-12 * expected_area_m2) {
    std::fprintf(stderr,
                 "radiopt_consumer: builder scene has %zu surfaces, %d triangles, %.15g m²; "
                 "expected 1, 2, %.15g m² (tolerance 1e-12 relative)\n",
                 scene->surfaces.size(), scene->TriangleCount(), area_m2, expected_area_m2);
    return 1;
  }
  const radiopt::Vec3 normal = scene->surfaces[0].triangles[0].Normal();
  if (std::abs(normal.y() - 1.0) > 1e-12) {
    std::fprintf(stderr, "radiopt_consumer: floor normal (%g, %g, %g), expected (0, 1, 0)\n",
                 normal.x(), normal.y(), normal.z());
    return 1;
  }
  std::printf("builder scene: %zu surface, %.6g m2, %.6g lm emitted\n", scene->surfaces.size(),
              area_m2, scene->EmittedFluxLm());
  return 0;
}

// The photometry stage: a two-angle axial IES table (100 cd at the nadir,
// 0 at 90 degrees) read from text; its flux has a closed form,
// Φ = 2π · 100 · (1 − 2/π) lm for I linear in γ.
int CheckPhotometry() {
  const std::string ies =
      "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 2 1 1 2 0 0 0\n1 1 10\n0 90\n0\n100 0\n";
  radiopt::StatusOr<radiopt::PhotometricTable> table = radiopt::ParseIes(ies, "consumer.ies");
  if (!table.ok()) {
    std::fprintf(stderr, "radiopt_consumer: %s\n", table.status().ToString().c_str());
    return 1;
  }
  const double expected_lm = 2.0 * radiopt::kPi * 100.0 * (1.0 - 2.0 / radiopt::kPi);
  if (std::abs(table->flux_lm - expected_lm) > 1e-9 * expected_lm) {
    std::fprintf(stderr, "radiopt_consumer: IES table flux %.15g lm, expected %.15g lm\n",
                 table->flux_lm, expected_lm);
    return 1;
  }
  std::printf("photometry: %.6g lm\n", table->flux_lm);
  return 0;
}

int LoadGltf(const std::string& path) {
#if RADIOPT_CONSUMER_HAS_GLTF_READER
  radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(path);
  if (!scene.ok()) {
    std::fprintf(stderr, "radiopt_consumer: %s\n", scene.status().ToString().c_str());
    return 1;
  }
  std::printf("%s: %zu surfaces, %.6g m2\n", path.c_str(), scene->surfaces.size(),
              scene->TotalAreaM2());
#else
  std::printf("%s: not loaded (this radiopt installation has no glTF reader)\n", path.c_str());
#endif
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2) {
    std::fprintf(stderr, "usage: %s [scene.gltf]\n", argv[0]);
    return 1;
  }
  if (const int rc = CheckBuilderScene(); rc != 0) return rc;
  if (const int rc = CheckPhotometry(); rc != 0) return rc;
  if (argc == 2) return LoadGltf(argv[1]);
  return 0;
}
