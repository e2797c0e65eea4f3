// A small RGB image and its PNG writer (libpng), for `heed costmaps show`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace heed::perception {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

class Image {
 public:
  Image(int width, int height, Rgb fill = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  void set(int x, int y, Rgb c) {
    if (x >= 0 && y >= 0 && x < width_ && y < height_) pixels_[static_cast<std::size_t>(y * width_ + x)] = c;
  }
  Rgb get(int x, int y) const { return pixels_[static_cast<std::size_t>(y * width_ + x)]; }
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);
  void circle(int cx, int cy, int radius, Rgb c);
  void line(int x0, int y0, int x1, int y1, Rgb c);
  // A 5x7 pixel font, digits, letters and a few signs; `scale` multiplies the size.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 1);
  // Empty on success, else the reason.
  [[nodiscard]] std::string write_png(const std::filesystem::path& file) const;

 private:
  int width_, height_;
  std::vector<Rgb> pixels_;
};

// Colour of a cost in [0, 1] ("turbo"-like: blue low, red high); NaN → grey.
Rgb cost_colour(double cost);

}  // namespace heed::perception
