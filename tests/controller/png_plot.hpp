// A tiny raster plotter that writes PNG with libpng: enough for the attention docs'
// figures (panels of step traces, bars and dots). Not a general plotting library:
// the figures have no text; their captions live in docs/attention/README.md.
#pragma once

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace heed::test {

using Rgb = std::array<std::uint8_t, 3>;

class Canvas {
 public:
  Canvas(int width, int height, Rgb background = {255, 255, 255})
      : w_(width), h_(height), pixels_(static_cast<std::size_t>(width * height), background) {}
  int width() const { return w_; }
  int height() const { return h_; }

  void set(int x, int y, Rgb c) {
    if (x >= 0 && y >= 0 && x < w_ && y < h_) pixels_[static_cast<std::size_t>(y * w_ + x)] = c;
  }
  void rect(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y)
      for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x) set(x, y, c);
  }
  void line(int x0, int y0, int x1, int y1, Rgb c, int thickness = 1) {
    const int steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0)) + 1;
    for (int i = 0; i <= steps; ++i) {
      const int x = x0 + (x1 - x0) * i / steps, y = y0 + (y1 - y0) * i / steps;
      rect(x - thickness / 2, y - thickness / 2, x + (thickness - 1) / 2, y + (thickness - 1) / 2, c);
    }
  }
  void disc(int cx, int cy, int r, Rgb c) {
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x)
        if (x * x + y * y <= r * r) set(cx + x, cy + y, c);
  }
  void ring(int cx, int cy, int r, Rgb c) {
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const int d = x * x + y * y;
        if (d <= r * r && d >= (r - 1) * (r - 1)) set(cx + x, cy + y, c);
      }
  }

  bool write_png(const std::string& path) const {
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (file == nullptr) return false;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      std::fclose(file);
      return false;
    }
    png_init_io(png, file);
    png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    std::vector<std::uint8_t> row(static_cast<std::size_t>(w_) * 3);
    for (int y = 0; y < h_; ++y) {
      for (int x = 0; x < w_; ++x)
        for (int k = 0; k < 3; ++k)
          row[static_cast<std::size_t>(x * 3 + k)] = pixels_[static_cast<std::size_t>(y * w_ + x)][static_cast<std::size_t>(k)];
      png_write_row(png, row.data());
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return std::fclose(file) == 0;
  }

 private:
  int w_, h_;
  std::vector<Rgb> pixels_;
};

// A rectangular panel of the canvas mapping data (x in [x0, x1], y in [y0, y1]) to pixels.
struct Panel {
  Canvas* canvas;
  int left, top, right, bottom;  // pixel box
  double x0, x1, y0, y1;         // data box
  int px(double x) const { return left + static_cast<int>(std::lround((x - x0) / (x1 - x0) * (right - left))); }
  int py(double y) const { return bottom - static_cast<int>(std::lround((y - y0) / (y1 - y0) * (bottom - top))); }
  void frame(Rgb c = {0, 0, 0}) const {
    canvas->line(left, top, right, top, c);
    canvas->line(left, bottom, right, bottom, c);
    canvas->line(left, top, left, bottom, c);
    canvas->line(right, top, right, bottom, c);
  }
  void grid_x(double step, Rgb c = {225, 225, 225}) const {
    for (double x = x0; x <= x1 + 1e-9; x += step) canvas->line(px(x), top + 1, px(x), bottom - 1, c);
  }
  void grid_y(double step, Rgb c = {225, 225, 225}) const {
    for (double y = y0; y <= y1 + 1e-9; y += step) canvas->line(left + 1, py(y), right - 1, py(y), c);
  }
};

}  // namespace heed::test
