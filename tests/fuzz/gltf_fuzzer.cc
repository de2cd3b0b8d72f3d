// libFuzzer target for ReadGltfScene (radiopt/scene/gltf_reader.h), .gltf
// JSON and .glb alike: the reader picks the format from the first four bytes.
//
// ReadGltfScene reads a path, not bytes, so each input is written to one file
// in a private temporary directory (rewritten per run, removed at exit).
// External buffer URIs therefore resolve inside that directory and find
// nothing: the seeds embed their buffers (base64 data URIs or the GLB BIN
// chunk).
//
//   build/sanitize/tests/fuzz/fuzz_gltf -max_total_time=600 \
//       -dict=testdata/fuzz/gltf.dict build/sanitize/fuzz-corpus/gltf testdata/fuzz/gltf
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "radiopt/scene/gltf_reader.h"
#include "tests/fuzz/fuzz_checks.h"

namespace {

std::filesystem::path g_dir;
std::string g_input_path;

void RemoveTempDir() {
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "radiopt_fuzz_gltf_XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) radiopt_fuzz::Fail("cannot create " + pattern);
  g_dir = pattern;
  g_input_path = (g_dir / "input.gltf").string();
  std::atexit(&RemoveTempDir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(g_input_path.c_str(), "wb");
  if (f == nullptr) radiopt_fuzz::Fail("cannot write " + g_input_path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) radiopt_fuzz::Fail("short write");
  std::fclose(f);

  const radiopt::StatusOr<radiopt::Scene> scene = radiopt::ReadGltfScene(g_input_path);
  radiopt_fuzz::CheckCleanError(scene.status(), g_input_path);
  // Textures rejected is a second path through the material code.
  radiopt::GltfReadOptions strict;
  strict.reject_textures = true;
  radiopt_fuzz::CheckCleanError(radiopt::ReadGltfScene(g_input_path, strict).status(),
                                g_input_path);
  return 0;
}
