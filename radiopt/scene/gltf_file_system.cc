#include "radiopt/scene/internal/gltf_file_system.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace radiopt {
namespace {

bool FileExistsBesideGltf(const std::string& abs_filename, void* user_data) {
  const auto* fs = static_cast<const GltfFileSystem*>(user_data);
  const std::string prefix = fs->base_dir().empty() ? "" : fs->base_dir() + "/";
  if (!prefix.empty() && abs_filename.compare(0, prefix.size(), prefix) != 0) return false;
  std::error_code ec;
  return std::filesystem::is_regular_file(abs_filename, ec);
}

std::string ExpandNothing(const std::string& path, void*) { return path; }

bool ReadFileBytes(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void*) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (err) *err = "cannot open " + path;
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

bool WriteNothing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "radiopt never writes files through tinygltf";
  return false;
}

}  // namespace

StatusOr<std::string> GltfFileSystem::ResolveBesideGltf(const std::string& uri) const {
  const std::filesystem::path relative(uri);
  const std::string normal = relative.lexically_normal().generic_string();
  if (uri.empty() || relative.is_absolute() || normal == ".." || normal.rfind("../", 0) == 0)
    return InvalidArgumentError("'" + uri + "' must be a relative path inside the glTF's folder");
  const std::string path = base_dir_.empty() ? normal : base_dir_ + "/" + normal;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return NotFoundError("'" + uri + "' not found (looked for " + path + ")");
  return path;
}

tinygltf::FsCallbacks GltfFileSystem::callbacks() {
  return {&FileExistsBesideGltf, &ExpandNothing, &ReadFileBytes, &WriteNothing, this};
}

}  // namespace radiopt
