// controller_fig6 [CSV] [PNG]: runs the Fig. 6 replica (fig6_script.hpp) with the
// project's parameters and writes the GIVE trace as CSV (the test fixture) and as a
// PNG drawn like the paper's figure: (a) activations (bars) with releasing (red
// circles) and the period (blue step line, 0–10 ticks); (b) hand speed (0–2 m/s);
// (c) hand–end-effector distance (0–5 m). Defaults: the fixture and docs paths.
#include <cstdio>
#include <string>
#include <vector>

#include "fig6_script.hpp"
#include "heed/core/config.hpp"
#include "heed/core/plot.hpp"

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

  plot::Figure figure(1200, 880);
  figure.title("GIVE in the Fig. 6 replica");
  const double n = test::kFig6Ticks;
  std::vector<double> tick, period, speed, distance;
  for (const auto& r : rows) {
    tick.push_back(r.tick);
    period.push_back(r.period);
    speed.push_back(r.hand_speed_mps);
    distance.push_back(r.hand_distance_m);
  }
  auto a = figure.axes({80, 60, 1180, 330}, {0, n, "cycle (10 ms)", 50}, {0, 10.5, "period (ticks)", 2},
                       "(a) GIVE: period, activations (bars), releasing (red circles)", plot::Numbers::YOnly);
  for (const auto& r : rows)
    if (r.activated) {
      a.segment(r.tick, 0, r.tick, 3.0, plot::kBlack);
      if (r.released) a.ring(r.tick, 3.6, 4, plot::kRed);
    }
  a.steps(tick, period, plot::kBlue, 2, "period");
  a.add_legend("activation", plot::kBlack);
  a.add_legend("released", plot::kRed);
  a.legend();
  auto b = figure.axes({80, 380, 1180, 570}, {0, n, "cycle (10 ms)", 50}, {0, 2.0, "speed (m/s)", 0.5},
                       "(b) Hand speed", plot::Numbers::YOnly);
  b.line(tick, speed, plot::kGreen, 2);
  auto c = figure.axes({80, 620, 1180, 810}, {0, n, "cycle (10 ms)", 100}, {0, 5.0, "distance (m)", 1},
                       "(c) Hand – end-effector distance");
  c.line(tick, distance, plot::kGreen, 2);
  if (const auto s = figure.write_png(png_path); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  std::printf("wrote %s and %s (%zu ticks)\n", csv_path.c_str(), png_path.c_str(), rows.size());
  return 0;
}
