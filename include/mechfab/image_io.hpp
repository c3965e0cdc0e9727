#pragma once
/// Raster images for the report (zlib behind src/io/png_io.cpp).
#include <cstdint>
#include <string>
#include <vector>

namespace mechfab {

/// An 8-bit RGB image, rows from the top, `rgb.size() == 3 * width * height`.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

/// PNG file bytes (colour type 2, no interlace).
[[nodiscard]] std::string png_bytes(const Image& image);

}  // namespace mechfab
