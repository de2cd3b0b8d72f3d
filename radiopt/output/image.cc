#include "radiopt/output/image.h"

// Debian's libstb (linked through PkgConfig::STB) contains the compiled
// implementation, so STB_IMAGE_WRITE_IMPLEMENTATION is not defined here.
#include <stb_image_write.h>

#include <cassert>

#include "radiopt/base/file_util.h"

namespace radiopt {

Image::Image(int width_px, int height_px, const Rgb8& fill)
    : width_px_(width_px), height_px_(height_px) {
  assert(width_px >= 0 && height_px >= 0);
  bytes_.resize(static_cast<size_t>(width_px) * height_px * 3);
  for (size_t i = 0; i < bytes_.size(); i += 3) {
    bytes_[i] = fill[0];
    bytes_[i + 1] = fill[1];
    bytes_[i + 2] = fill[2];
  }
}

Rgb8 Image::Get(int x, int y) const {
  assert(x >= 0 && x < width_px_ && y >= 0 && y < height_px_);
  const size_t i = (static_cast<size_t>(y) * width_px_ + x) * 3;
  return {bytes_[i], bytes_[i + 1], bytes_[i + 2]};
}

void Image::Set(int x, int y, const Rgb8& value) {
  assert(x >= 0 && x < width_px_ && y >= 0 && y < height_px_);
  const size_t i = (static_cast<size_t>(y) * width_px_ + x) * 3;
  bytes_[i] = value[0];
  bytes_[i + 1] = value[1];
  bytes_[i + 2] = value[2];
}

void Image::SetClipped(int x, int y, const Rgb8& value) {
  if (x >= 0 && x < width_px_ && y >= 0 && y < height_px_) Set(x, y, value);
}

namespace {
void AppendToString(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), size);
}
}  // namespace

StatusOr<std::string> EncodePng(const Image& image) {
  if (image.width_px() <= 0 || image.height_px() <= 0)
    return InvalidArgumentError("EncodePng: the image is empty (" +
                                std::to_string(image.width_px()) + "x" +
                                std::to_string(image.height_px()) + ")");
  std::string png;
  const int ok = stbi_write_png_to_func(&AppendToString, &png, image.width_px(), image.height_px(),
                                        3, image.bytes().data(), image.width_px() * 3);
  if (!ok || png.empty()) return InternalError("EncodePng: stb_image_write failed");
  return png;
}

Status WritePng(const Image& image, const std::string& path) {
  StatusOr<std::string> png = EncodePng(image);
  if (!png.ok()) return Status(png.status().code(), path + ": " + png.status().message());
  return WriteFileAtomically(path, *png);
}

}  // namespace radiopt
