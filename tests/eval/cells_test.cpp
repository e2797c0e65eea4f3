// The cell generator of `heed eval cells` (generation only, no run): every generated
// document passes the scenario loader's check, the mix of a few hundred cells meets the
// campaign's targets, each cell's expectation follows from what was built, and the same
// (seed, index) gives the same cell. And the expect block's "order": "any", which the
// cells use, as the loader reads it and the observer judges it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/eval/cells.hpp"
#include "heed/eval/run_observer.hpp"
#include "heed/twin/scenario.hpp"
#include "../lib/test_seed.hpp"

namespace heed::eval {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct Generated {
  std::uint64_t seed = 0;
  std::vector<GeneratedCell> cells;
};

// A few hundred cells of one campaign seed, generated once for the tests below.
const Generated& cells() {
  static const Generated g = [] {
    Generated out;
    out.seed = test::seed(1, "cells generator");
    const auto robot = model::RobotModel::load_default();
    const CellGenerator generator(robot, config::Config::load_default());
    const int n = test::count(300);
    for (int i = 0; i < n; ++i) out.cells.push_back(generator.generate(out.seed, i));
    return out;
  }();
  return g;
}

std::map<std::string, int> counts(const std::vector<std::string>& tasks) {
  std::map<std::string, int> m;
  for (const auto& t : tasks) ++m[t];
  return m;
}

TEST(CellGenerator, EveryGeneratedFilePassesTheScenarioCheck) {
  const fs::path dir = fs::temp_directory_path() / ("heed-cells-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto& cell : cells().cells) {
    EXPECT_TRUE(cell.problems.empty()) << cell.name << ": " << (cell.problems.empty() ? "" : cell.problems.front());
    const fs::path file = dir / (cell.name + ".json");
    {
      std::ofstream f(file);
      f << cell.json << "\n";
    }
    const auto problems = twin::check_scenario_file(file);
    EXPECT_TRUE(problems.empty()) << file << ": " << (problems.empty() ? "" : problems.front());
    const auto loaded = twin::load_scenario(file.string());
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    ASSERT_TRUE(loaded->expect.has_value());
    EXPECT_TRUE(loaded->expect->any_order);
    EXPECT_EQ(loaded->expect->tasks, cell.expected_tasks);
  }
  fs::remove_all(dir);
}

TEST(CellGenerator, TheMixMeetsTheCampaignTargets) {
  const MixShares m = mix_of(cells().cells);
  std::printf("mix of %zu cells: 3+ objects %.3f, 2+ people %.3f, < 8 cm apart %.3f, side handover %.3f, no task %.3f, "
              "blocked basket %.3f, out of reach %.3f\n",
              m.cells, m.three_objects, m.two_people, m.close_objects, m.side_handover, m.no_task, m.blocked_basket,
              m.out_of_reach);
  EXPECT_GE(m.three_objects, 0.30);
  EXPECT_GE(m.two_people, 0.30);
  EXPECT_GE(m.close_objects, 0.20);
  EXPECT_GE(m.side_handover, 0.20);
  EXPECT_LE(m.no_task, 0.10);
  EXPECT_GT(m.no_task, 0.0);  // the robot is sometimes expected to do nothing
  EXPECT_GT(m.blocked_basket, 0.0);
}

TEST(CellGenerator, EveryIntentAppearsAndPeopleComeFromEveryQuarter) {
  std::map<Intent, int> intents;
  std::array<int, 4> quarters{};
  for (const auto& cell : cells().cells)
    for (const auto& p : cell.people) {
      ++intents[p.intent];
      const double b = std::fmod(p.bearing_rad + 2 * M_PI, 2 * M_PI);
      ++quarters[static_cast<std::size_t>(std::min(3.0, std::floor(b / (M_PI / 2))))];
    }
  for (int k = 0; k < kIntentCount; ++k) EXPECT_GT(intents[static_cast<Intent>(k)], 0) << to_string(static_cast<Intent>(k));
  for (int q = 0; q < 4; ++q) EXPECT_GT(quarters[static_cast<std::size_t>(q)], 0) << "quarter " << q;
}

// The expectation follows from the cell: a pick per reachable object, a receive per
// offer, a give per taker whose turn comes, a place for every other object held.
TEST(CellGenerator, TheExpectationFollowsFromWhatWasBuilt) {
  for (const auto& cell : cells().cells) {
    auto c = counts(cell.expected_tasks);
    int offers = 0, gives = 0;
    std::vector<int> holds;
    for (const auto& p : cell.people) {
      if (p.intent == Intent::Offer) {
        ++offers;
        EXPECT_TRUE(p.handover) << cell.name << " " << p.id;
        EXPECT_TRUE(p.visible) << cell.name << " " << p.id;
      }
      if (p.intent == Intent::Take) {
        holds.push_back(p.hold_index);
        if (p.handover) {
          ++gives;
          EXPECT_TRUE(p.visible) << cell.name << " " << p.id;
        }
      }
      if (p.intent != Intent::Offer && p.intent != Intent::Take) {
        EXPECT_FALSE(p.handover) << cell.name << " " << p.id;
      }
    }
    std::sort(holds.begin(), holds.end());
    EXPECT_EQ(std::adjacent_find(holds.begin(), holds.end()), holds.end()) << cell.name << ": two takers share a hold";
    EXPECT_EQ(c["pick"], cell.reachable_objects) << cell.name;
    EXPECT_EQ(c["receive"], offers) << cell.name;
    EXPECT_EQ(c["give"], gives) << cell.name;
    EXPECT_EQ(c["place"], cell.reachable_objects + offers - gives) << cell.name;
    if (cell.mix.out_of_reach) {
      EXPECT_EQ(cell.reachable_objects, 0) << cell.name;
      EXPECT_TRUE(cell.expected_tasks.empty()) << cell.name;
    }
    EXPECT_GE(cell.table_objects, 1) << cell.name;
    EXPECT_LE(cell.table_objects, 4) << cell.name;
    EXPECT_LE(cell.people.size(), 3u) << cell.name;
  }
}

// Objects stand on the table, apart, within the sizes asked for; the basket on the table.
TEST(CellGenerator, ObjectsStandOnTheTableApartAndWithinTheSizes) {
  for (const auto& cell : cells().cells) {
    const auto loaded = twin::parse_scenario(cell.json, cell.name);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    const auto& s = *loaded;
    ASSERT_TRUE(s.scene.table && s.scene.basket);
    const auto& table = *s.scene.table;
    for (const auto& o : s.scene.objects) {
      if (o.id.rfind("obj", 0) != 0) continue;  // offered objects and the basket's filling
      const double width = o.shape == msg::ObjectShape::Cylinder ? 2 * o.size[0] : std::max(o.size[0], o.size[1]);
      EXPECT_GE(std::min({width, o.size[2]}), 0.03 - 1e-3) << cell.name << " " << o.id;
      EXPECT_LE(std::max({width, o.size[2]}), 0.20 + 1e-3) << cell.name << " " << o.id;
      EXPECT_NEAR(o.pose.position[2], table.top.position[2] + 0.5 * o.size[2], 2e-3) << cell.name << " " << o.id;
      EXPECT_LE(std::abs(o.pose.position[0] - table.top.position[0]), 0.5 * table.size[0]) << cell.name << " " << o.id;
      EXPECT_LE(std::abs(o.pose.position[1] - table.top.position[1]), 0.5 * table.size[1]) << cell.name << " " << o.id;
    }
    if (cell.min_object_gap_m >= 0) {
      EXPECT_GE(cell.min_object_gap_m, 0.015 - 1e-3) << cell.name;
    }
    const auto& b = *s.scene.basket;
    EXPECT_LE(std::abs(b.pose.position[0] - table.top.position[0]), 0.5 * table.size[0]) << cell.name;
    EXPECT_LE(std::abs(b.pose.position[1] - table.top.position[1]), 0.5 * table.size[1]) << cell.name;
  }
}

TEST(CellGenerator, TheSameSeedAndIndexGiveTheSameCell) {
  const auto robot = model::RobotModel::load_default();
  const CellGenerator generator(robot, config::Config::load_default());
  const auto& g = cells();
  for (const int i : {0, 7, 42}) {
    if (i >= static_cast<int>(g.cells.size())) continue;
    EXPECT_EQ(generator.generate(g.seed, i).json, g.cells[static_cast<std::size_t>(i)].json);
  }
  EXPECT_NE(generator.generate(g.seed, 0).json, generator.generate(g.seed + 1, 0).json);
}

TEST(CellGenerator, OptionsThatCannotMakeACellAreRefused) {
  CellOptions o;
  o.object_count_weights = {1, 1};
  EXPECT_FALSE(o.validate().ok());
  EXPECT_NE(o.validate().message().find("object_count_weights"), std::string::npos) << o.validate().message();
  o = {};
  o.cylinder_probability = 1.5;
  EXPECT_NE(o.validate().message().find("cylinder_probability"), std::string::npos);
  o = {};
  EXPECT_TRUE(o.validate().ok()) << o.validate().message();
}

// --- "order": "any" ---------------------------------------------------------------

std::string with_order(const std::string& order) {
  json doc{{"name", "order"},
           {"duration_limit_s", 10},
           {"scene", json::object()},
           {"robot", {{"initial_posture", {0, 0.5236, 0, 1.5708, 0, 1.0472, 0}}}},
           {"expect", {{"tasks", {"pick", "give"}}, {"order", order}}}};
  return doc.dump();
}

TEST(ScenarioExpect, OrderIsSequenceByDefaultAnyOnRequestAndNothingElse) {
  auto any = twin::parse_scenario(with_order("any"), "x.json");
  ASSERT_TRUE(any.ok()) << any.message();
  EXPECT_TRUE(any->expect->any_order);
  auto seq = twin::parse_scenario(with_order("sequence"), "x.json");
  ASSERT_TRUE(seq.ok()) << seq.message();
  EXPECT_FALSE(seq->expect->any_order);
  const auto bad = twin::check_scenario(with_order("sideways"), "x.json");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad.front().find("expect.order"), std::string::npos) << bad.front();
}

// The observer fed task_done events in `order`, expecting `expected`.
bool observed_success(const std::vector<std::string>& expected, bool any_order, const std::vector<std::string>& order,
                      std::string* failure = nullptr) {
  auto bus = transport::make_bus();
  transport::InprocTransport observer_bus(bus, "observer"), controller(bus, "controller");
  Expectations e;
  e.tasks = expected;
  e.any_order = any_order;
  RunObserver observer(observer_bus, "unit", 1, e, 100.0);
  auto events = controller.writer<msg::Event>();
  std::int64_t t = 0;
  for (const auto& task : order) {
    t += 1'000'000'000;
    msg::Event ev;
    ev.stamp_ns = t;
    ev.source = "controller";
    ev.kind = "task_done";
    ev.detail = task + " x";
    events.publish(ev);
    observer_bus.poll();
    observer.on_clock(msg::Clock{t, 0});
  }
  for (int k = 0; k < 3; ++k) {
    t += 1'000'000'000;
    observer_bus.poll();
    observer.on_clock(msg::Clock{t, 0});
  }
  if (failure != nullptr) *failure = observer.failure();
  return observer.done() && observer.success();
}

TEST(ScenarioExpect, AnyOrderCountsEachTaskWhateverCameFirst) {
  const std::vector<std::string> expected{"pick", "place", "pick", "give"};
  const std::vector<std::string> done{"pick", "give", "pick", "place"};
  EXPECT_TRUE(observed_success(expected, true, done));
  EXPECT_FALSE(observed_success(expected, false, done));  // the sequence wants place second
  std::string why;
  EXPECT_FALSE(observed_success(expected, true, {"pick", "place", "pick", "place"}, &why));  // no give
  EXPECT_NE(why.find("in any order"), std::string::npos) << why;
  EXPECT_TRUE(observed_success(expected, true, {"pick", "place", "pick", "place", "pick", "give"}));
}

}  // namespace
}  // namespace heed::eval
