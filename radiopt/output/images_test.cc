// Rendered images, false colour and the baked glTF (output/).
#include <gtest/gtest.h>
#include <stb_image.h>
#include <tiny_gltf.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "radiopt/base/file_util.h"
#include "radiopt/output/baked_gltf.h"
#include "radiopt/output/false_colour.h"
#include "radiopt/output/image.h"
#include "radiopt/output/rasterizer.h"
#include "radiopt/output/tone_map.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

// IEC 61966-2-1, written out here rather than calling SrgbByte.
int ExpectedSrgbByte(double linear) {
  const double s = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
  return static_cast<int>(std::lround(255.0 * s));
}

RadiositySolution Solve(const Scene& scene, const RadiosityOptions& options = {}) {
  StatusOr<RadiositySolution> solution = SolveRadiosity(scene, options, nullptr);
  EXPECT_TRUE(solution.ok()) << solution.status();
  return *std::move(solution);
}

Scene EmittingSquare(double luminance_cd_per_m2) {
  SceneBuilder b;
  const int m = b.AddMaterial("lamp", Rgb::Zero(), Rgb::Constant(luminance_cd_per_m2));
  // Faces +z (u × v = x × y).
  b.AddQuad("Square", m, Vec3(-0.5, -0.5, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  return *std::move(b).Build();
}

Camera LookingAt(const Vec3& eye, const Vec3& forward, const Vec3& up, double yfov) {
  Camera c;
  c.name = "test";
  c.position_m = eye;
  c.forward = forward.normalized();
  c.up = up.normalized();
  c.yfov_rad = yfov;
  return c;
}

TEST(Rasterizer, EmittingSquareHeadOnFillsExpectedPixelsWithExposedValue) {
  const double luminance = 50.0, distance = 2.1;
  const RadiositySolution solution = Solve(EmittingSquare(luminance));
  RasterOptions raster;
  raster.width_px = raster.height_px = 100;
  const Camera camera = LookingAt(Vec3(0, 0, distance), Vec3(0, 0, -1), Vec3(0, 1, 0), kPi / 2);
  StatusOr<RasterImage> view =
      RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution), camera, raster);
  ASSERT_TRUE(view.ok()) << view.status();
  ToneMapOptions tone;
  tone.mode = ToneMapMode::kExposure;
  tone.exposure_per_cd_per_m2 = 0.01;
  StatusOr<ToneMapper> mapper = ToneMapper::ForSolution(solution, tone);
  ASSERT_TRUE(mapper.ok()) << mapper.status();
  const Image image = mapper->Apply(*view);
  // tan(yfov/2) = 1: the square's edges at ±0.5 / distance of the half width.
  const double half_px = 50.0 * 0.5 / distance;
  const int expected_byte = ExpectedSrgbByte(0.01 * luminance);
  int inside = 0, mismatches = 0;
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 100; ++x) {
      const bool in = std::abs(x + 0.5 - 50.0) < half_px && std::abs(y + 0.5 - 50.0) < half_px;
      inside += in;
      const Rgb8 p = image.Get(x, y);
      const int want = in ? expected_byte : 0;
      for (int c = 0; c < 3; ++c) mismatches += std::abs(p[c] - want) > 0;
      if (in) {
        EXPECT_NEAR(view->value[view->index(x, y)][0], luminance, 1e-4 * luminance);
      }
    }
  }
  EXPECT_EQ(inside, 24 * 24) << "half width " << half_px << " px";
  EXPECT_EQ(view->CoveredPixelCount(), inside);
  EXPECT_EQ(mismatches, 0) << "expected byte " << expected_byte << " inside, 0 outside";

  // From behind, the one-sided square is culled.
  StatusOr<RasterImage> back = RasterizeLeaves(
      solution, LeafLuminanceCdPerM2(solution),
      LookingAt(Vec3(0, 0, -distance), Vec3(0, 0, 1), Vec3(0, 1, 0), kPi / 2), raster);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->CoveredPixelCount(), 0);
}

TEST(Rasterizer, NearPlaneClipsASquareThroughTheEye) {
  // The eye sits 1 cm above a large floor looking along it: the floor passes
  // under the eye and must be clipped, covering exactly the lower half.
  SceneBuilder b;
  const int m = b.AddMaterial("lamp", Rgb::Zero(), Rgb::Constant(10.0));
  b.AddQuad("Floor", m, Vec3(-50, 0, 50), Vec3(100, 0, 0), Vec3(0, 0, -100));
  const RadiositySolution solution = Solve(*std::move(b).Build());
  RasterOptions raster;
  raster.width_px = 64;
  raster.height_px = 48;
  StatusOr<RasterImage> view =
      RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution),
                      LookingAt(Vec3(0, 0.01, 0), Vec3(0, 0, -1), Vec3(0, 1, 0), 1.0), raster);
  ASSERT_TRUE(view.ok()) << view.status();
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      ASSERT_EQ(view->covered(x, y), y >= 24) << "pixel " << x << "," << y;
}

TEST(ToneMap, MonotoneFromTenThousandthToHundredThousandCdPerM2) {
  for (double w : {-4.0, -2.0, -1.16, 0.0, 1.5}) {
    for (ToneMapMode mode : {ToneMapMode::kTumblinRushmeier, ToneMapMode::kExposure}) {
      ToneMapOptions options;
      options.mode = mode;
      StatusOr<ToneMapper> mapper = ToneMapper::ForWorldAdaptation(w, options);
      ASSERT_TRUE(mapper.ok()) << mapper.status();
      double previous_value = -1.0;
      int previous_byte = -1;
      for (double log_l = -4.0; log_l <= 5.0 + 1e-9; log_l += 0.01) {
        const double l = std::pow(10.0, log_l);
        const double value = mapper->DisplayValue(l);
        ASSERT_GT(value, previous_value) << "w " << w << " mode " << ToString(mode) << " L " << l;
        const int byte = mapper->MapToSrgb8(Rgb::Constant(l))[1];
        ASSERT_GE(byte, previous_byte) << "w " << w << " mode " << ToString(mode) << " L " << l;
        previous_value = value;
        previous_byte = byte;
      }
      EXPECT_EQ(mapper->MapToSrgb8(Rgb::Constant(1e5))[1], 255) << "w " << w;
    }
  }
}

TEST(ToneMap, BrighterRoomAtSameAdaptationShowsBrighterAndMatchedRoomMatchesDisplay) {
  // A room whose log-mean luminance equals the display adaptation luminance:
  // alpha_w = alpha_d and beta_w = beta_d, so L_d = L_w (display value L / L_dmax).
  ToneMapOptions options;
  const double la_lambert = options.display_adaptation_cd_per_m2 * kPi * 1e-4;
  StatusOr<ToneMapper> mapper = ToneMapper::ForWorldAdaptation(std::log10(la_lambert), options);
  ASSERT_TRUE(mapper.ok()) << mapper.status();
  EXPECT_NEAR(mapper->exponent(), 1.0, 1e-12);
  EXPECT_NEAR(mapper->DisplayValue(20.0), 20.0 / options.max_display_luminance_cd_per_m2, 1e-9);
}

Scene FurnaceBox() {
  SceneBuilder b;
  const int m = b.AddMaterial("furnace", Rgb::Constant(0.5), Rgb::Constant(0.5 / kPi));
  b.AddBox("box", m, Vec3(0, 0, 0), Vec3(1, 1, 1), /*inward=*/true);
  return *std::move(b).Build();
}

TEST(Rasterizer, FurnaceRendersUniformFromInside) {
  RadiosityOptions options;
  options.tolerance_relative = 1e-9;
  const RadiositySolution solution = Solve(FurnaceBox(), options);
  const Scene& scene = solution.scene();
  for (ToneMapMode mode : {ToneMapMode::kTumblinRushmeier, ToneMapMode::kExposure}) {
    ToneMapOptions tone;
    tone.mode = mode;
    tone.exposure_per_cd_per_m2 = 1.5;  // B = 1 lm/m²: L = 1/π cd/m², display 0.48.
    tone.background = {255, 0, 255};
    StatusOr<ToneMapper> mapper = ToneMapper::ForSolution(solution, tone);
    ASSERT_TRUE(mapper.ok()) << mapper.status();
    RasterOptions raster;
    raster.width_px = 160;
    raster.height_px = 120;
    for (const Camera& camera :
         {AutomaticCamera(scene),
          LookingAt(Vec3(0.5, 0.5, 0.5), Vec3(1, 1, 1), Vec3(-1, 2, -1), 1.6)}) {
      StatusOr<RasterImage> view =
          RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution), camera, raster);
      ASSERT_TRUE(view.ok()) << view.status();
      const Image image = mapper->Apply(*view);
      int lo = 255, hi = 0;
      for (int y = 0; y < image.height_px(); ++y)
        for (int x = 0; x < image.width_px(); ++x) {
          lo = std::min<int>(lo, image.Get(x, y)[1]);
          hi = std::max<int>(hi, image.Get(x, y)[1]);
        }
      EXPECT_EQ(view->CoveredPixelCount(), raster.width_px * raster.height_px);
      EXPECT_LE(hi - lo, 1) << ToString(mode) << ": green bytes " << lo << ".." << hi;
      EXPECT_GT(lo, 10) << ToString(mode) << ": the furnace should not render black";
      if (mode == ToneMapMode::kExposure)
        EXPECT_NEAR(lo, ExpectedSrgbByte(1.5 / kPi), 1) << "exposure of B = 1 lm/m²";
    }
  }
}

Scene SpotLitRoom() {
  SceneBuilder b;
  const int wall = b.AddMaterial("wall", Rgb(0.7, 0.6, 0.5));
  b.AddBox("room", wall, Vec3(0, 0, 0), Vec3(4, 3, 5), /*inward=*/true);
  b.AddSpotLight("Spot", Vec3(1.2, 2.9, 1.5), Vec3(0, -1, 0), /*exponent=*/40, /*flux_lm=*/3000);
  return *std::move(b).Build();
}

TEST(Rasterizer, RefinedRoomHasNoCracksFromInside) {
  const RadiositySolution solution = Solve(SpotLitRoom());
  const ElementForest& forest = solution.forest();
  int min_level = 1 << 20, max_level = 0;
  for (int leaf : solution.transport().leaves()) {
    min_level = std::min(min_level, forest[leaf].level);
    max_level = std::max(max_level, forest[leaf].level);
  }
  ASSERT_GE(max_level - min_level, 2) << "the spot should refine the floor unevenly";
  RasterOptions raster;
  raster.width_px = 320;
  raster.height_px = 240;
  const std::vector<Camera> cameras = {
      AutomaticCamera(solution.scene()),
      LookingAt(Vec3(2, 1.5, 2.5), Vec3(0, -1, 0), Vec3(0, 0, -1), 2.2),  // Floor under the spot.
      LookingAt(Vec3(3.5, 0.3, 4.5), Vec3(-2.3, 0.4, -3), Vec3(0, 1, 0), 1.2)};
  for (size_t c = 0; c < cameras.size(); ++c) {
    Camera camera = cameras[c];
    camera.up = (camera.up - camera.up.dot(camera.forward) * camera.forward).normalized();
    StatusOr<RasterImage> view =
        RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution), camera, raster);
    ASSERT_TRUE(view.ok()) << view.status();
    EXPECT_EQ(view->CoveredPixelCount(), raster.width_px * raster.height_px)
        << "camera " << c << ": " << raster.width_px * raster.height_px - view->CoveredPixelCount()
        << " background pixels";
  }
}

TEST(Rasterizer, SmoothCornerValuesAreContinuousAtTJunctions) {
  // Every corner of a leaf that lies inside an edge of a larger neighbour
  // takes the value the neighbour's edge interpolates there.
  const RadiositySolution solution = Solve(SpotLitRoom());
  const Eigen::MatrixX3d values = LeafLuminanceCdPerM2(solution);
  const auto corners = SmoothLeafCornerValues(solution, values);
  const ElementForest& forest = solution.forest();
  const std::vector<int>& leaves = solution.transport().leaves();
  const auto neighbours = forest.LeafNeighbours();
  int checked = 0;
  double worst = 0.0;
  for (size_t s = 0; s < leaves.size(); ++s) {
    const Element& ei = forest[leaves[s]];
    for (int j : neighbours[leaves[s]]) {
      const Element& ej = forest[j];
      const int sj = solution.transport().leaf_slot(j);
      for (int edge = 0; edge < 3; ++edge) {
        const Vec3 a = ej.triangle.vertex(edge), b = ej.triangle.vertex((edge + 1) % 3);
        for (int k = 0; k < 3; ++k) {
          const Vec3 c = ei.triangle.vertex(k);
          const double t = (c - a).dot(b - a) / (b - a).squaredNorm();
          if (t <= 1e-6 || t >= 1 - 1e-6 || (a + t * (b - a) - c).norm() > 1e-9) continue;
          const Eigen::Array3d want = (1 - t) * corners[sj][edge] + t * corners[sj][(edge + 1) % 3];
          worst = std::max(worst, (corners[s][k] - want).abs().maxCoeff() /
                                      std::max(1e-12, want.abs().maxCoeff()));
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 10) << "the refined room should have T-junctions";
  EXPECT_LT(worst, 1e-9) << "relative jump at a T-junction over " << checked << " checks";
}

TEST(FalseColour, LegendTicksMatchTheDataRange) {
  const RadiositySolution solution = Solve(SpotLitRoom());
  RasterOptions raster;
  raster.width_px = 200;
  raster.height_px = 150;
  const Camera camera = AutomaticCamera(solution.scene());
  StatusOr<RasterImage> view =
      RasterizeLeaves(solution, solution.leaf_irradiance(), camera, raster);
  ASSERT_TRUE(view.ok()) << view.status();
  double lo = 1e300, hi = 0.0;
  for (size_t i = 0; i < view->value.size(); ++i) {
    if (view->leaf_slot[i] < 0) continue;
    const Eigen::Array3d v = view->value[i].cast<double>();
    const double y = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  ASSERT_GT(hi, lo);
  for (FalseColourScale scale : {FalseColourScale::kLinear, FalseColourScale::kLog}) {
    FalseColourOptions options;
    options.scale = scale;
    options.tick_count = 5;
    StatusOr<FalseColourImage> fc = RenderFalseColour(solution, camera, raster, options);
    ASSERT_TRUE(fc.ok()) << fc.status();
    const std::vector<double>& ticks = fc->legend.ticks_lux;
    ASSERT_EQ(ticks.size(), 5u);
    const double want_lo = scale == FalseColourScale::kLog ? std::max(lo, hi * 1e-4) : lo;
    EXPECT_NEAR(ticks.front(), want_lo, 1e-9 * hi) << ToString(scale);
    EXPECT_NEAR(ticks.back(), hi, 1e-9 * hi) << ToString(scale);
    for (int k = 0; k < 5; ++k) {
      const double f = k / 4.0;
      const double want = scale == FalseColourScale::kLog ? want_lo * std::pow(hi / want_lo, f)
                                                          : want_lo + f * (hi - want_lo);
      EXPECT_NEAR(ticks[k], want, 1e-9 * hi) << ToString(scale) << " tick " << k;
      EXPECT_EQ(fc->legend.labels[k], FormatLux(ticks[k]));
    }
    // The legend panel carries text pixels (white) right of the colour bar.
    int text_pixels = 0;
    for (int y = 0; y < fc->image.height_px(); ++y)
      for (int x = fc->view_width_px + 36; x < fc->image.width_px(); ++x)
        text_pixels += fc->image.Get(x, y) == Rgb8{255, 255, 255};
    EXPECT_GT(text_pixels, 5 * 40) << "labels should be drawn";
  }
  EXPECT_EQ(FormatLux(4.5612), "4.56 lx");
  EXPECT_EQ(FormatLux(789.2), "789 lx");
  EXPECT_EQ(FormatLux(0.012345), "0.0123 lx");
  EXPECT_EQ(FormatLux(12345.6), "12346 lx");
  EXPECT_EQ(FalseColourRamp(0.0), (Rgb8{0, 0, 255}));
  EXPECT_EQ(FalseColourRamp(1.0), (Rgb8{255, 0, 0}));
}

TEST(BakedGltf, ReloadsWithColourPerVertexAndLights) {
  const RadiositySolution solution = Solve(SpotLitRoom());
  const std::string path = ::testing::TempDir() + "/radiopt_images_baked.glb";
  ASSERT_TRUE(WriteBakedGlb(solution, path, BakedGltfOptions()).ok());
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  ASSERT_EQ(model.meshes.size(), solution.scene().surfaces.size());
  size_t vertices = 0;
  for (const tinygltf::Mesh& mesh : model.meshes) {
    for (const tinygltf::Primitive& p : mesh.primitives) {
      ASSERT_TRUE(p.attributes.count("POSITION")) << mesh.name;
      ASSERT_TRUE(p.attributes.count("COLOR_0")) << mesh.name;
      const tinygltf::Accessor& pos = model.accessors[p.attributes.at("POSITION")];
      const tinygltf::Accessor& col = model.accessors[p.attributes.at("COLOR_0")];
      EXPECT_EQ(col.count, pos.count) << mesh.name;
      EXPECT_EQ(col.type, TINYGLTF_TYPE_VEC3) << mesh.name;
      ASSERT_EQ(col.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT) << mesh.name;
      const tinygltf::BufferView& view = model.bufferViews[col.bufferView];
      const float* c = reinterpret_cast<const float*>(model.buffers[view.buffer].data.data() +
                                                      view.byteOffset + col.byteOffset);
      for (size_t i = 0; i < 3 * col.count; ++i) {
        ASSERT_GE(c[i], 0.0f) << mesh.name;
        ASSERT_LE(c[i], 1.0f) << mesh.name;
      }
      vertices += pos.count;
    }
  }
  EXPECT_EQ(vertices, 3 * solution.transport().leaves().size());
  ASSERT_EQ(model.lights.size(), 1u);
  EXPECT_EQ(model.lights[0].type, "spot");
  EXPECT_NEAR(model.lights[0].intensity, solution.scene().lights[0].OnAxisIntensityCd(), 1e-9);
  EXPECT_FALSE(WriteBakedGlb(solution, ::testing::TempDir() + "/x.gltf", BakedGltfOptions()).ok());
}

TEST(Image, PngDecodesToTheSamePixels) {
  Image image(37, 21);
  for (int y = 0; y < 21; ++y)
    for (int x = 0; x < 37; ++x)
      image.Set(
          x, y,
          {static_cast<uint8_t>(7 * x), static_cast<uint8_t>(11 * y), static_cast<uint8_t>(x ^ y)});
  StatusOr<std::string> png = EncodePng(image);
  ASSERT_TRUE(png.ok()) << png.status();
  ASSERT_EQ(png->compare(0, 8, "\x89PNG\r\n\x1a\n"), 0);
  int w = 0, h = 0, channels = 0;
  unsigned char* decoded =
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png->data()),
                            static_cast<int>(png->size()), &w, &h, &channels, 3);
  ASSERT_NE(decoded, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, 37);
  EXPECT_EQ(h, 21);
  EXPECT_EQ(std::memcmp(decoded, image.bytes().data(), image.bytes().size()), 0);
  stbi_image_free(decoded);

  const std::string path = ::testing::TempDir() + "/radiopt_images_test.png";
  ASSERT_TRUE(WritePng(image, path).ok());
  StatusOr<std::string> back = ReadFileToString(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, *png);
  EXPECT_FALSE(EncodePng(Image()).ok());
}

// The default conference room at 640 × 480 from its own camera; prints the
// timings, and writes render.png / falsecolor.png to $RADIOPT_RENDER_DEMO_DIR
// when that is set (for looking at them).
TEST(Images, ConferenceRoomRendersFromItsCamera) {
  StatusOr<Scene> scene = ReadGltfScene(RADIOPT_TESTDATA_DIR "/default/conference_room.gltf");
  ASSERT_TRUE(scene.ok()) << scene.status();
  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  const RadiositySolution solution = Solve(*scene);
  auto t1 = Clock::now();
  const Camera camera = scene->cameras.empty() ? AutomaticCamera(*scene) : scene->cameras[0];
  RasterOptions raster;  // 640 × 480.
  StatusOr<RasterImage> view =
      RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution), camera, raster);
  ASSERT_TRUE(view.ok()) << view.status();
  StatusOr<ToneMapper> mapper = ToneMapper::ForSolution(solution, ToneMapOptions());
  ASSERT_TRUE(mapper.ok()) << mapper.status();
  const Image render = mapper->Apply(*view);
  auto t2 = Clock::now();
  StatusOr<FalseColourImage> fc = RenderFalseColour(solution, camera, raster, FalseColourOptions());
  ASSERT_TRUE(fc.ok()) << fc.status();
  auto t3 = Clock::now();
  StatusOr<std::string> glb = BakedGlb(solution, BakedGltfOptions());
  ASSERT_TRUE(glb.ok()) << glb.status();
  auto t4 = Clock::now();
  auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::cout << "conference room: " << solution.transport().leaves().size() << " leaves; solve "
            << s(t0, t1) << " s, render+tone map " << s(t1, t2) << " s, false colour " << s(t2, t3)
            << " s, baked glb " << s(t3, t4) << " s (" << glb->size() << " bytes); camera '"
            << camera.name << "', covered " << view->CoveredPixelCount() << " of " << 640 * 480
            << " px\n";
  EXPECT_GT(view->CoveredPixelCount(), 640 * 480 / 2);
  if (const char* dir = std::getenv("RADIOPT_RENDER_DEMO_DIR")) {
    ASSERT_TRUE(WritePng(render, std::string(dir) + "/radiopt_render.png").ok());
    ASSERT_TRUE(WritePng(fc->image, std::string(dir) + "/radiopt_falsecolor.png").ok());
    ASSERT_TRUE(WriteFileAtomically(std::string(dir) + "/radiopt_baked.glb", *glb).ok());
  }
}

}  // namespace
}  // namespace radiopt
