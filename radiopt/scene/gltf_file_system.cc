#include "radiopt/scene/internal/gltf_file_system.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace radiopt {
namespace {

// True when `path` resolves (following `..` and symbolic links) to a file
// inside the glTF's folder or below it: a URI like "../../etc/passwd" or
// "/etc/passwd" must not read files elsewhere.
bool InsideBaseDir(const std::string& path, const GltfFileSystem& fs) {
  namespace stdfs = std::filesystem;
  std::error_code ec;
  const stdfs::path base = stdfs::weakly_canonical(fs.base_dir().empty() ? "." : fs.base_dir(), ec);
  if (ec) return false;
  const stdfs::path target = stdfs::weakly_canonical(path, ec);
  if (ec) return false;
  const stdfs::path relative = target.lexically_relative(base);
  return !relative.empty() && *relative.begin() != ".." && relative.is_relative();
}

bool FileExistsBesideGltf(const std::string& abs_filename, void* user_data) {
  const auto* fs = static_cast<const GltfFileSystem*>(user_data);
  const std::string prefix = fs->base_dir().empty() ? "" : fs->base_dir() + "/";
  if (!prefix.empty() && abs_filename.compare(0, prefix.size(), prefix) != 0) return false;
  if (!InsideBaseDir(abs_filename, *fs)) return false;
  std::error_code ec;
  return std::filesystem::is_regular_file(abs_filename, ec);
}

std::string ExpandNothing(const std::string& path, void*) { return path; }

bool ReadFileBytes(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user_data) {
  if (!InsideBaseDir(path, *static_cast<const GltfFileSystem*>(user_data))) {
    if (err)
      *err = "'" + path + "' is outside the glTF's folder; radiopt reads only files beside it";
    return false;
  }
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
