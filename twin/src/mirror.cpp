// Side-by-side runs: the perturbed plant and the mirror twin (see mirror.hpp).
#include "heed/twin/mirror.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/twin/simulation.hpp"

namespace heed::twin {
namespace {

// A person for the separation: capsules between skeleton joints (radii in m, sized
// like the twin's body capsules: a torso, a head, arms and legs).
struct BodySegment {
  model::HumanJoint a, b;
  double radius;
};
using J = model::HumanJoint;
constexpr std::array<BodySegment, 19> kBody{{
    {J::Pelvis, J::Spine, 0.15},          {J::Spine, J::Chest, 0.15},
    {J::Chest, J::Neck, 0.12},            {J::Neck, J::Head, 0.06},
    {J::Head, J::Eyes, 0.11},             {J::LeftShoulder, J::RightShoulder, 0.07},
    {J::LeftShoulder, J::LeftElbow, 0.05}, {J::LeftElbow, J::LeftWrist, 0.045},
    {J::LeftWrist, J::LeftHand, 0.04},    {J::LeftHand, J::LeftFingertips, 0.035},
    {J::RightShoulder, J::RightElbow, 0.05}, {J::RightElbow, J::RightWrist, 0.045},
    {J::RightWrist, J::RightHand, 0.04},  {J::RightHand, J::RightFingertips, 0.035},
    {J::LeftHip, J::RightHip, 0.08},      {J::LeftHip, J::LeftKnee, 0.07},
    {J::LeftKnee, J::LeftAnkle, 0.055},   {J::RightHip, J::RightKnee, 0.07},
    {J::RightKnee, J::RightAnkle, 0.055},
}};

model::JointVector to_joints(const msg::ArmVector& q) { return geometry::to_eigen(q); }

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto index = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(index, v.size() - 1)];
}

void stats(const std::vector<double>& v, double& mean, double& p95, double& max) {
  if (v.empty()) return;
  double sum = 0;
  for (const double x : v) sum += x;
  mean = sum / static_cast<double>(v.size());
  p95 = percentile(v, 0.95);
  max = *std::max_element(v.begin(), v.end());
}

}  // namespace

// --- the perturbed plant ------------------------------------------------------------

Perturbation Perturbation::from_config(const config::Config& c) {
  Perturbation p;
  p.level = c.number("twin.perturbation.level");
  p.mass_fraction = c.number("twin.perturbation.mass_fraction");
  p.friction_nm = c.number("twin.perturbation.friction_nm");
  p.latency_s = c.number("twin.perturbation.latency_s");
  p.noise_rad = c.number("twin.perturbation.noise_rad");
  return p;
}

void Perturbation::apply(PhysicsOptions& physics) const {
  physics.link_mass_scale = mass_scale();
  physics.joint_friction = friction();
}

PlantPerturbation::PlantPerturbation(const Perturbation& p, double step_s, std::uint64_t seed)
    : latency_ns_(static_cast<std::int64_t>(std::llround(p.latency() * 1e9))),
      position_sigma_(p.noise()),
      velocity_sigma_(p.noise() / (10.0 * step_s)),
      rng_(seed) {}

void PlantPerturbation::joint_command(const msg::JointCommand& command, std::int64_t now_ns) {
  joint_.emplace_back(now_ns + latency_ns_, command);
}

void PlantPerturbation::gripper_command(msg::GripperAction action, std::int64_t now_ns) {
  gripper_.emplace_back(now_ns + latency_ns_, action);
}

void PlantPerturbation::release(std::int64_t now_ns, Simulation& sim) {
  while (!joint_.empty() && joint_.front().first <= now_ns) {
    sim.command_arm(joint_.front().second);
    joint_.pop_front();
  }
  while (!gripper_.empty() && gripper_.front().first <= now_ns) {
    sim.command_gripper(gripper_.front().second);
    gripper_.pop_front();
  }
}

void PlantPerturbation::corrupt(msg::JointState& state) {
  if (position_sigma_ <= 0) return;
  for (std::size_t i = 0; i < state.position.size(); ++i) {
    state.position[i] += position_sigma_ * normal_(rng_);
    state.velocity[i] += velocity_sigma_ * normal_(rng_);
  }
}

// --- the mirror -----------------------------------------------------------------------

MirrorOptions MirrorOptions::from_config(const config::Config& c) {
  MirrorOptions o;
  // The model: what SimulationOptions reads, without the perturbation.
  o.physics = SimulationOptions::from_config(c).physics;
  o.command_timeout_s = c.number("twin.command_timeout_s");
  o.horizon_s = c.number("twin.mirror.horizon_s");
  const std::string source = c.string("twin.mirror.source");
  if (source == "heed") o.source = MirrorSource::Heed;
  else if (source == "ros2") o.source = MirrorSource::Ros2;
  else throw std::invalid_argument("twin.mirror.source = '" + source + "': expected heed or ros2");
  return o;
}

DivergenceStats summarise(const std::vector<msg::TwinDivergence>& history) {
  DivergenceStats s;
  std::vector<double> joint, ee, separation;
  for (const auto& d : history) {
    joint.push_back(d.max_joint_error);
    ee.push_back(d.end_effector_error);
    if (d.predicted_min_separation >= 0 && d.actual_min_separation >= 0)
      separation.push_back(std::abs(d.predicted_min_separation - d.actual_min_separation));
  }
  s.windows = static_cast<int>(history.size());
  s.separation_windows = static_cast<int>(separation.size());
  stats(joint, s.joint_mean, s.joint_p95, s.joint_max);
  stats(ee, s.ee_mean, s.ee_p95, s.ee_max);
  stats(separation, s.separation_mean, s.separation_p95, s.separation_max);
  return s;
}

MirrorNode::MirrorNode(transport::Transport& transport, const model::RobotModel& robot, MirrorOptions options)
    : transport_(transport), options_(std::move(options)) {
  kinematics_ = std::make_unique<model::ArmKinematics>(robot);
  model_ = std::make_unique<PhysicsWorld>(robot, SceneSpec{}, 0, options_.physics);
  step_ns_ = static_cast<std::int64_t>(std::llround(options_.physics.step_s * 1e9));
  horizon_steps_ = std::max<std::int64_t>(1, std::llround(options_.horizon_s / options_.physics.step_s));
  options_.separation_every = std::max(1, options_.separation_every);
  history_.reserve(1024);

  if (options_.source == MirrorSource::Heed)
    joint_state_reader_ = transport_.reader<msg::JointState>([this](const msg::JointState& s) {
      reported_ = s;
      have_reported_ = true;
    });
  joint_command_reader_ =
      transport_.reader<msg::JointCommand>([this](const msg::JointCommand& c) { commands_.push_back(c); });
  gripper_command_reader_ =
      transport_.reader<msg::GripperCommand>([this](const msg::GripperCommand& c) { gripper_commands_.push_back(c); });
  if (options_.humans_from_truth) {
    truth_reader_ = transport_.reader<msg::WorldTruth>([this](const msg::WorldTruth& w) {
      humans_.erase(std::remove_if(humans_.begin(), humans_.end(),
                                   [&](const Human& h) {
                                     return std::none_of(w.humans.begin(), w.humans.end(),
                                                         [&](const msg::HumanTruth& t) { return t.id == h.id; });
                                   }),
                    humans_.end());
      for (const auto& h : w.humans) update_human(h.id, w.stamp_ns, h.joints);
    });
  } else {
    skeleton_reader_ = transport_.reader<msg::HumanSkeleton>([this](const msg::HumanSkeleton& s) {
      if (s.tracked) {
        update_human(s.id, s.stamp_ns, s.joints);
      } else {
        humans_.erase(std::remove_if(humans_.begin(), humans_.end(), [&](const Human& h) { return h.id == s.id; }),
                      humans_.end());
      }
    });
  }
  divergence_writer_ = transport_.writer<msg::TwinDivergence>();
}

MirrorNode::~MirrorNode() = default;

void MirrorNode::update_human(const std::string& id, std::int64_t stamp_ns, const std::vector<msg::HumanJoint>& joints) {
  auto it = std::find_if(humans_.begin(), humans_.end(), [&](const Human& h) { return h.id == id; });
  if (it == humans_.end()) {
    humans_.push_back(Human{id, stamp_ns, joints});
  } else {
    it->stamp_ns = stamp_ns;
    it->joints = joints;
  }
}

double MirrorNode::separation(const msg::ArmVector& q) const {
  if (humans_.empty()) return -1;
  model::ArmFrames frames;
  kinematics_->frames(to_joints(q), frames);
  std::array<Eigen::Vector3d, model::kArmDof + 2> arm;
  arm[0] = Eigen::Vector3d::Zero();
  for (int i = 0; i < model::kArmDof; ++i) arm[static_cast<std::size_t>(i) + 1] = frames.link[static_cast<std::size_t>(i)].translation();
  arm.back() = kinematics_->link_pose(frames, kinematics_->tip_link()).translation();
  double best = 1e9;
  std::array<Eigen::Vector3d, model::kHumanJointCount> points;
  std::array<bool, model::kHumanJointCount> known{};
  for (const auto& h : humans_) {
    known.fill(false);
    for (const auto& j : h.joints)
      for (int k = 0; k < model::kHumanJointCount; ++k)
        if (!known[static_cast<std::size_t>(k)] && j.name == model::name(static_cast<J>(k))) {
          points[static_cast<std::size_t>(k)] = geometry::to_eigen(j.position);
          known[static_cast<std::size_t>(k)] = true;
          break;
        }
    for (const auto& segment : kBody) {
      const auto a = static_cast<std::size_t>(segment.a), b = static_cast<std::size_t>(segment.b);
      if (!known[a] || !known[b]) continue;
      for (std::size_t i = 0; i + 1 < arm.size(); ++i) {
        const double d = geometry::closest_points_between_segments(arm[i], arm[i + 1], points[a], points[b]).distance;
        best = std::min(best, d - kArmRadius - segment.radius);
      }
    }
  }
  return best >= 1e8 ? -1.0 : std::max(0.0, best);
}

void MirrorNode::restart(const msg::JointState& state) {
  model_->set_arm_state(state.position, state.velocity);
  if (holding_) model_->set_arm_target(state.position, msg::ArmVector{});  // hold where the robot reports it
  model_ns_ = state.stamp_ns;
  window_start_ns_ = state.stamp_ns;
  window_steps_ = 0;
  predicted_separation_ = actual_separation_ = -1;
  running_ = true;
}

void MirrorNode::step_model() {
  const std::int64_t t = model_ns_;
  // The robot applies, at the step from t, the last command stamped t or earlier.
  while (!commands_.empty() && commands_.front().stamp_ns <= t) {
    active_ = commands_.front();
    active_stamp_ns_ = active_.stamp_ns;
    commands_.pop_front();
  }
  const auto timeout_ns = static_cast<std::int64_t>(std::llround(options_.command_timeout_s * 1e9));
  const bool fresh = active_stamp_ns_ >= 0 && t - active_stamp_ns_ <= timeout_ns;
  if (fresh && active_.mode == msg::JointCommandMode::Position) {
    model_->set_arm_target(active_.position, active_.velocity);
    holding_ = false;
  } else if (!holding_) {
    model_->set_arm_target(model_->joint_positions(), msg::ArmVector{});
    holding_ = true;
  }
  while (!gripper_commands_.empty() && gripper_commands_.front().stamp_ns <= t) {
    if (gripper_commands_.front().action != model_->gripper_action()) model_->set_gripper(gripper_commands_.front().action);
    gripper_commands_.pop_front();
  }
  model_->step();
  model_ns_ += step_ns_;
  ++window_steps_;
  ++model_steps_;
}

void MirrorNode::sample_separation(const msg::JointState& reported) {
  const double predicted = separation(model_->joint_positions());
  if (predicted < 0) return;
  const double actual = separation(reported.position);
  predicted_separation_ = predicted_separation_ < 0 ? predicted : std::min(predicted_separation_, predicted);
  actual_separation_ = actual_separation_ < 0 ? actual : std::min(actual_separation_, actual);
}

void MirrorNode::finish_window(const msg::JointState& reported) {
  auto& d = divergence_;
  d.stamp_ns = reported.stamp_ns;
  const msg::ArmVector q = model_->joint_positions();
  d.max_joint_error = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    d.joint_error[i] = q[i] - reported.position[i];
    d.max_joint_error = std::max(d.max_joint_error, std::abs(d.joint_error[i]));
  }
  d.end_effector_error =
      (kinematics_->tcp_pose(to_joints(q)).translation() - kinematics_->tcp_pose(to_joints(reported.position)).translation())
          .norm();
  d.predicted_min_separation = predicted_separation_;
  d.actual_min_separation = actual_separation_;
  d.horizon_s = static_cast<double>(window_steps_) * options_.physics.step_s;
  model_->link_poses(d.predicted_links);
  divergence_writer_.publish(d);
  if (options_.keep_history) {
    history_.push_back(d);
    history_.back().predicted_links.clear();
  }
}

void MirrorNode::on_clock(const msg::Clock& clock) {
  (void)clock;
  if (options_.source == MirrorSource::Heed) follow();
}

void MirrorNode::report(const msg::JointState& state) {
  reported_ = state;
  have_reported_ = true;
  follow();
}

void MirrorNode::follow() {
  if (!have_reported_) return;
  const msg::JointState& reported = reported_;
  // Skeletons that stopped coming: the person is gone.
  const auto timeout_ns = static_cast<std::int64_t>(std::llround(options_.track_timeout_s * 1e9));
  if (!options_.humans_from_truth)
    humans_.erase(std::remove_if(humans_.begin(), humans_.end(),
                                 [&](const Human& h) { return reported.stamp_ns - h.stamp_ns > timeout_ns; }),
                  humans_.end());
  if (!running_ || reported.stamp_ns < model_ns_ || reported.stamp_ns - model_ns_ > 10 * horizon_steps_ * step_ns_) {
    // First state, a reset (time went back), or a long gap: start from what is reported.
    if (running_ && reported.stamp_ns < model_ns_) {
      commands_.clear();
      gripper_commands_.clear();
      active_stamp_ns_ = -1;
    }
    restart(reported);
    return;
  }
  if (reported.stamp_ns == model_ns_) return;  // paused
  while (model_ns_ < reported.stamp_ns) step_model();
  // In lock step the model is exactly at the reported stamp here.
  if (window_steps_ % options_.separation_every == 0 || window_steps_ >= horizon_steps_) sample_separation(reported);
  if (window_steps_ >= horizon_steps_) {
    finish_window(reported);
    restart(reported);
  }
}

}  // namespace heed::twin
