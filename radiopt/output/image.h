// An 8-bit RGB image and its PNG encoding (output/): what the renderer
// (rasterizer.h + tone_map.h) and the false-colour view (false_colour.h)
// hand to the tools, which write render.png / falsecolor.png.
//
// Pixels are sRGB-encoded bytes, row-major from the top-left corner, three
// bytes (R, G, B) per pixel. PNG encoding uses stb_image_write (Debian's
// libstb, which ships the compiled implementation) into memory; WritePng
// then writes the file with WriteFileAtomically, so a reader never sees a
// half-written image.
//
//   Image image(640, 480);
//   image.Set(10, 20, {255, 0, 0});
//   Status s = WritePng(image, "out/render.png");
//
// Thread safety: an Image is a value; the functions are reentrant.
#ifndef RADIOPT_OUTPUT_IMAGE_H_
#define RADIOPT_OUTPUT_IMAGE_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "radiopt/base/status.h"

namespace radiopt {

using Rgb8 = std::array<uint8_t, 3>;

class Image {
 public:
  Image() = default;
  // A black image; width and height must be >= 0.
  Image(int width_px, int height_px, const Rgb8& fill = {0, 0, 0});

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  // Pixel (x, y), x to the right, y down; the caller keeps it inside
  // the image (asserted in debug builds).
  Rgb8 Get(int x, int y) const;
  void Set(int x, int y, const Rgb8& value);
  // Ignores pixels outside the image (handy for drawing).
  void SetClipped(int x, int y, const Rgb8& value);
  // width × height × 3 bytes.
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  int width_px_ = 0;
  int height_px_ = 0;
  std::vector<uint8_t> bytes_;
};

// PNG file contents. InvalidArgument for an empty image, Internal when the
// encoder fails.
StatusOr<std::string> EncodePng(const Image& image);

// Encodes and writes atomically; errors as EncodePng, Unavailable when the
// file cannot be written (message names the path).
Status WritePng(const Image& image, const std::string& path);

}  // namespace radiopt

#endif  // RADIOPT_OUTPUT_IMAGE_H_
