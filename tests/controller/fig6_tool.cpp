// controller_fig6 [CSV] [PNG]: runs the Fig. 6 replica (fig6_script.hpp) with the
// project's parameters and writes the GIVE trace as CSV (the test fixture) and as a
// PNG drawn like the paper's figure: (a) activations (bars) with releasing (red
// circles) and the period (blue step line, 0–10 ticks); (b) hand speed (0–2 m/s);
// (c) hand–end-effector distance (0–5 m). Defaults: the fixture and docs paths.
#include <cstdio>
#include <string>
#include <tuple>

#include "fig6_script.hpp"
#include "heed/core/config.hpp"
#include "png_font.hpp"
#include "png_plot.hpp"

using namespace heed;

int main(int argc, char** argv) {
  const auto root = config::data_root();
  const std::string csv_path = argc > 1 ? argv[1] : (root / "tests/controller/fixtures/give_fig6.csv").string();
  const std::string png_path = argc > 2 ? argv[2] : (root / "docs/attention/give_fig6.png").string();
  const auto params = controller::AttentionParams::from_config(config::Config::load_default());
  const auto rows = test::run_fig6(params);

  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (csv == nullptr) {
    std::fprintf(stderr, "cannot write %s\n", csv_path.c_str());
    return 1;
  }
  std::fprintf(csv, "tick,activated,released,period,hand_distance_m,hand_speed_mps\n");
  for (const auto& r : rows)
    std::fprintf(csv, "%d,%d,%d,%d,%.6f,%.6f\n", r.tick, r.activated ? 1 : 0, r.released ? 1 : 0, r.period,
                 r.hand_distance_m, r.hand_speed_mps);
  std::fclose(csv);

  test::Canvas canvas(1200, 860);
  const double n = test::kFig6Ticks;
  test::Panel a{&canvas, 70, 50, 1180, 330, 0, n, 0, 10.5};
  test::Panel b{&canvas, 70, 390, 1180, 570, 0, n, 0, 2.0};
  test::Panel c{&canvas, 70, 630, 1180, 810, 0, n, 0, 5.0};
  for (const auto* p : {&a, &b, &c}) {
    p->grid_x(50);
  }
  a.grid_y(1);
  b.grid_y(0.5);
  c.grid_y(0.5);
  const test::Rgb black{0, 0, 0}, red{220, 30, 30}, blue{30, 80, 220}, green{20, 140, 60};
  for (const auto& r : rows) {
    if (r.activated) {
      canvas.line(a.px(r.tick), a.py(0), a.px(r.tick), a.py(3.0), black);
      if (r.released) canvas.ring(a.px(r.tick), a.py(3.6), 4, red);
    }
  }
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& p = rows[i - 1];
    const auto& q = rows[i];
    canvas.line(a.px(p.tick), a.py(p.period), a.px(q.tick), a.py(p.period), blue, 2);
    canvas.line(a.px(q.tick), a.py(p.period), a.px(q.tick), a.py(q.period), blue, 2);
    canvas.line(b.px(p.tick), b.py(std::min(2.0, p.hand_speed_mps)), b.px(q.tick), b.py(std::min(2.0, q.hand_speed_mps)),
                green, 2);
    canvas.line(c.px(p.tick), c.py(p.hand_distance_m), c.px(q.tick), c.py(q.hand_distance_m), green, 2);
  }
  for (const auto* p : {&a, &b, &c}) p->frame();
  // Labels and tick numbers.
  const test::Rgb grey{90, 90, 90};
  test::draw_text(canvas, a.left, a.top - 24, "(a) GIVE: period (ticks, blue), activations (bars), released (red)", black);
  test::draw_text(canvas, b.left, b.top - 24, "(b) hand speed (m/s)", black);
  test::draw_text(canvas, c.left, c.top - 24, "(c) hand - end effector distance (m)", black);
  for (int k = 0; k <= 10; k += 2) {
    const auto label = std::to_string(k);
    test::draw_text(canvas, a.left - 8 - test::text_width(label), a.py(k) - 7, label, grey);
  }
  for (const auto& [panel, step, top] : {std::tuple{&b, 0.5, 2.0}, std::tuple{&c, 1.0, 5.0}}) {
    for (double v = 0; v <= top + 1e-9; v += step) {
      char label[16];
      std::snprintf(label, sizeof label, "%.1f", v);
      test::draw_text(canvas, panel->left - 8 - test::text_width(label), panel->py(v) - 7, label, grey);
    }
  }
  for (int t = 0; t <= test::kFig6Ticks; t += 100) {
    const auto label = std::to_string(t);
    test::draw_text(canvas, c.px(t) - test::text_width(label) / 2, c.bottom + 8, label, grey);
  }
  test::draw_text(canvas, c.right - test::text_width("cycle (10 ms)"), c.bottom + 30, "cycle (10 ms)", black);
  if (!canvas.write_png(png_path)) {
    std::fprintf(stderr, "cannot write %s\n", png_path.c_str());
    return 1;
  }
  std::printf("wrote %s and %s (%zu ticks)\n", csv_path.c_str(), png_path.c_str(), rows.size());
  return 0;
}
