// Write-back of photometric luminaires (gltf_writer.h): a dimmed, re-aimed
// luminaire reads back from the written glTF with the same flux, nadir and
// C0 axis, its photometry file copied beside the output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "radiopt/output/gltf_writer.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

namespace fs = std::filesystem;

TEST(PhotometricWriter, DimmedReAimedLuminaireReadsBack) {
  const std::string input =
      std::string(RADIOPT_TESTDATA_DIR) + "/photometry/conference_room_deko.gltf";
  StatusOr<Scene> scene = ReadGltfScene(input);
  ASSERT_TRUE(scene.ok()) << scene.status();
  const fs::path dir =
      fs::temp_directory_path() / ("radiopt_photometric_writer_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Scene changed = *scene;
  for (size_t i = 0; i < changed.lights.size(); ++i) {
    Light& l = changed.lights[i];
    l.flux_lm = (0.25 + 0.2 * i) * l.rated_flux_lm;
    l.direction = Vec3(0.3 - 0.4 * i, -1.0, 0.2 + 0.1 * i).normalized();
  }
  const std::string output = (dir / "out.gltf").string();
  ASSERT_TRUE(WriteOptimizedGltf(input, changed, output).ok());
  EXPECT_TRUE(fs::exists(dir / "DekoLight_acrux_565315.ldt"));
  StatusOr<Scene> back = ReadGltfScene(output);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->lights.size(), changed.lights.size());
  for (size_t i = 0; i < changed.lights.size(); ++i) {
    const Light& want = changed.lights[i];
    const Light& got = back->lights[i];
    EXPECT_EQ(got.type, LightType::kPhotometric);
    EXPECT_NEAR(got.flux_lm, want.flux_lm, 1e-9 * want.flux_lm) << want.name;
    EXPECT_NEAR((got.direction - want.direction).norm(), 0.0, 1e-9) << want.name;
    Vec3 c0, c90;
    PhotometricFrame(want.direction, want.photometry_c0, &c0, &c90);
    EXPECT_NEAR((got.photometry_c0 - c0).norm(), 0.0, 1e-9) << want.name;
    // The rated flux is the file's: dimming is not baked into it.
    EXPECT_NEAR(got.rated_flux_lm, got.photometry->flux_lm, 1e-9 * got.rated_flux_lm);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radiopt
