// FrameRenderer (output/): a frame of given per-leaf radiosity is the image
// RasterizeLeaves + the Tumblin–Rushmeier mapping give for that radiosity,
// within 1 in the 8-bit codes, on the default conference room; bad input is
// rejected naming the file; frame cost at 640 × 480 is printed.
#include "radiopt/output/frame_renderer.h"

#include <gtest/gtest.h>
#include <stb_image.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "radiopt/base/file_util.h"
#include "radiopt/output/view_outputs.h"
#include "radiopt/scene/gltf_reader.h"

namespace radiopt {
namespace {

const RadiositySolution& ConferenceRoom() {
  static const RadiositySolution* solution = [] {
    StatusOr<Scene> scene = ReadGltfScene(RADIOPT_TESTDATA_DIR "/default/conference_room.gltf");
    EXPECT_TRUE(scene.ok()) << scene.status();
    StatusOr<RadiositySolution> s = SolveRadiosity(*scene, RadiosityOptions(), nullptr);
    EXPECT_TRUE(s.ok()) << s.status();
    return new RadiositySolution(*std::move(s));
  }();
  return *solution;
}

// The reference path: rasterise the luminance of `radiosity`, map it with a
// tone mapper adapted to that radiosity.
Image Reference(const RadiositySolution& solution, const Eigen::MatrixX3d& radiosity,
                const RasterOptions& raster) {
  StatusOr<RasterImage> view =
      RasterizeLeaves(solution, radiosity / kPi, ViewCamera(solution.scene()), raster);
  EXPECT_TRUE(view.ok()) << view.status();
  const std::vector<int>& leaves = solution.transport().leaves();
  Eigen::VectorXd area(leaves.size());
  for (size_t s = 0; s < leaves.size(); ++s) area[s] = solution.forest()[leaves[s]].area_m2;
  StatusOr<ToneMapper> mapper = ToneMapper::ForLeafRadiosity(radiosity, area, ToneMapOptions());
  EXPECT_TRUE(mapper.ok()) << mapper.status();
  return mapper->Apply(*view);
}

// Largest per-channel byte difference, and how many channel values differ.
std::pair<int, int> Compare(const Image& a, const Image& b) {
  EXPECT_EQ(a.width_px(), b.width_px());
  EXPECT_EQ(a.height_px(), b.height_px());
  int worst = 0, differing = 0;
  for (size_t i = 0; i < a.bytes().size() && i < b.bytes().size(); ++i) {
    const int d = std::abs(int(a.bytes()[i]) - int(b.bytes()[i]));
    worst = std::max(worst, d);
    differing += d > 0;
  }
  return {worst, differing};
}

TEST(SrgbByteTable, AgreesWithSrgbByteEverywhereIncludingAtEachStep) {
  const SrgbByteTable table;
  int checked = 0;
  for (int i = -100; i <= 1200000; ++i) {
    const double linear = i * 1e-6;
    ASSERT_EQ(table(linear), SrgbByte(linear)) << "linear " << linear;
    ++checked;
  }
  // Either side of every code step, to the nearest double.
  for (int k = 1; k <= 255; ++k) {
    double lo = 0.0, hi = 1.0;
    while (true) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (SrgbByte(mid) >= k ? hi : lo) = mid;
    }
    EXPECT_EQ(table(hi), SrgbByte(hi)) << "code " << k;
    EXPECT_EQ(table(lo), SrgbByte(lo)) << "code " << k;
    EXPECT_EQ(SrgbByte(hi), k) << "code " << k;
  }
  EXPECT_EQ(table(std::nan("")), SrgbByte(std::nan("")));
  EXPECT_EQ(table(1e9), 255);
  EXPECT_GT(checked, 1000000);
}

TEST(FrameRenderer, SolutionsOwnRadiosityMatchesTheRenderPng) {
  const RadiositySolution& solution = ConferenceRoom();
  for (bool smooth : {true, false}) {
    RasterOptions raster;
    raster.smooth_shading = smooth;
    StatusOr<FrameRenderer> frames =
        FrameRenderer::Create(solution, ViewCamera(solution.scene()), raster, ToneMapOptions());
    ASSERT_TRUE(frames.ok()) << frames.status();
    StatusOr<Image> frame = frames->Render(solution.leaf_radiosity());
    ASSERT_TRUE(frame.ok()) << frame.status();
    // What WriteViewOutputs writes as render.png.
    StatusOr<RasterImage> view = RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution),
                                                 ViewCamera(solution.scene()), raster);
    ASSERT_TRUE(view.ok());
    StatusOr<ToneMapper> mapper = ToneMapper::ForSolution(solution, ToneMapOptions());
    ASSERT_TRUE(mapper.ok());
    const auto [worst, differing] = Compare(*frame, mapper->Apply(*view));
    EXPECT_LE(worst, 1) << (smooth ? "smooth" : "flat") << ": " << differing
                        << " channel values differ";
    std::cout << (smooth ? "smooth" : "flat") << ": " << differing << " of "
              << frame->bytes().size() << " channel values differ by " << worst << "\n";
  }
}

TEST(FrameRenderer, OtherRadiosityOnTheSameHierarchyMatchesRasterizingIt) {
  const RadiositySolution& solution = ConferenceRoom();
  // A lighting no solve produced: every leaf scaled differently and the
  // channels unequal, and the whole room 20× dimmer (a new adaptation).
  Eigen::MatrixX3d radiosity = solution.leaf_radiosity() / 20.0;
  for (Eigen::Index s = 0; s < radiosity.rows(); ++s)
    radiosity.row(s).array() *= Eigen::Array3d(1.0 + 0.5 * std::sin(0.1 * s), 1.0, 0.7).transpose();
  const RasterOptions raster;
  StatusOr<FrameRenderer> frames =
      FrameRenderer::Create(solution, ViewCamera(solution.scene()), raster, ToneMapOptions());
  ASSERT_TRUE(frames.ok()) << frames.status();
  StatusOr<Image> frame = frames->Render(radiosity);
  ASSERT_TRUE(frame.ok()) << frame.status();
  const Image reference = Reference(solution, radiosity, raster);
  const auto [worst, differing] = Compare(*frame, reference);
  EXPECT_LE(worst, 1) << differing << " channel values differ";
  // And it is not the original picture: the test can tell lightings apart.
  StatusOr<Image> original = frames->Render(solution.leaf_radiosity());
  ASSERT_TRUE(original.ok());
  EXPECT_GT(Compare(*frame, *original).first, 10);
}

TEST(FrameRenderer, WritesADecodablePngAndNamesTheFileOnFailure) {
  const RadiositySolution& solution = ConferenceRoom();
  RasterOptions raster;
  raster.width_px = 64;
  raster.height_px = 48;
  StatusOr<FrameRenderer> frames =
      FrameRenderer::Create(solution, ViewCamera(solution.scene()), raster, ToneMapOptions());
  ASSERT_TRUE(frames.ok()) << frames.status();
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("radiopt_frame_renderer_" + std::to_string(::getpid())))
                              .string();
  ASSERT_TRUE(MakeDirectories(dir).ok());
  const std::string path = dir + "/frame_0000.png";
  ASSERT_TRUE(frames->WritePng(solution.leaf_radiosity(), path).ok());
  StatusOr<std::string> bytes = ReadFileToString(path);
  ASSERT_TRUE(bytes.ok());
  int w = 0, h = 0, n = 0;
  unsigned char* pixels =
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes->data()),
                            static_cast<int>(bytes->size()), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr) << "not a PNG: " << path;
  stbi_image_free(pixels);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);

  const std::string bad = dir + "/no_such_folder/frame_0001.png";
  const Status failed = frames->WritePng(solution.leaf_radiosity(), bad);
  EXPECT_FALSE(failed.ok());
  EXPECT_NE(failed.message().find(bad), std::string::npos) << failed;
  std::filesystem::remove_all(dir);
}

TEST(FrameRenderer, RejectsAWrongLeafCount) {
  const RadiositySolution& solution = ConferenceRoom();
  StatusOr<FrameRenderer> frames = FrameRenderer::Create(solution, ViewCamera(solution.scene()),
                                                         RasterOptions(), ToneMapOptions());
  ASSERT_TRUE(frames.ok());
  const StatusOr<Image> image = frames->Render(Eigen::MatrixX3d::Ones(3, 3));
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(image.status().message().find("3 leaf radiosities"), std::string::npos)
      << image.status();
  ToneMapOptions bad;
  bad.display_adaptation_cd_per_m2 = -1.0;
  EXPECT_FALSE(
      FrameRenderer::Create(solution, ViewCamera(solution.scene()), RasterOptions(), bad).ok());
}

// Not a pass/fail test of speed (the machine is shared): prints what a
// frame costs, split into shading + tone mapping and PNG encoding, next to
// the full rasterisation it replaces.
TEST(FrameRenderer, CostPerFrameAt640x480) {
  const RadiositySolution& solution = ConferenceRoom();
  using Clock = std::chrono::steady_clock;
  auto s = [](Clock::time_point a, Clock::time_point b) {
    return 1e3 * std::chrono::duration<double>(b - a).count();
  };
  const auto t0 = Clock::now();
  StatusOr<FrameRenderer> frames = FrameRenderer::Create(solution, ViewCamera(solution.scene()),
                                                         RasterOptions(), ToneMapOptions());
  ASSERT_TRUE(frames.ok());
  const auto t1 = Clock::now();
  constexpr int kFrames = 5;
  double render_ms = 0.0, encode_ms = 0.0;
  for (int i = 0; i < kFrames; ++i) {
    const auto a = Clock::now();
    StatusOr<Image> image = frames->Render(solution.leaf_radiosity() * (1.0 + 0.1 * i));
    const auto b = Clock::now();
    ASSERT_TRUE(image.ok());
    StatusOr<std::string> png = EncodePng(*image);
    const auto c = Clock::now();
    ASSERT_TRUE(png.ok());
    render_ms += s(a, b);
    encode_ms += s(b, c);
  }
  const auto t2 = Clock::now();
  StatusOr<RasterImage> view = RasterizeLeaves(solution, LeafLuminanceCdPerM2(solution),
                                               ViewCamera(solution.scene()), RasterOptions());
  const auto t3 = Clock::now();
  ASSERT_TRUE(view.ok());
  std::cout << "frames at 640x480, " << solution.transport().leaf_count() << " leaves: set-up "
            << s(t0, t1) << " ms; per frame: shading + tone map " << render_ms / kFrames
            << " ms, PNG encoding " << encode_ms / kFrames << " ms; (one full RasterizeLeaves "
            << s(t2, t3) << " ms)\n";
}

}  // namespace
}  // namespace radiopt
