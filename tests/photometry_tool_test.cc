// The tools on the photometric example (testdata/photometry/): scene_info
// names each luminaire's file, integrated flux and power; optimize frees
// dimming and aim and writes a glTF that reads back, with the photometry
// file beside it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "radiopt/scene/gltf_reader.h"
#include "tests/tool_runner.h"

namespace {

namespace fs = std::filesystem;

const std::string kTestdata = RADIOPT_TESTDATA_DIR;
const std::string kScene = kTestdata + "/photometry/conference_room_deko.gltf";

TEST(PhotometryTools, SceneInfoPrintsFileFluxAndPower) {
  const radiopt_testing::ToolRun run = radiopt_testing::RunTool(
      radiopt_testing::ToolPath("radiopt_scene_info"), {"--scene=" + kScene});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* light : {"Downlight1", "Downlight2", "Downlight3"})
    EXPECT_NE(run.out.find(std::string(light) + ": photometric"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("file DekoLight_acrux_565315.ldt (EULUMDAT"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("integrated flux 453.94 lm, power 6.90 W"), std::string::npos) << run.out;
}

TEST(PhotometryTools, OptimizeDimsAndAimsAndWritesAReadableScene) {
  const std::string out =
      (fs::temp_directory_path() / ("radiopt_photometry_tool_test_" + std::to_string(::getpid())))
          .string();
  fs::remove_all(out);
  const radiopt_testing::ToolRun run = radiopt_testing::RunTool(
      radiopt_testing::ToolPath("radiopt_optimize"),
      {"--scene=" + kScene, "--goals=" + kTestdata + "/photometry/deko_goals.json", "--out=" + out,
       "--max_iterations=3", "--quiet", "--noimages"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(out + "/DekoLight_acrux_565315.ldt"));
  radiopt::StatusOr<radiopt::Scene> back = radiopt::ReadGltfScene(out + "/optimized.gltf");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->lights.size(), 3u);
  for (const radiopt::Light& l : back->lights)
    EXPECT_EQ(l.type, radiopt::LightType::kPhotometric) << l.name;
  fs::remove_all(out);
}

}  // namespace
