#include "runner/replay/RgbImage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <png.h>

#include "runner/common/OutputFile.h"
#include "runner/common/StorageError.h"

namespace stairlab {

static_assert(sizeof(Rgb) == 3, "PNG rows are written straight from the pixels");

RgbImage::RgbImage(int width, int height, Rgb background)
    : width_(width), height_(height), pixels_(static_cast<size_t>(width) * height, background) {}

void RgbImage::fillRect(int x0, int y0, int x1, int y1, Rgb color) {
  for (int y = std::max(0, y0); y < std::min(height_, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(width_, x1); ++x) set(x, y, color);
}

void RgbImage::fillPolygon(const std::vector<Eigen::Vector2d>& polygon, Rgb color, const Eigen::Vector4d& clip) {
  if (polygon.size() < 3) return;
  double ymin = polygon[0].y(), ymax = ymin;
  for (const auto& p : polygon) ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
  const int ya = std::max({0, static_cast<int>(std::floor(clip[1])), static_cast<int>(std::floor(ymin))});
  const int yb = std::min({height_ - 1, static_cast<int>(std::ceil(clip[3])) - 1, static_cast<int>(std::ceil(ymax))});
  std::vector<double> crossings;
  for (int y = ya; y <= yb; ++y) {
    const double yc = y + 0.5;
    crossings.clear();
    for (size_t i = 0; i < polygon.size(); ++i) {
      const Eigen::Vector2d& a = polygon[i];
      const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
      if ((a.y() <= yc) != (b.y() <= yc)) crossings.push_back(a.x() + (yc - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
    }
    std::sort(crossings.begin(), crossings.end());
    for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
      const int xa = std::max({0, static_cast<int>(std::ceil(clip[0] - 0.5)), static_cast<int>(std::ceil(crossings[k] - 0.5))});
      const int xb = std::min({width_ - 1, static_cast<int>(std::floor(clip[2] - 0.5)),
                               static_cast<int>(std::floor(crossings[k + 1] - 0.5))});
      for (int x = xa; x <= xb; ++x) set(x, y, color);
    }
  }
}

RgbImage RgbImage::downsampled(int factor) const {
  RgbImage out(width_ / factor, height_ / factor);
  const int n = factor * factor;
  for (int y = 0; y < out.height_; ++y)
    for (int x = 0; x < out.width_; ++x) {
      int r = 0, g = 0, b = 0;
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx) {
          const Rgb c = at(factor * x + dx, factor * y + dy);
          r += c.r, g += c.g, b += c.b;
        }
      out.set(x, y, Rgb{static_cast<std::uint8_t>((r + n / 2) / n), static_cast<std::uint8_t>((g + n / 2) / n),
                        static_cast<std::uint8_t>((b + n / 2) / n)});
    }
  return out;
}

namespace {

// libpng's output through an OutputFile, each write checked there; its errors end the encoding
// (longjmp back to writePng) without libpng printing them.
void pngWrite(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<OutputFile*>(png_get_io_ptr(png));
  const bool ok = std::fwrite(data, 1, size, out->stream()) == size;
  out->check(ok);
  if (!ok) png_error(png, "write failed");
}

void pngFlush(png_structp) {}

[[noreturn]] void pngError(png_structp png, png_const_charp) { png_longjmp(png, 1); }

void pngWarning(png_structp, png_const_charp) {}

}  // namespace

void RgbImage::writePng(const std::string& path) const {
  OutputFile out(path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  bool ok = png != nullptr && info != nullptr;
  if (ok && setjmp(png_jmpbuf(png)) == 0) {
    png_set_write_fn(png, &out, pngWrite, pngFlush);
    png_set_IHDR(png, info, width_, height_, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 9);
    png_write_info(png, info);
    for (int y = 0; y < height_; ++y)
      png_write_row(png, reinterpret_cast<png_const_bytep>(&pixels_[static_cast<size_t>(y) * width_]));
    png_write_end(png, nullptr);
  } else {
    ok = false;
  }
  png_destroy_write_struct(&png, &info);
  // A failed write is the stream's error, reported by commit(); any other stop is libpng's.
  if (!ok && !std::ferror(out.stream())) throw StorageError(cannotWrite(path, "file", "PNG encoding failed"));
  out.commit();
}

RgbImage readPng(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&image, path.c_str()) == 0)
    throw std::runtime_error(path + ": cannot read PNG (" + image.message + ")");
  image.format = PNG_FORMAT_RGB;
  RgbImage out(static_cast<int>(image.width), static_cast<int>(image.height));
  std::vector<png_byte> buffer(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, buffer.data(), 0, nullptr) == 0)
    throw std::runtime_error(path + ": cannot decode PNG (" + image.message + ")");
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const png_byte* p = &buffer[3 * (static_cast<size_t>(y) * out.width() + x)];
      out.set(x, y, Rgb{p[0], p[1], p[2]});
    }
  png_image_free(&image);
  return out;
}

}  // namespace stairlab
