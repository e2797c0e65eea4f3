// heed's figures: a raster figure drawn with cairo (antialiased lines, real fonts)
// and written as PNG. A Figure holds panels (Axes) with numbered, titled axes in the
// quantity's unit, legends, heat maps and their numbered colour bars. Used by the
// evaluation reports, `heed costmaps show` and the docs' figure tools; cairo stays
// behind this header (heed_core links it privately).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "heed/core/status.hpp"

namespace heed::plot {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};
inline constexpr Rgb kBlack{0, 0, 0}, kWhite{255, 255, 255}, kGrey{150, 150, 150}, kBlue{40, 90, 200},
    kOrange{230, 120, 20}, kGreen{30, 150, 70}, kRed{210, 40, 40}, kPurple{130, 60, 170}, kLight{225, 225, 225};

// A box in pixels: left, top, right, bottom (y grows downwards).
struct Box {
  double left = 0, top = 0, right = 0, bottom = 0;
};

// One axis: its data range, its title (with the unit, e.g. "time (s)"), and the step
// between numbered ticks (0: chosen from the range, 1-2-5 × 10^k, about 6 ticks).
struct Axis {
  double lo = 0, hi = 1;
  std::string title;
  double step = 0;
};

// A numbered tick as laid out: its value, its pixel position along the axis, its label.
struct Tick {
  double value;
  double pixel;
  std::string label;
};

// The ticks of [lo, hi] for `step` (0: automatic), and their label text.
[[nodiscard]] std::vector<double> tick_values(double lo, double hi, double step = 0);
[[nodiscard]] std::string tick_label(double value, double step);

// Colour of a value in [0, 1] on heed's heat scale (dark blue low, red high); NaN → grey.
[[nodiscard]] Rgb heat_colour(double t);
inline constexpr Rgb kUndefined{160, 160, 160};

class Figure;
enum class Align { Left, Centre, Right };
// Which axes of a panel carry numbered ticks.
enum class Numbers { Both, YOnly, None };

// A panel of a Figure mapping data (x in [x.lo, x.hi], y in [y.lo, y.hi]) into a box.
// Data is clipped to the box. A series with a label enters the panel's legend.
class Axes {
 public:
  double px(double x) const;
  double py(double y) const;
  const Box& box() const { return box_; }
  [[nodiscard]] std::vector<Tick> x_ticks() const;
  [[nodiscard]] std::vector<Tick> y_ticks() const;

  // A polyline through (x[i], y[i]); a NaN breaks it.
  void line(const std::vector<double>& x, const std::vector<double>& y, Rgb colour, double width = 1.5,
            const std::string& label = "");
  // A step line: y[i] holds from x[i] to x[i+1].
  void steps(const std::vector<double>& x, const std::vector<double>& y, Rgb colour, double width = 1.5,
             const std::string& label = "");
  // Dots of `radius` pixels.
  void points(const std::vector<double>& x, const std::vector<double>& y, Rgb colour, double radius = 1.5,
              const std::string& label = "");
  void segment(double x0, double y0, double x1, double y1, Rgb colour, double width = 1.0);
  void ring(double x, double y, double radius_px, Rgb colour, double width = 1.5);
  // A filled rectangle in data coordinates.
  void rect(double x0, double y0, double x1, double y1, Rgb colour);
  // An error bar at x from y0 to y1 with caps of `cap_px` half-width.
  void whisker(double x, double y0, double y1, Rgb colour, double cap_px = 3);
  // The panel's pixels coloured by colour(x, y) at each pixel's centre.
  void heat(const std::function<Rgb(double x, double y)>& colour);
  // Categorical x labels centred at the given x values instead of numbered ticks.
  void categories(const std::vector<std::pair<double, std::string>>& labels);
  // A legend entry without a series (e.g. for bars or bands drawn by hand).
  void add_legend(const std::string& label, Rgb colour, bool filled = true);
  // The legend of the labelled series, inside the panel at its top right.
  void legend();

 private:
  friend class Figure;
  Axes(Figure* figure, Box box, Axis x, Axis y) : figure_(figure), box_(box), x_(std::move(x)), y_(std::move(y)) {}
  void draw_frame(const std::string& title, Numbers numbers);
  struct Entry {
    std::string label;
    Rgb colour;
    bool filled;
  };
  Figure* figure_;
  Box box_;
  Axis x_, y_;
  std::vector<Entry> legend_;
};


class Figure {
 public:
  Figure(int width, int height);
  ~Figure();
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  int width() const { return width_; }
  int height() const { return height_; }

  // The figure's title, centred at the top.
  void title(const std::string& text);
  // Text with its baseline at y, anchored at x by `align`.
  void text(double x, double y, const std::string& text, double size = 13, Rgb colour = kBlack,
            Align align = Align::Left, bool bold = false);
  // A panel in `box` with a title above it, a grid, the frame and numbered axes
  // (YOnly for stacked panels sharing the x axis of the bottom one, None for a band).
  Axes axes(Box box, Axis x, Axis y, const std::string& title = "", Numbers numbers = Numbers::Both);
  // A vertical colour bar for a heat map: colour(v) over [lo, hi], numbered ticks on its right.
  void colour_bar(Box box, Axis scale, const std::function<Rgb(double)>& colour);
  // A legend row at (x, y): a swatch and its label per entry; returns the x after it.
  double legend_row(double x, double y, const std::vector<std::pair<std::string, Rgb>>& entries);

  // The colour of pixel (x, y) as drawn so far.
  [[nodiscard]] Rgb pixel(int x, int y) const;
  // Writes the figure as PNG; the error names the file and why it could not be written.
  Status write_png(const std::filesystem::path& file) const;

 private:
  friend class Axes;
  struct Impl;
  int width_, height_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed::plot
