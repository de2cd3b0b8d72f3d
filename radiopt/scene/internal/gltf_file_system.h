// tinygltf file-system callbacks for radiopt's glTF reader and writer
// (scene/; not installed).
//
// tinygltf by default looks for external files beside the glTF *and* in the
// working directory, shell-expands URIs (wordexp: `~`, `$VAR`) and may write
// files. radiopt reads a glTF's external files only from beside it, so a
// scene means the same thing wherever a tool runs, never expands a URI, and
// never writes anything through tinygltf:
//
//   GltfFileSystem fs(std::filesystem::path(path).parent_path().string());
//   loader.SetFsCallbacks(fs.callbacks());
//
// Thread safety: one per load; the object must outlive the load.
#ifndef RADIOPT_SCENE_INTERNAL_GLTF_FILE_SYSTEM_H_
#define RADIOPT_SCENE_INTERNAL_GLTF_FILE_SYSTEM_H_

#include <tiny_gltf.h>

#include <string>

#include "radiopt/base/status.h"

namespace radiopt {

class GltfFileSystem {
 public:
  // `base_dir`: the glTF's folder ("" for the working directory).
  explicit GltfFileSystem(std::string base_dir) : base_dir_(std::move(base_dir)) {}
  GltfFileSystem(const GltfFileSystem&) = delete;
  GltfFileSystem& operator=(const GltfFileSystem&) = delete;

  const std::string& base_dir() const { return base_dir_; }
  // Callbacks bound to this object.
  tinygltf::FsCallbacks callbacks();
  // The path of a file a glTF names by relative `uri` (photometry files),
  // by the same rule as tinygltf's external files: beside the glTF only, never
  // expanded. InvalidArgument for an absolute path or one leaving the folder
  // ("../x"), NotFound when it is not a regular file.
  StatusOr<std::string> ResolveBesideGltf(const std::string& uri) const;

 private:
  std::string base_dir_;
};

}  // namespace radiopt

#endif  // RADIOPT_SCENE_INTERNAL_GLTF_FILE_SYSTEM_H_
