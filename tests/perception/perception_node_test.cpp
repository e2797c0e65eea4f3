// PerceptionNode over the in-process transport, driven by a scripted WorldTruth:
// what it publishes, at what rates, and velocities estimated from the noisy stream.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "heed/core/config.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/perception/perception_node.hpp"

namespace hp = heed::perception;
namespace msg = heed::msg;
namespace tr = heed::transport;

namespace {

std::shared_ptr<const hp::Costmaps> coarse_costmaps() {
  static std::shared_ptr<const hp::Costmaps> maps = [] {
    auto c = heed::config::Config::load_default();
    EXPECT_TRUE(c.set("costmap.grid.resolution_m=0.2").ok());
    EXPECT_TRUE(c.set("costmap.grid.cache_dir=" + (std::filesystem::temp_directory_path() / "heed_node_test").string()).ok());
    hp::LoadOptions o;
    o.write_files = false;
    auto loaded = hp::Costmaps::load(c, o);
    EXPECT_TRUE(loaded.costmaps) << loaded.message;
    return std::shared_ptr<const hp::Costmaps>(std::move(loaded.costmaps));
  }();
  return maps;
}

// A human walking along y at `speed` in front of the robot, holding a cup in the
// right hand; a basket; the robot at rest with the gripper open.
msg::WorldTruth scripted_world(std::int64_t t_ns, double speed, double x0 = 1.6, double y0 = -1.0) {
  const double t = static_cast<double>(t_ns) * 1e-9;
  static const heed::model::HumanModel human;
  const Eigen::Vector3d ground(x0, y0 + speed * t, 0.0);
  const auto frames = human.compute(human.rest_posture(ground, M_PI));  // facing the robot
  msg::WorldTruth w;
  w.stamp_ns = t_ns;
  msg::HumanTruth h;
  h.id = "alice";
  h.pelvis.position = heed::geometry::to_msg(frames[heed::model::HumanJoint::Pelvis]);
  h.pelvis_velocity = {9, 9, 9};  // nonsense: perception must not read it
  h.head = heed::geometry::to_msg(frames[heed::model::HumanJoint::Head]);
  h.gaze = heed::geometry::to_msg(frames.gaze);
  h.hands = {heed::geometry::to_msg(frames.hand(heed::model::Side::Left)),
             heed::geometry::to_msg(frames.hand(heed::model::Side::Right))};
  h.hand_velocity = {msg::Vec3{9, 9, 9}, msg::Vec3{9, 9, 9}};
  h.hand_holding = {"", "cup"};
  h.joints = heed::model::HumanModel::joints_message(frames);
  w.humans.push_back(h);
  msg::ObjectTruth cup;
  cup.id = "cup";
  cup.pose.position = h.hands[1];
  cup.velocity = {9, 9, 9};
  cup.holder = "alice/right";
  w.objects.push_back(cup);
  msg::ObjectTruth box;
  box.id = "box";
  box.pose.position = {0.5, 0.3, 0.05};
  w.objects.push_back(box);
  msg::FixtureTruth basket;
  basket.id = "basket";
  basket.kind = "basket";
  basket.pose.position = {0.3, -0.5, 0.0};
  basket.size = {0.3, 0.3, 0.2};
  w.fixtures.push_back(basket);
  msg::FixtureTruth table;
  table.id = "table";
  table.kind = "table";
  table.pose.position = {0.55, 0.0, -0.36};
  table.size = {0.7, 1.2, 0.72};
  w.fixtures.push_back(table);
  return w;
}

struct Harness {
  std::shared_ptr<tr::Bus> bus = tr::make_bus();
  tr::InprocTransport twin{bus, "twin"};
  tr::InprocTransport perception{bus, "perception"};
  tr::InprocTransport observer{bus, "observer"};
  tr::Writer<msg::WorldTruth> truth = twin.writer<msg::WorldTruth>();
  tr::Writer<msg::JointState> joints = twin.writer<msg::JointState>();
  std::vector<msg::HumanSkeleton> skeletons;
  std::vector<msg::ObjectPose> poses;
  std::vector<msg::SpatialFacts> facts;
  std::vector<msg::SafetyScan> scans;
  tr::Reader<msg::HumanSkeleton> r1 = observer.reader<msg::HumanSkeleton>([this](const msg::HumanSkeleton& s) { skeletons.push_back(s); });
  tr::Reader<msg::ObjectPose> r2 = observer.reader<msg::ObjectPose>([this](const msg::ObjectPose& p) { poses.push_back(p); });
  tr::Reader<msg::SpatialFacts> r3 = observer.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& f) { facts.push_back(f); });
  tr::Reader<msg::SafetyScan> r4 = observer.reader<msg::SafetyScan>([this](const msg::SafetyScan& s) { scans.push_back(s); });
  std::unique_ptr<hp::PerceptionNode> node;

  explicit Harness(std::uint64_t seed) {
    auto options = hp::PerceptionNodeOptions::from_config(heed::config::Config::load_default());
    options.seed = seed;
    node = std::make_unique<hp::PerceptionNode>(perception, options, coarse_costmaps());
  }

  // 1 ms steps: the twin publishes truth every 10 ms and joints every step.
  void run(double seconds, double speed, double x0 = 1.6, double y0 = -1.0) {
    msg::JointState js;
    js.position = heed::geometry::to_msg(coarse_costmaps()->kinematics().rest_posture());
    js.gripper_opening = 0.08;
    for (std::int64_t step = 0; step <= static_cast<std::int64_t>(seconds * 1000); ++step) {
      const std::int64_t t = step * 1'000'000;
      if (step % 10 == 0) truth.publish(scripted_world(t, speed, x0, y0));
      js.stamp_ns = t;
      joints.publish(js);
      perception.poll();
      msg::Clock clock;
      clock.stamp_ns = t;
      clock.step = step;
      node->on_clock(clock);
      observer.poll();
    }
  }
};

}  // namespace

TEST(PerceptionNode, PublishesSkeletonsObjectsAndFactsAtTheirRates) {
  const std::uint64_t seed = 7;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  Harness h(seed);
  h.run(4.0, 0.5);
  // 4 s: skeleton 30 Hz less 2 % dropouts; two objects at 15 Hz less 2 %; facts 30 Hz.
  std::printf("skeletons %zu, object poses %zu, facts %zu\n", h.skeletons.size(), h.poses.size(), h.facts.size());
  EXPECT_NEAR(static_cast<double>(h.skeletons.size()), 120 * 0.98, 8);
  EXPECT_NEAR(static_cast<double>(h.poses.size()), 2 * 60 * 0.98, 8);
  EXPECT_NEAR(static_cast<double>(h.facts.size()), 120, 2);
  const msg::SpatialFacts& f = h.facts.back();
  ASSERT_EQ(f.humans.size(), 1u);
  ASSERT_EQ(f.objects.size(), 2u);
  ASSERT_EQ(f.targets.size(), 1u);  // the basket, not the table
  EXPECT_EQ(f.targets[0].id, "basket");
  EXPECT_EQ(f.gripper, msg::GripperState::Open);
  const msg::HumanFacts& human = f.humans[0];
  EXPECT_TRUE(human.tracked);
  const double y = -1.0 + 0.5 * 4.0;
  EXPECT_NEAR(human.distance_robot_pelvis, std::hypot(1.6, y), 0.05);
  EXPECT_GT(human.distance_human_robot, 0.2);
  EXPECT_LT(human.distance_human_robot, human.distance_robot_pelvis);
  // Facing the robot: the end effector is in view.
  EXPECT_LT(human.visibility_of_robot, 0.5);
  EXPECT_EQ(human.hands[1].holding, "cup");
  EXPECT_EQ(human.hands[0].holding, "");
  for (const auto& o : f.objects)
    if (o.id == "cup") {
      EXPECT_EQ(o.holder, "alice/right");
    }
}

TEST(PerceptionNode, EstimatesVelocitiesFromTheNoisyStreamNotTheTruth) {
  const std::uint64_t seed = 8;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  Harness h(seed);
  h.run(3.5, 1.0);  // stays inside the field of view (y up to 2.5 m)
  double sum2 = 0.0;
  int n = 0;
  for (const auto& f : h.facts) {
    if (f.stamp_ns < 1'500'000'000) continue;
    const auto& v = f.humans.at(0).pelvis_velocity;
    sum2 += v[0] * v[0] + (v[1] - 1.0) * (v[1] - 1.0) + v[2] * v[2];
    ++n;
    // The cup moves with the hand.
    for (const auto& o : f.objects)
      if (o.id == "cup") {
        EXPECT_NEAR(o.velocity[1], 1.0, 0.35);
      }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("pelvis velocity rms error %.3f m/s over %d updates\n", rms, n);
  EXPECT_LT(rms, 0.15);
  // The latency is compensated: the published pelvis is where the human is now.
  const auto& last = h.facts.back();
  const double t = static_cast<double>(last.stamp_ns) * 1e-9;
  EXPECT_NEAR(last.humans[0].pelvis[1], -1.0 + t, 0.05);
}

TEST(PerceptionNode, SameSeedSameFacts) {
  Harness a(3), b(3);
  a.run(1.0, 0.8);
  b.run(1.0, 0.8);
  ASSERT_EQ(a.facts.size(), b.facts.size());
  for (std::size_t i = 0; i < a.facts.size(); ++i) {
    ASSERT_EQ(a.facts[i].humans.size(), b.facts[i].humans.size());
    if (a.facts[i].humans.empty()) continue;
    ASSERT_EQ(a.facts[i].humans[0].pelvis, b.facts[i].humans[0].pelvis);
  }
}

TEST(PerceptionNode, HumanOutOfViewIsNotTracked) {
  Harness h(4);
  // Walk far to the side: out of the tracker's 120° field of view.
  h.run(2.0, 4.0);
  ASSERT_FALSE(h.facts.empty());
  EXPECT_FALSE(h.facts.back().humans.at(0).tracked);
  EXPECT_FALSE(h.skeletons.back().tracked);
}

TEST(PerceptionNode, APersonNeverMeasuredIsInNoFacts) {
  Harness h(5);
  // Standing 3 m to the robot's side: outside the tracker's 120° field of view.
  h.run(2.0, 0.0, 0.4, 3.0);
  ASSERT_FALSE(h.facts.empty());
  ASSERT_FALSE(h.skeletons.empty());
  for (const auto& s : h.skeletons) EXPECT_FALSE(s.tracked);  // the tracker reports them lost
  for (const auto& f : h.facts) EXPECT_TRUE(f.humans.empty()) << "at " << f.stamp_ns;
}

TEST(PerceptionNode, APersonLostKeepsTheLastMeasuredPelvisAndItsTime) {
  Harness h(4);
  // From (1.6, -1) along +y at 4 m/s: the tracker (at (-0.5, 0), 120°) loses them where
  // the line x = 1.6 leaves its cone, y = 2.1·tan 60° ≈ 3.64, at t ≈ 1.16 s.
  h.run(2.5, 4.0);
  const double y_exit = 2.1 * std::tan(M_PI / 3), t_exit = (y_exit + 1.0) / 4.0;
  const auto& last = h.facts.back();
  ASSERT_EQ(last.humans.size(), 1u);
  const auto& lost = last.humans[0];
  EXPECT_FALSE(lost.tracked);
  const double last_seen = static_cast<double>(lost.last_seen_ns) * 1e-9;
  std::printf("lost at y = %.2f m, t = %.3f s (the cone's edge: %.2f m, %.3f s)\n", lost.pelvis[1], last_seen, y_exit,
              t_exit);
  // The last frame in view (30 Hz; a frame may drop out): within three frames of the
  // exit, and the pelvis where the walk had brought it then.
  EXPECT_LE(last_seen, t_exit);
  EXPECT_GE(last_seen, t_exit - 3.0 / 30.0);
  EXPECT_NEAR(lost.pelvis[1], -1.0 + 4.0 * last_seen, 0.1);
  EXPECT_NEAR(lost.pelvis[0], 1.6, 0.1);
  EXPECT_DOUBLE_EQ(lost.pelvis_velocity[0], 0.0);
  // While tracked, last_seen_ns follows the measurements (the tracker's latency behind).
  for (const auto& f : h.facts) {
    if (f.humans.empty() || !f.humans[0].tracked) continue;
    EXPECT_LE(f.humans[0].last_seen_ns, f.stamp_ns);
    EXPECT_GE(f.humans[0].last_seen_ns, f.stamp_ns - 200'000'000);
  }
}

TEST(PerceptionNode, PublishesTheCellMapsFixturesAndTheSafetyScan) {
  Harness h(6);
  h.run(2.0, 0.0);
  const auto& f = h.facts.back();
  ASSERT_EQ(f.fixtures.size(), 2u);
  EXPECT_EQ(f.fixtures[0].id, "basket");
  EXPECT_EQ(f.fixtures[0].kind, "basket");
  EXPECT_EQ(f.fixtures[0].size, (msg::Vec3{0.3, 0.3, 0.2}));
  EXPECT_EQ(f.fixtures[1].kind, "table");
  EXPECT_EQ(f.fixtures[1].size, (msg::Vec3{0.7, 1.2, 0.72}));
  // The scanner at 25 Hz, the latency's first frames not yet out; the table's face
  // is 0.2 m ahead of it.
  const auto options = hp::SafetyScannerOptions::from_config(heed::config::Config::load_default());
  EXPECT_NEAR(static_cast<double>(h.scans.size()), 2.0 * options.rate_hz, 2.0);
  const auto& scan = h.scans.back();
  const auto ahead = static_cast<std::size_t>(std::lround(-scan.angle_min / scan.angle_increment));
  EXPECT_NEAR(scan.ranges[ahead], 0.2 - options.position.x(), 3 * options.noise_m + 1e-9);
}
