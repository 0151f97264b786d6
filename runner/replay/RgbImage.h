// A small RGB raster for the filmstrip: convex or simple polygons filled by scanline (even-odd
// rule) at pixel centres, box-filtered down by an integer factor for anti-aliasing, saved as PNG.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace stairlab {

struct Rgb {
  std::uint8_t r = 255, g = 255, b = 255;
  bool operator==(const Rgb&) const = default;
};

class RgbImage {
 public:
  RgbImage(int width, int height, Rgb background = {});
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb at(int x, int y) const { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  void set(int x, int y, Rgb c) { pixels_[static_cast<size_t>(y) * width_ + x] = c; }
  // Fills the polygon (pixel coordinates, x right, y down), clipped to `clip` = (x0, y0, x1, y1).
  void fillPolygon(const std::vector<Eigen::Vector2d>& polygon, Rgb color, const Eigen::Vector4d& clip);
  void fillRect(int x0, int y0, int x1, int y1, Rgb color);
  // The image shrunk by `factor` (each output pixel the mean of factor x factor pixels).
  RgbImage downsampled(int factor) const;
  // Writes an 8-bit RGB PNG as runner/common/OutputFile.h says ("-": stdout); throws StorageError
  // "<path>: cannot write file: <reason>".
  void writePng(const std::string& path) const;

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

// Reads an 8-bit PNG (any colour type libpng can expand to RGB); throws std::runtime_error naming
// the file. For tests and comparisons.
RgbImage readPng(const std::string& path);

}  // namespace stairlab
