#pragma once
/// @file image.hpp
/// @brief An 8-bit RGB image with rows stored top to bottom, and PNG files.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fssim {

/// RGB, 3 bytes per pixel, row 0 at the top (the order of PNG and of video frames).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  std::uint8_t* pixel(int x, int y) {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
  bool operator==(const Image& o) const = default;
};

/// PNG bytes of `img` (8-bit RGB). `compression` is zlib's level 0..9.
std::string encodePng(const Image& img, int compression = 6);
/// Writes `img` as a PNG file, atomically (temporary file + rename). Creates parent folders.
void writePng(const std::filesystem::path& path, const Image& img, int compression = 6);
/// Reads an 8-bit RGB or RGBA PNG (alpha dropped). Throws std::runtime_error naming the file.
Image readPng(const std::filesystem::path& path);

}  // namespace fssim
