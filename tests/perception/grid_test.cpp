// The costmap grid: trilinear lookup and the versioned, checksummed file.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

#include "heed/perception/distance.hpp"
#include "heed/perception/grid.hpp"
#include "heed/perception/grid_file.hpp"

namespace hp = heed::perception;
using Eigen::Vector3d;

namespace {

hp::Grid3 distance_grid(double resolution) {
  hp::HumanSegment h;
  h.head = {0, 0, 1.7};
  h.feet = {0, 0, 0};
  hp::Grid3 g(hp::GridSpec::centred({0, 0, 1}, 1.0, resolution));
  const auto& s = g.spec();
  for (int k = 0; k < s.size[2]; ++k)
    for (int j = 0; j < s.size[1]; ++j)
      for (int i = 0; i < s.size[0]; ++i)
        g.at(i, j, k) = static_cast<float>(hp::human_distance(h, s.node(i, j, k)));
  return g;
}

std::filesystem::path temp_file(const char* name) {
  return std::filesystem::temp_directory_path() / ("heed_grid_test_" + std::to_string(::getpid()) + name);
}

}  // namespace

TEST(Grid, LookupEqualsTheNodeValueAtGridPoints) {
  const auto g = distance_grid(0.1);
  const auto& s = g.spec();
  for (int k = 0; k < s.size[2]; k += 3)
    for (int j = 0; j < s.size[1]; j += 2)
      for (int i = 0; i < s.size[0]; ++i)
        ASSERT_NEAR(g.lookup(s.node(i, j, k), -1.0), g.at(i, j, k), 1e-6);
}

TEST(Grid, InterpolatesLinearlyBetweenNodes) {
  hp::GridSpec spec;
  spec.origin = {0, 0, 0};
  spec.resolution = 1.0;
  spec.size = {2, 2, 2};
  hp::Grid3 g(spec);
  // f = 1 + 2x + 3y + 4z is reproduced exactly by trilinear interpolation.
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) g.at(i, j, k) = static_cast<float>(1 + 2 * i + 3 * j + 4 * k);
  EXPECT_NEAR(g.lookup({0.5, 0.5, 0.5}, -1), 1 + 1 + 1.5 + 2, 1e-6);
  EXPECT_NEAR(g.lookup({0.25, 0.75, 0.1}, -1), 1 + 0.5 + 2.25 + 0.4, 1e-6);
  EXPECT_NEAR(g.lookup({1.0, 1.0, 1.0}, -1), 10.0, 1e-6);  // the upper corner is inside
}

TEST(Grid, OutsideTheBoxReturnsTheOutsideValue) {
  const auto g = distance_grid(0.1);
  EXPECT_EQ(g.lookup({5, 0, 1}, 1.0), 1.0);
  EXPECT_EQ(g.lookup({0, 0, -0.5}, 7.0), 7.0);
  EXPECT_EQ(g.lookup({std::nan(""), 0, 1}, 1.0), 1.0);
}

TEST(Grid, LookupIsWithinTolerance_OfTheExactFunctionOverRandomPoints) {
  // Distance is 1-Lipschitz, so trilinear interpolation is off by at most the cell's
  // half-diagonal where the function bends; in practice far less. Stated tolerance:
  // resolution / 2.
  const double resolution = 0.05;
  const auto g = distance_grid(resolution);
  hp::HumanSegment h;
  h.head = {0, 0, 1.7};
  h.feet = {0, 0, 0};
  const unsigned seed = 77;
  std::printf("seed %u\n", seed);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-0.99, 0.99);
  double worst = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const Vector3d p(u(random), u(random), 1.0 + u(random));
    worst = std::max(worst, std::abs(g.lookup(p, -1) - hp::human_distance(h, p)));
  }
  std::printf("worst interpolation error %.4f m at %.3f m resolution\n", worst, resolution);
  EXPECT_LT(worst, resolution / 2);
}

TEST(GridFile, RoundTripKeepsEverything) {
  const auto g = distance_grid(0.1);
  const auto file = temp_file("roundtrip.grid");
  ASSERT_TRUE(hp::write_grid_file(file, "distance", "a=1\nb=2\n", g).ok());
  hp::GridFileContents c;
  const auto r = hp::read_grid_file(file, "distance", "a=1\nb=2\n", c);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(c.kind, "distance");
  EXPECT_TRUE(c.grid.spec() == g.spec());
  ASSERT_EQ(c.grid.values().size(), g.values().size());
  for (std::size_t i = 0; i < g.values().size(); ++i) ASSERT_EQ(c.grid.values()[i], g.values()[i]);
  std::filesystem::remove(file);
}

TEST(GridFile, StaleParametersAreRefusedNamingTheParameter) {
  const auto file = temp_file("stale.grid");
  ASSERT_TRUE(hp::write_grid_file(file, "human_reach", "resolution=0.05\nw1=1\n", distance_grid(0.2)).ok());
  hp::GridFileContents c;
  const auto r = hp::read_grid_file(file, "human_reach", "resolution=0.05\nw1=2\n", c);
  EXPECT_EQ(r.status, hp::GridFileStatus::Stale);
  EXPECT_NE(r.message.find("w1=1"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("w1=2"), std::string::npos) << r.message;
  EXPECT_TRUE(c.grid.empty());
  std::filesystem::remove(file);
}

TEST(GridFile, CorruptFileIsRefused) {
  const auto file = temp_file("corrupt.grid");
  ASSERT_TRUE(hp::write_grid_file(file, "distance", "x=1\n", distance_grid(0.2)).ok());
  {
    // Flip one byte in the values.
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  hp::GridFileContents c;
  const auto r = hp::read_grid_file(file, "distance", "x=1\n", c);
  EXPECT_EQ(r.status, hp::GridFileStatus::Corrupt);
  EXPECT_NE(r.message.find("checksum"), std::string::npos) << r.message;
  std::filesystem::remove(file);
}

TEST(GridFile, TruncatedFileIsRefused) {
  const auto file = temp_file("truncated.grid");
  ASSERT_TRUE(hp::write_grid_file(file, "distance", "x=1\n", distance_grid(0.2)).ok());
  std::filesystem::resize_file(file, std::filesystem::file_size(file) / 2);
  hp::GridFileContents c;
  EXPECT_EQ(hp::read_grid_file(file, "distance", "x=1\n", c).status, hp::GridFileStatus::Corrupt);
  std::filesystem::remove(file);
}

TEST(GridFile, MissingAndWrongKindAreReported) {
  hp::GridFileContents c;
  EXPECT_EQ(hp::read_grid_file("/nonexistent/x.grid", "", "", c).status, hp::GridFileStatus::Missing);
  const auto file = temp_file("kind.grid");
  ASSERT_TRUE(hp::write_grid_file(file, "robot_reach", "", distance_grid(0.2)).ok());
  EXPECT_EQ(hp::read_grid_file(file, "human_reach", "", c).status, hp::GridFileStatus::WrongKind);
  std::filesystem::remove(file);
}
