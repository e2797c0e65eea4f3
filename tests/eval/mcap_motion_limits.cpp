// Reads the JointCommand stream of an MCAP recording (heed run --record F.mcap) with
// heed's MCAP reader and prints the commanded motion against the motion limits
// (config/heed.json's motion.*): one JSON object with the largest joint velocity,
// acceleration, jerk and end-effector speed ratios, each with the time it happened.
// Accelerations and jerks are finite differences of consecutive commanded velocities
// 1 ms apart (a pair across a Stop command or a gap in the stream is skipped), as the
// arm receives them; the end-effector speed is |J(q)·q̇| of each command. Written
// apart from the run observer, to check it.
//   mcap_motion_limits F.mcap [--config heed.json]      exit 1 when a ratio exceeds 1 + motion.limit_tolerance
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/message_json.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/topics.hpp"
#include "heed/mcap/mcap.hpp"

int main(int argc, char** argv) {
  using namespace heed;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s F.mcap [--config FILE]\n", argv[0]);
    return 2;
  }
  config::Config config = config::Config::load_default();
  if (argc >= 4 && std::string(argv[2]) == "--config") config = config::Config::load(argv[3]);
  const model::RobotModel robot = model::RobotModel::load_default();
  const model::ArmKinematics kinematics(robot);
  const model::JointVector v_max = robot.velocity_limits() * config.number("motion.velocity_scale");
  const double a_max = config.number("motion.acceleration_max"), j_max = config.number("motion.jerk_max");
  const double ee_max = config.number("motion.ee_speed_max");
  const double dt = config.number("clock.physics_step_s");

  mcap::Reader reader;
  if (auto s = reader.open(argv[1]); !s) {
    std::fprintf(stderr, "%s: %s\n", argv[1], s.message().c_str());
    return 2;
  }
  const std::string topic(transport::topic_info(transport::Topic::JointCommand).name);
  struct Worst {
    double ratio = 0, at_s = 0;
    void note(double r, double t) {
      if (r > ratio) {
        ratio = r;
        at_s = t;
      }
    }
  } velocity, acceleration, jerk, ee_speed;
  long commands = 0, pairs = 0, triples = 0;
  int history = 0;
  std::int64_t previous_stamp = 0;
  msg::ArmVector v1{}, v2{};
  while (auto m = reader.next()) {
    if (reader.channels().at(m->channel_id).topic != topic) continue;
    const auto c = nlohmann::json::parse(m->data).get<msg::JointCommand>();
    ++commands;
    const double t = static_cast<double>(c.stamp_ns) * 1e-9;
    if (c.mode == msg::JointCommandMode::Stop) {
      history = 0;
      continue;
    }
    if (history > 0 && std::abs(static_cast<double>(c.stamp_ns - previous_stamp) * 1e-9 - dt) > 0.5 * dt) history = 0;
    model::JointVector q, qd;
    for (int j = 0; j < model::kArmDof; ++j) {
      const auto k = static_cast<std::size_t>(j);
      q[j] = c.position[k];
      qd[j] = c.velocity[k];
      velocity.note(std::abs(c.velocity[k]) / v_max[j], t);
      if (history >= 1) acceleration.note(std::abs(c.velocity[k] - v1[k]) / dt / a_max, t);
      if (history >= 2) jerk.note(std::abs(c.velocity[k] - 2 * v1[k] + v2[k]) / (dt * dt) / j_max, t);
    }
    pairs += history >= 1;
    triples += history >= 2;
    ee_speed.note((kinematics.tcp_jacobian(q).topRows<3>() * qd).norm() / ee_max, t);
    v2 = v1;
    v1 = c.velocity;
    previous_stamp = c.stamp_ns;
    history = std::min(history + 1, 2);
  }
  const auto entry = [](const Worst& w) { return nlohmann::json{{"ratio", w.ratio}, {"at_s", w.at_s}}; };
  const nlohmann::json out{{"file", argv[1]},
                           {"joint_commands", commands},
                           {"differences", {{"first", pairs}, {"second", triples}}},
                           {"max_joint_velocity_ratio", entry(velocity)},
                           {"max_joint_acceleration_ratio", entry(acceleration)},
                           {"max_joint_jerk_ratio", entry(jerk)},
                           {"max_ee_speed_ratio", entry(ee_speed)}};
  std::printf("%s\n", out.dump(2).c_str());
  const double limit = 1.0 + config.number("motion.limit_tolerance");
  return velocity.ratio <= limit && acceleration.ratio <= limit && jerk.ratio <= limit && ee_speed.ratio <= limit ? 0
                                                                                                                   : 1;
}
