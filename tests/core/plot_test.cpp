// heed/core/plot.hpp: tick choice and labels, the data→pixel mapping, series drawn in
// their colour at their data points, tick labels laid out under their ticks, heat
// maps and colour bars, and the PNG written at the size asked for.
#include "heed/core/plot.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

using namespace heed::plot;

bool dark(Rgb c) { return c.r < 110 && c.g < 110 && c.b < 110; }

// Dark pixels in the pixel rectangle [x0, x1] × [y0, y1].
int dark_pixels(const Figure& f, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) n += dark(f.pixel(x, y)) ? 1 : 0;
  return n;
}

TEST(Plot, TicksAreOneTwoFiveStepsAndLabelledWithTheStepsDigits) {
  EXPECT_EQ(tick_values(0, 5, 1), (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(tick_values(0, 3), (std::vector<double>{0, 0.5, 1, 1.5, 2, 2.5, 3}));          // automatic: 0.5
  EXPECT_EQ(tick_values(0, 130), (std::vector<double>{0, 20, 40, 60, 80, 100, 120}));     // automatic: 20
  EXPECT_EQ(tick_values(-1.05, 1.05, 0.5), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));  // inside the range
  EXPECT_EQ(tick_label(-1, 0.5), "-1.0");
  EXPECT_EQ(tick_label(0.25, 0.25), "0.25");
  EXPECT_EQ(tick_label(40, 20), "40");
}

TEST(Plot, AxesMapDataToTheirBoxAndLayOutNumberedTicks) {
  Figure f(320, 200);
  auto a = f.axes({40, 20, 300, 160}, {0, 10, "time (s)", 2}, {0, 1, "α", 0.5});
  EXPECT_DOUBLE_EQ(a.px(0), 40);
  EXPECT_DOUBLE_EQ(a.px(5), 170);
  EXPECT_DOUBLE_EQ(a.py(0), 160);
  EXPECT_DOUBLE_EQ(a.py(1), 20);
  const auto xt = a.x_ticks();
  ASSERT_EQ(xt.size(), 6u);
  EXPECT_DOUBLE_EQ(xt[1].pixel, 92);
  EXPECT_EQ(xt[5].label, "10");
  const auto yt = a.y_ticks();
  ASSERT_EQ(yt.size(), 3u);
  EXPECT_DOUBLE_EQ(yt[1].pixel, 90);
  EXPECT_EQ(yt[1].label, "0.5");
  // Each x label is drawn under its tick, and nothing between two labels.
  for (const auto& t : xt) {
    const int x = static_cast<int>(t.pixel);
    EXPECT_GT(dark_pixels(f, x - 9, 163, x + 9, 178), 3) << "label " << t.label;
  }
  EXPECT_EQ(dark_pixels(f, 112, 163, 124, 178), 0);
  // Each y label left of its tick, right-aligned.
  for (const auto& t : yt) {
    const int y = static_cast<int>(t.pixel);
    EXPECT_GT(dark_pixels(f, 12, y - 6, 35, y + 6), 3) << "label " << t.label;
  }
}

TEST(Plot, UnnumberedAxesDrawNoLabels) {
  Figure f(320, 200);
  auto a = f.axes({40, 20, 300, 160}, {0, 10, "", 2}, {0, 1, "", 0.5}, "", Numbers::None);
  EXPECT_EQ(dark_pixels(f, 0, 163, 319, 199), 0);
  EXPECT_EQ(dark_pixels(f, 0, 0, 35, 199), 0);
  EXPECT_EQ(a.x_ticks().size(), 6u);
}

TEST(Plot, SeriesAreDrawnInTheirColourAtTheirDataPoints) {
  Figure f(320, 200);
  auto a = f.axes({40, 20, 300, 160}, {0, 10, "", 2}, {0, 1, "", 0.5});
  a.line({0, 10}, {0.25, 0.25}, kRed, 3);   // y = 0.25 → pixel row 125
  a.points({7.5}, {0.75}, kBlue, 4);        // (235, 55)
  a.rect(1, 0, 1.5, 0.5, kGreen);           // x 66..79, rows 90..160
  EXPECT_EQ(f.pixel(170, 125), kRed);
  EXPECT_EQ(f.pixel(235, 55), kBlue);
  EXPECT_EQ(f.pixel(72, 120), kGreen);
  EXPECT_EQ(f.pixel(170, 60), kWhite);  // nothing drawn there
  // Clipped to the box: a line beyond the data range leaves the outside white.
  a.line({0, 10}, {1.2, 1.2}, kRed, 3);
  EXPECT_EQ(f.pixel(170, 10), kWhite);
}

TEST(Plot, HeatMapsColourEachPixelAndTheColourBarIsNumbered) {
  Figure f(400, 200);
  auto a = f.axes({20, 20, 220, 170}, {0, 2, "x (m)", 0.5}, {0, 1.5, "y (m)", 0.5});
  a.heat([](double x, double) { return heat_colour(x / 2); });
  // Pixel 170's centre is x = (170.5 − 20) / 100 m.
  EXPECT_EQ(f.pixel(170, 100), heat_colour((170.5 - 20) / 100 / 2));
  EXPECT_EQ(f.pixel(30, 100), heat_colour((30.5 - 20) / 100 / 2));
  EXPECT_NE(f.pixel(170, 100), f.pixel(30, 100));
  f.colour_bar({260, 20, 276, 170}, {0, 1, "cost", 0.5}, heat_colour);
  EXPECT_EQ(f.pixel(268, 22), heat_colour(1.0 - 2.5 / 150));  // top row: near 1
  EXPECT_EQ(f.pixel(268, 168), heat_colour(1.5 / 150));       // bottom row: near 0
  for (double y : {20.0, 95.0, 170.0}) EXPECT_GT(dark_pixels(f, 282, static_cast<int>(y) - 6, 300, static_cast<int>(y) + 5), 3);
  EXPECT_EQ(heat_colour(std::nan("")), kUndefined);
}

TEST(Plot, WritesAPngOfTheSizeAskedFor) {
  Figure f(321, 123);
  const auto file = std::filesystem::temp_directory_path() / "heed_plot_test.png";
  ASSERT_TRUE(f.write_png(file).ok());
  std::ifstream in(file, std::ios::binary);
  std::array<unsigned char, 24> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  ASSERT_TRUE(in);
  EXPECT_EQ(head[1], 'P');
  EXPECT_EQ(head[2], 'N');
  EXPECT_EQ(head[3], 'G');
  auto be32 = [&](int at) {
    return (std::uint32_t{head[static_cast<std::size_t>(at)]} << 24) |
           (std::uint32_t{head[static_cast<std::size_t>(at + 1)]} << 16) |
           (std::uint32_t{head[static_cast<std::size_t>(at + 2)]} << 8) | head[static_cast<std::size_t>(at + 3)];
  };
  EXPECT_EQ(be32(16), 321u);
  EXPECT_EQ(be32(20), 123u);
  std::filesystem::remove(file);
  const auto refused = f.write_png("/nonexistent-dir/x.png");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("/nonexistent-dir/x.png"), std::string::npos) << refused.message();
}

}  // namespace
