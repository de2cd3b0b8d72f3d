// WriteSceneGlb (scene_glb.h): a procedural building reads back as itself.
#include "radiopt/output/scene_glb.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "radiopt/scene/gltf_reader.h"
#include "radiopt/scene/procedural_scene.h"

namespace radiopt {
namespace {

TEST(WriteSceneGlb, AProceduralBuildingReadsBackAsItself) {
  ProceduralBuildingOptions options;
  options.rooms_x = 2;
  options.rooms_z = 1;
  options.segments = 5;
  StatusOr<Scene> scene = MakeFurnishedBuilding(options);
  ASSERT_TRUE(scene.ok()) << scene.status();
  const std::string path = "/tmp/radiopt_scene_glb_test_" + std::to_string(getpid()) + ".glb";
  ASSERT_TRUE(WriteSceneGlb(*scene, path).ok());
  StatusOr<Scene> back = ReadGltfScene(path);
  std::remove(path.c_str());
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->surfaces.size(), scene->surfaces.size());
  EXPECT_EQ(back->TriangleCount(), scene->TriangleCount());
  EXPECT_NEAR(back->EmittedFluxLm(), scene->EmittedFluxLm(), 1e-6 * scene->EmittedFluxLm());
  for (size_t s = 0; s < scene->surfaces.size(); ++s) {
    const Surface &a = scene->surfaces[s], &b = back->surfaces[s];
    ASSERT_EQ(b.name, a.name);
    ASSERT_EQ(b.triangles.size(), a.triangles.size()) << a.name;
    const Material &ma = scene->materials[a.material], &mb = back->materials[b.material];
    EXPECT_EQ(mb.name, ma.name);
    EXPECT_LT((mb.reflectance - ma.reflectance).abs().maxCoeff(), 1e-12) << a.name;
    EXPECT_LT((mb.emission_luminance_cd_per_m2 - ma.emission_luminance_cd_per_m2).abs().maxCoeff(),
              1e-9 * (1.0 + ma.emission_luminance_cd_per_m2.maxCoeff()))
        << a.name;
    for (size_t t = 0; t < a.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        // float32 positions, front side kept.
        EXPECT_LT((b.triangles[t].vertex(k) - a.triangles[t].vertex(k)).norm(), 1e-5) << a.name;
      }
      EXPECT_GT(b.triangles[t].Normal().dot(a.triangles[t].Normal()), 0.999) << a.name;
    }
  }
}

TEST(WriteSceneGlb, RefusesAnotherExtension) {
  Scene scene;
  const Status s = WriteSceneGlb(scene, "/tmp/x.gltf");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(".glb"), std::string::npos);
}

}  // namespace
}  // namespace radiopt
