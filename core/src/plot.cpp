#include "heed/core/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace heed::plot {

namespace {
constexpr const char* kFont = "DejaVu Sans";
constexpr double kTickFont = 11, kTitleFont = 12;

void set_colour(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

double nice_step(double range) {
  if (!(range > 0) || !std::isfinite(range)) return 1;
  const double raw = range / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // The 1-2-5 step nearest to a sixth of the range (in ratio).
  double best = mag;
  for (double m : {2.0, 5.0, 10.0})
    if (std::abs(std::log(m * mag / raw)) < std::abs(std::log(best / raw))) best = m * mag;
  return best;
}
}  // namespace

std::vector<double> tick_values(double lo, double hi, double step) {
  if (step <= 0) step = nice_step(hi - lo);
  std::vector<double> v;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0;; ++i) {
    const double t = first + i * step;
    if (t > hi + step * 1e-9 || i > 1000) break;
    v.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return v;
}

std::string tick_label(double value, double step) {
  int digits = 0;
  if (step > 0)
    while (digits < 6 && std::abs(step * std::pow(10.0, digits) - std::round(step * std::pow(10.0, digits))) > 1e-6)
      ++digits;
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, value);
  return b;
}

Rgb heat_colour(double t) {
  if (std::isnan(t)) return kUndefined;
  t = std::clamp(t, 0.0, 1.0);
  // Piecewise-linear through dark blue, cyan, green, yellow, red.
  constexpr std::array<std::array<double, 3>, 5> stops{{{0.19, 0.07, 0.23}, {0.1, 0.6, 0.95}, {0.2, 0.85, 0.35},
                                                         {0.98, 0.8, 0.15}, {0.8, 0.05, 0.05}}};
  const double s = t * 4.0;
  const int i = std::min(3, static_cast<int>(s));
  const double f = s - i;
  auto mix = [&](int ch) {
    const double v = stops[static_cast<std::size_t>(i)][static_cast<std::size_t>(ch)] * (1 - f) +
                     stops[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(ch)] * f;
    return static_cast<std::uint8_t>(std::lround(255.0 * v));
  };
  return {mix(0), mix(1), mix(2)};
}

// --- Figure ---------------------------------------------------------------------------

struct Figure::Impl {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
};

Figure::Figure(int width, int height) : width_(width), height_(height), impl_(std::make_unique<Impl>()) {
  impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  impl_->cr = cairo_create(impl_->surface);
  set_colour(impl_->cr, kWhite);
  cairo_paint(impl_->cr);
}

Figure::~Figure() {
  cairo_destroy(impl_->cr);
  cairo_surface_destroy(impl_->surface);
}

void Figure::text(double x, double y, const std::string& s, double size, Rgb colour, Align align, bool bold) {
  cairo_t* cr = impl_->cr;
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  const double dx = align == Align::Left ? 0 : align == Align::Centre ? -e.x_advance / 2 : -e.x_advance;
  set_colour(cr, colour);
  cairo_move_to(cr, x + dx, y);
  cairo_show_text(cr, s.c_str());
}

void Figure::title(const std::string& s) { text(width_ / 2.0, 24, s, 16, kBlack, Align::Centre, true); }

Axes Figure::axes(Box box, Axis x, Axis y, const std::string& title, Numbers numbers) {
  Axes a(this, box, std::move(x), std::move(y));
  a.draw_frame(title, numbers);
  return a;
}

void Figure::colour_bar(Box box, Axis scale, const std::function<Rgb(double)>& colour) {
  cairo_t* cr = impl_->cr;
  const double h = box.bottom - box.top;
  for (int i = 0; i < static_cast<int>(h); ++i) {
    const double v = scale.hi - (i + 0.5) / h * (scale.hi - scale.lo);
    set_colour(cr, colour(v));
    cairo_rectangle(cr, box.left, box.top + i, box.right - box.left, 1);
    cairo_fill(cr);
  }
  set_colour(cr, kBlack);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, box.left + 0.5, box.top + 0.5, box.right - box.left - 1, h - 1);
  cairo_stroke(cr);
  const double step = scale.step > 0 ? scale.step : nice_step(scale.hi - scale.lo);
  for (double v : tick_values(scale.lo, scale.hi, step)) {
    const double y = box.bottom - (v - scale.lo) / (scale.hi - scale.lo) * h;
    cairo_move_to(cr, box.right, std::round(y) + 0.5);
    cairo_line_to(cr, box.right + 4, std::round(y) + 0.5);
    cairo_stroke(cr);
    text(box.right + 6, y + 4, tick_label(v, step), kTickFont);
  }
  if (!scale.title.empty()) {
    cairo_save(cr);
    cairo_translate(cr, box.right + 44, (box.top + box.bottom) / 2);
    cairo_rotate(cr, -std::numbers::pi / 2);
    text(0, 0, scale.title, kTitleFont, kBlack, Align::Centre);
    cairo_restore(cr);
  }
}

double Figure::legend_row(double x, double y, const std::vector<std::pair<std::string, Rgb>>& entries) {
  cairo_t* cr = impl_->cr;
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, kTitleFont);
  for (const auto& [label, c] : entries) {
    set_colour(cr, c);
    cairo_rectangle(cr, x, y - 10, 14, 12);
    cairo_fill(cr);
    text(x + 19, y, label, kTitleFont);
    cairo_text_extents_t e;
    cairo_text_extents(cr, label.c_str(), &e);
    x += 19 + e.x_advance + 18;
  }
  return x;
}

Rgb Figure::pixel(int x, int y) const {
  cairo_surface_flush(impl_->surface);
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return {};
  const unsigned char* data = cairo_image_surface_get_data(impl_->surface);
  const int stride = cairo_image_surface_get_stride(impl_->surface);
  std::uint32_t v;
  std::copy_n(data + static_cast<std::ptrdiff_t>(y) * stride + x * 4, 4, reinterpret_cast<unsigned char*>(&v));
  return {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
}

Status Figure::write_png(const std::filesystem::path& file) const {
  cairo_surface_flush(impl_->surface);
  const cairo_status_t s = cairo_surface_write_to_png(impl_->surface, file.c_str());
  if (s != CAIRO_STATUS_SUCCESS) return Error{file.string() + ": " + cairo_status_to_string(s)};
  return {};
}

// --- Axes -----------------------------------------------------------------------------

double Axes::px(double x) const { return box_.left + (x - x_.lo) / (x_.hi - x_.lo) * (box_.right - box_.left); }
double Axes::py(double y) const { return box_.bottom - (y - y_.lo) / (y_.hi - y_.lo) * (box_.bottom - box_.top); }

std::vector<Tick> Axes::x_ticks() const {
  std::vector<Tick> t;
  const double step = x_.step > 0 ? x_.step : nice_step(x_.hi - x_.lo);
  for (double v : tick_values(x_.lo, x_.hi, step)) t.push_back({v, px(v), tick_label(v, step)});
  return t;
}
std::vector<Tick> Axes::y_ticks() const {
  std::vector<Tick> t;
  const double step = y_.step > 0 ? y_.step : nice_step(y_.hi - y_.lo);
  for (double v : tick_values(y_.lo, y_.hi, step)) t.push_back({v, py(v), tick_label(v, step)});
  return t;
}

namespace {
// Runs `draw` clipped to the box.
template <typename F>
void clipped(cairo_t* cr, const Box& b, F draw) {
  cairo_save(cr);
  cairo_rectangle(cr, b.left, b.top, b.right - b.left, b.bottom - b.top);
  cairo_clip(cr);
  draw();
  cairo_restore(cr);
}
}  // namespace

void Axes::draw_frame(const std::string& title, Numbers numbers) {
  const bool x_numbers = numbers == Numbers::Both, y_numbers = numbers != Numbers::None;
  cairo_t* cr = figure_->impl_->cr;
  cairo_set_line_width(cr, 1);
  set_colour(cr, {232, 232, 232});
  for (const auto& t : x_ticks()) {
    if (numbers == Numbers::None) break;
    cairo_move_to(cr, std::round(t.pixel) + 0.5, box_.top);
    cairo_line_to(cr, std::round(t.pixel) + 0.5, box_.bottom);
  }
  for (const auto& t : y_ticks()) {
    if (numbers == Numbers::None) break;
    cairo_move_to(cr, box_.left, std::round(t.pixel) + 0.5);
    cairo_line_to(cr, box_.right, std::round(t.pixel) + 0.5);
  }
  cairo_stroke(cr);
  set_colour(cr, kBlack);
  cairo_rectangle(cr, std::round(box_.left) + 0.5, std::round(box_.top) + 0.5, std::round(box_.right - box_.left),
                  std::round(box_.bottom - box_.top));
  cairo_stroke(cr);
  for (const auto& t : y_ticks()) {
    if (!y_numbers) break;
    cairo_move_to(cr, box_.left - 4, std::round(t.pixel) + 0.5);
    cairo_line_to(cr, box_.left, std::round(t.pixel) + 0.5);
    cairo_stroke(cr);
    figure_->text(box_.left - 6, t.pixel + 4, t.label, kTickFont, kBlack, Align::Right);
  }
  if (x_numbers)
    for (const auto& t : x_ticks()) {
      cairo_move_to(cr, std::round(t.pixel) + 0.5, box_.bottom);
      cairo_line_to(cr, std::round(t.pixel) + 0.5, box_.bottom + 4);
      cairo_stroke(cr);
      figure_->text(t.pixel, box_.bottom + 16, t.label, kTickFont, kBlack, Align::Centre);
    }
  if (!title.empty()) figure_->text(box_.left, box_.top - 7, title, 13, kBlack, Align::Left, true);
  if (!x_.title.empty() && x_numbers)
    figure_->text((box_.left + box_.right) / 2, box_.bottom + 33, x_.title, kTitleFont, kBlack, Align::Centre);
  if (!y_.title.empty()) {
    cairo_save(cr);
    cairo_translate(cr, box_.left - 42, (box_.top + box_.bottom) / 2);
    cairo_rotate(cr, -std::numbers::pi / 2);
    figure_->text(0, 0, y_.title, kTitleFont, kBlack, Align::Centre);
    cairo_restore(cr);
  }
}

void Axes::line(const std::vector<double>& x, const std::vector<double>& y, Rgb colour, double width,
                const std::string& label) {
  cairo_t* cr = figure_->impl_->cr;
  clipped(cr, box_, [&] {
    bool open = false;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
        open = false;
        continue;
      }
      if (open) cairo_line_to(cr, px(x[i]), py(y[i]));
      else cairo_move_to(cr, px(x[i]), py(y[i]));
      open = true;
    }
    set_colour(cr, colour);
    cairo_set_line_width(cr, width);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke(cr);
  });
  if (!label.empty()) add_legend(label, colour, false);
}

void Axes::steps(const std::vector<double>& x, const std::vector<double>& y, Rgb colour, double width,
                 const std::string& label) {
  std::vector<double> sx, sy;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (i > 0) {
      sx.push_back(x[i]);
      sy.push_back(y[i - 1]);
    }
    sx.push_back(x[i]);
    sy.push_back(y[i]);
  }
  line(sx, sy, colour, width, label);
}

void Axes::points(const std::vector<double>& x, const std::vector<double>& y, Rgb colour, double radius,
                  const std::string& label) {
  cairo_t* cr = figure_->impl_->cr;
  clipped(cr, box_, [&] {
    set_colour(cr, colour);
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
      cairo_new_sub_path(cr);
      cairo_arc(cr, px(x[i]), py(y[i]), radius, 0, 2 * std::numbers::pi);
    }
    cairo_fill(cr);
  });
  if (!label.empty()) add_legend(label, colour, true);
}

void Axes::segment(double x0, double y0, double x1, double y1, Rgb colour, double width) {
  cairo_t* cr = figure_->impl_->cr;
  clipped(cr, box_, [&] {
    cairo_move_to(cr, px(x0), py(y0));
    cairo_line_to(cr, px(x1), py(y1));
    set_colour(cr, colour);
    cairo_set_line_width(cr, width);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_stroke(cr);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  });
}

void Axes::ring(double x, double y, double radius_px, Rgb colour, double width) {
  cairo_t* cr = figure_->impl_->cr;
  clipped(cr, box_, [&] {
    cairo_new_sub_path(cr);
    cairo_arc(cr, px(x), py(y), radius_px, 0, 2 * std::numbers::pi);
    set_colour(cr, colour);
    cairo_set_line_width(cr, width);
    cairo_stroke(cr);
  });
}

void Axes::rect(double x0, double y0, double x1, double y1, Rgb colour) {
  cairo_t* cr = figure_->impl_->cr;
  clipped(cr, box_, [&] {
    const double a = px(std::min(x0, x1)), b = px(std::max(x0, x1));
    const double t = py(std::max(y0, y1)), u = py(std::min(y0, y1));
    cairo_rectangle(cr, a, t, b - a, u - t);
    set_colour(cr, colour);
    cairo_fill(cr);
  });
}

void Axes::whisker(double x, double y0, double y1, Rgb colour, double cap_px) {
  cairo_t* cr = figure_->impl_->cr;
  clipped(cr, box_, [&] {
    const double xm = px(x);
    cairo_move_to(cr, xm, py(y0));
    cairo_line_to(cr, xm, py(y1));
    for (double y : {y0, y1}) {
      cairo_move_to(cr, xm - cap_px, py(y));
      cairo_line_to(cr, xm + cap_px, py(y));
    }
    set_colour(cr, colour);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
  });
}

void Axes::heat(const std::function<Rgb(double x, double y)>& colour) {
  cairo_t* cr = figure_->impl_->cr;
  const int x0 = static_cast<int>(std::ceil(box_.left)), x1 = static_cast<int>(std::floor(box_.right));
  const int y0 = static_cast<int>(std::ceil(box_.top)), y1 = static_cast<int>(std::floor(box_.bottom));
  if (x1 <= x0 || y1 <= y0) return;
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, x1 - x0, y1 - y0);
  cairo_surface_flush(img);
  unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  for (int j = y0; j < y1; ++j)
    for (int i = x0; i < x1; ++i) {
      const double x = x_.lo + (i + 0.5 - box_.left) / (box_.right - box_.left) * (x_.hi - x_.lo);
      const double y = y_.lo + (box_.bottom - (j + 0.5)) / (box_.bottom - box_.top) * (y_.hi - y_.lo);
      const Rgb c = colour(x, y);
      const std::uint32_t v = (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b;
      std::copy_n(reinterpret_cast<const unsigned char*>(&v), 4,
                  data + static_cast<std::ptrdiff_t>(j - y0) * stride + (i - x0) * 4);
    }
  cairo_surface_mark_dirty(img);
  cairo_set_source_surface(cr, img, x0, y0);
  cairo_paint(cr);
  cairo_surface_destroy(img);
  // The frame over the image.
  set_colour(cr, kBlack);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, std::round(box_.left) + 0.5, std::round(box_.top) + 0.5, std::round(box_.right - box_.left),
                  std::round(box_.bottom - box_.top));
  cairo_stroke(cr);
}

void Axes::categories(const std::vector<std::pair<double, std::string>>& labels) {
  for (const auto& [x, s] : labels) figure_->text(px(x), box_.bottom + 16, s, kTickFont, kBlack, Align::Centre);
  if (!x_.title.empty())
    figure_->text((box_.left + box_.right) / 2, box_.bottom + 33, x_.title, kTitleFont, kBlack, Align::Centre);
}

void Axes::add_legend(const std::string& label, Rgb colour, bool filled) { legend_.push_back({label, colour, filled}); }

void Axes::legend() {
  if (legend_.empty()) return;
  cairo_t* cr = figure_->impl_->cr;
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, kTickFont);
  double wide = 0;
  for (const auto& e : legend_) {
    cairo_text_extents_t t;
    cairo_text_extents(cr, e.label.c_str(), &t);
    wide = std::max(wide, t.x_advance);
  }
  const double row = 16, w = wide + 38, h = row * static_cast<double>(legend_.size()) + 8;
  const double x = box_.right - w - 6, y = box_.top + 6;
  cairo_rectangle(cr, x, y, w, h);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
  cairo_fill_preserve(cr);
  set_colour(cr, {180, 180, 180});
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < legend_.size(); ++i) {
    const auto& e = legend_[i];
    const double cy = y + 4 + row * (static_cast<double>(i) + 0.5);
    set_colour(cr, e.colour);
    if (e.filled) {
      cairo_rectangle(cr, x + 8, cy - 5, 18, 10);
      cairo_fill(cr);
    } else {
      cairo_set_line_width(cr, 2.5);
      cairo_move_to(cr, x + 8, cy);
      cairo_line_to(cr, x + 26, cy);
      cairo_stroke(cr);
    }
    figure_->text(x + 32, cy + 4, e.label, kTickFont);
  }
}

}  // namespace heed::plot
