// GIVE's period trace in the replica of the paper's Fig. 6 (fig6_script.hpp): the
// qualitative features the paper describes, and the exact trace against the checked-
// in fixture (fixtures/give_fig6.csv; regenerate with `controller_fig6`, which also
// draws docs/attention/give_fig6.png).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include "fig6_script.hpp"
#include "heed/core/config.hpp"
#include "scene.hpp"

using namespace heed;

namespace {

int min_period(const std::vector<test::Fig6Row>& rows, int from, int to) {
  int m = 1000;
  for (const auto& r : rows)
    if (r.tick >= from && r.tick < to) m = std::min(m, r.period);
  return m;
}

int activations(const std::vector<test::Fig6Row>& rows, int from, int to) {
  return static_cast<int>(
      std::count_if(rows.begin(), rows.end(), [&](const auto& r) { return r.activated && r.tick >= from && r.tick < to; }));
}

}  // namespace

TEST(GiveFig6, PeriodIsMaximalUntilTheHandIsReachable) {
  const auto rows = test::run_fig6(test::project_params());
  for (const auto& r : rows) {
    if (r.tick >= 230) break;
    EXPECT_EQ(r.period, 10) << "tick " << r.tick;
    EXPECT_FALSE(r.released) << "tick " << r.tick;
  }
  EXPECT_EQ(activations(rows, 0, 230), 23) << "the perceptual schema still runs at p_max";
  const auto first_release = std::find_if(rows.begin(), rows.end(), [](const auto& r) { return r.released; });
  ASSERT_NE(first_release, rows.end());
  EXPECT_GE(first_release->tick, 230);
  EXPECT_LT(first_release->tick, 241);
}

TEST(GiveFig6, AbruptHandMovementsCauseAHighFrequencyBurstAttenuatedWhenStill) {
  const auto rows = test::run_fig6(test::project_params());
  const int burst = min_period(rows, 390, 450);
  const int still = min_period(rows, 470, 600);  // after the burst has been sensed away
  EXPECT_LE(burst + 2, still) << "burst " << burst << ", still " << still;
  // Activations per tick: the burst is at least 1.5× the still stretch's rate.
  const double burst_rate = activations(rows, 390, 450) / 60.0;
  const double still_rate = activations(rows, 470, 600) / 130.0;
  EXPECT_GT(burst_rate, 1.5 * still_rate) << burst_rate << " vs " << still_rate;
}

TEST(GiveFig6, FinalExchangeIsAtHighFrequency) {
  const auto rows = test::run_fig6(test::project_params());
  EXPECT_LE(min_period(rows, 650, 760), 2);
  EXPECT_LT(min_period(rows, 650, 760), min_period(rows, 470, 600));
  for (const auto& r : rows)
    if (r.tick >= 700 && r.tick < 760) {
      EXPECT_TRUE(r.released) << "tick " << r.tick;
    }
  // The human took the cup: GIVE is no longer enabled and relaxes.
  EXPECT_EQ(rows.back().period, 10);
  EXPECT_FALSE(rows.back().released);
}

TEST(GiveFig6, TraceMatchesTheCheckedInFixture) {
  const auto path = config::data_root() / "tests/controller/fixtures/give_fig6.csv";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing fixture " << path << " (run controller_fig6 to write it)";
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "tick,activated,released,period,hand_distance_m,hand_speed_mps");
  const auto rows = test::run_fig6(test::project_params());
  std::size_t i = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(i, rows.size());
    std::istringstream s(line);
    int tick = 0, activated = 0, released = 0, period = 0;
    double distance = 0, speed = 0;
    char c = 0;
    s >> tick >> c >> activated >> c >> released >> c >> period >> c >> distance >> c >> speed;
    const auto& r = rows[i];
    EXPECT_EQ(tick, r.tick);
    EXPECT_EQ(activated != 0, r.activated) << "tick " << tick;
    EXPECT_EQ(released != 0, r.released) << "tick " << tick;
    EXPECT_EQ(period, r.period) << "tick " << tick;
    EXPECT_NEAR(distance, r.hand_distance_m, 1e-5) << "tick " << tick;
    ++i;
  }
  EXPECT_EQ(i, rows.size());
}
