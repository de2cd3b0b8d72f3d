#include "radiopt/photometry/photometry_reader.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "radiopt/base/file_util.h"

namespace radiopt {

StatusOr<PhotometricTable> ReadPhotometryFile(const std::string& path,
                                              PhotometryReadOptions options) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".ies" && extension != ".ldt") {
    return InvalidArgumentError(path +
                                ": a photometric file must end in .ies (IES LM-63) or "
                                ".ldt (EULUMDAT), not '" +
                                extension + "'");
  }
  RADIOPT_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  if (extension == ".ldt") return ParseEulumdat(text, path, options);
  if (!options.read_tilt_file) {
    // A tilt file is read from beside the .ies only (as the glTF reader
    // resolves its external files), whatever the working directory.
    const std::filesystem::path folder = std::filesystem::path(path).parent_path();
    options.read_tilt_file = [folder](const std::string& name) -> StatusOr<std::string> {
      const std::filesystem::path relative(name);
      if (relative.is_absolute() || relative.lexically_normal().string().rfind("..", 0) == 0)
        return InvalidArgumentError(
            "a tilt file must be a relative path inside the .ies file's "
            "folder");
      return ReadFileToString((folder / relative).string());
    };
  }
  return ParseIes(text, path, options);
}

}  // namespace radiopt
