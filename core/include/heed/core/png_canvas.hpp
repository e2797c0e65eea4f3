// A tiny raster plotter that writes PNG with libpng, and a 5×7 bitmap font for its
// labels: enough for reports' figures (panels of traces, bars and dots). Not a
// general plotting library. Header-only; a target that includes it links PNG::PNG.
//
// This is the shared home of tests/controller/png_plot.hpp + png_font.hpp (the
// attention docs' figures), the same code in namespace heed::png, so that the
// evaluation reports (eval/src/report.cpp) draw with it too.
#pragma once

#include <png.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace heed::png {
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

namespace font_detail {
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;  // 5 bits per row, MSB = leftmost of the 5
};
// clang-format off
inline constexpr Glyph kGlyphs[] = {
  {'0', {0x0E,0x11,0x13,0x15,0x19,0x11,0x0E}}, {'1', {0x04,0x0C,0x04,0x04,0x04,0x04,0x0E}},
  {'2', {0x0E,0x11,0x01,0x02,0x04,0x08,0x1F}}, {'3', {0x1F,0x02,0x04,0x02,0x01,0x11,0x0E}},
  {'4', {0x02,0x06,0x0A,0x12,0x1F,0x02,0x02}}, {'5', {0x1F,0x10,0x1E,0x01,0x01,0x11,0x0E}},
  {'6', {0x06,0x08,0x10,0x1E,0x11,0x11,0x0E}}, {'7', {0x1F,0x01,0x02,0x04,0x08,0x08,0x08}},
  {'8', {0x0E,0x11,0x11,0x0E,0x11,0x11,0x0E}}, {'9', {0x0E,0x11,0x11,0x0F,0x01,0x02,0x0C}},
  {'A', {0x0E,0x11,0x11,0x1F,0x11,0x11,0x11}}, {'B', {0x1E,0x11,0x11,0x1E,0x11,0x11,0x1E}},
  {'C', {0x0E,0x11,0x10,0x10,0x10,0x11,0x0E}}, {'D', {0x1C,0x12,0x11,0x11,0x11,0x12,0x1C}},
  {'E', {0x1F,0x10,0x10,0x1E,0x10,0x10,0x1F}}, {'F', {0x1F,0x10,0x10,0x1E,0x10,0x10,0x10}},
  {'G', {0x0E,0x11,0x10,0x17,0x11,0x11,0x0F}}, {'H', {0x11,0x11,0x11,0x1F,0x11,0x11,0x11}},
  {'I', {0x0E,0x04,0x04,0x04,0x04,0x04,0x0E}}, {'J', {0x07,0x02,0x02,0x02,0x02,0x12,0x0C}},
  {'K', {0x11,0x12,0x14,0x18,0x14,0x12,0x11}}, {'L', {0x10,0x10,0x10,0x10,0x10,0x10,0x1F}},
  {'M', {0x11,0x1B,0x15,0x15,0x11,0x11,0x11}}, {'N', {0x11,0x11,0x19,0x15,0x13,0x11,0x11}},
  {'O', {0x0E,0x11,0x11,0x11,0x11,0x11,0x0E}}, {'P', {0x1E,0x11,0x11,0x1E,0x10,0x10,0x10}},
  {'Q', {0x0E,0x11,0x11,0x11,0x15,0x12,0x0D}}, {'R', {0x1E,0x11,0x11,0x1E,0x14,0x12,0x11}},
  {'S', {0x0F,0x10,0x10,0x0E,0x01,0x01,0x1E}}, {'T', {0x1F,0x04,0x04,0x04,0x04,0x04,0x04}},
  {'U', {0x11,0x11,0x11,0x11,0x11,0x11,0x0E}}, {'V', {0x11,0x11,0x11,0x11,0x11,0x0A,0x04}},
  {'W', {0x11,0x11,0x11,0x15,0x15,0x15,0x0A}}, {'X', {0x11,0x11,0x0A,0x04,0x0A,0x11,0x11}},
  {'Y', {0x11,0x11,0x11,0x0A,0x04,0x04,0x04}}, {'Z', {0x1F,0x01,0x02,0x04,0x08,0x10,0x1F}},
  {'.', {0x00,0x00,0x00,0x00,0x00,0x0C,0x0C}}, {',', {0x00,0x00,0x00,0x00,0x0C,0x04,0x08}},
  {'(', {0x02,0x04,0x08,0x08,0x08,0x04,0x02}}, {')', {0x08,0x04,0x02,0x02,0x02,0x04,0x08}},
  {'-', {0x00,0x00,0x00,0x1F,0x00,0x00,0x00}}, {'/', {0x00,0x01,0x02,0x04,0x08,0x10,0x00}},
  {':', {0x00,0x0C,0x0C,0x00,0x0C,0x0C,0x00}}, {'=', {0x00,0x00,0x1F,0x00,0x1F,0x00,0x00}},
  {'+', {0x00,0x04,0x04,0x1F,0x04,0x04,0x00}}, {'%', {0x18,0x19,0x02,0x04,0x08,0x13,0x03}},
};
// clang-format on
}  // namespace font_detail

// Draws `text` with its top-left corner at (x, y), each font pixel `scale` pixels.
// Returns the x after the text.
inline int draw_text(Canvas& canvas, int x, int y, std::string_view text, Rgb color, int scale = 2) {
  for (const char raw : text) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(raw)));
    for (const auto& g : font_detail::kGlyphs) {
      if (g.c != c) continue;
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (g.rows[static_cast<std::size_t>(row)] & (0x10 >> col))
            canvas.rect(x + col * scale, y + row * scale, x + col * scale + scale - 1, y + row * scale + scale - 1,
                        color);
    }
    x += 6 * scale;
  }
  return x;
}

inline int text_width(std::string_view text, int scale = 2) { return static_cast<int>(text.size()) * 6 * scale; }

}  // namespace heed::png
