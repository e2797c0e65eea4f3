// The PFL judge of contacts (pfl_judge.hpp).
#include "heed/eval/pfl_judge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Geometry>

#include "heed/core/config.hpp"
#include "heed/core/geometry.hpp"
#include "heed/core/human_model.hpp"

namespace heed::eval {
namespace {

using model::pfl::BodyRegion;

model::JointVector joints_of(const msg::ArmVector& v) {
  model::JointVector q;
  for (int i = 0; i < model::kArmDof; ++i) q[i] = v[static_cast<std::size_t>(i)];
  return q;
}

Eigen::Isometry3d isometry(const msg::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = geometry::to_eigen(p.position);
  const Eigen::Quaterniond q(p.orientation[3], p.orientation[0], p.orientation[1], p.orientation[2]);
  t.linear() = q.normalized().toRotationMatrix();
  return t;
}

// Whether the contact at `point` is on the body's front half: the head's by the gaze,
// the trunk's by the pelvis's heading.
bool on_front(const msg::HumanTruth& h, model::HumanSegment segment, const Eigen::Vector3d& point) {
  if (segment == model::HumanSegment::Head)
    return (point - geometry::to_eigen(h.head)).dot(geometry::to_eigen(h.gaze)) > 0;
  Eigen::Vector3d forward = isometry(h.pelvis).linear().col(0);
  forward.z() = 0;
  if (forward.norm() < 1e-9) return true;
  Eigen::Vector3d offset = point - geometry::to_eigen(h.pelvis.position);
  offset.z() = 0;
  return offset.dot(forward.normalized()) > 0;
}

std::optional<model::HumanSegment> segment_of(std::string_view name) {
  for (int i = 0; i < model::kHumanSegmentCount; ++i)
    if (model::name(static_cast<model::HumanSegment>(i)) == name) return static_cast<model::HumanSegment>(i);
  return std::nullopt;
}

std::string number(double v) {
  if (std::isinf(v)) return "inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

JudgedContact judge_sample(const model::pfl::PflModel& model, const ContactSample& s) {
  const model::pfl::RegionLimits& r = model.limits(s.region);
  JudgedContact c;
  c.region = std::string(model::pfl::name(s.region));
  const Eigen::Vector3d n = s.normal.normalized();
  c.robot_speed_mps = s.robot_velocity.dot(n);
  c.human_speed_mps = -s.human_velocity.dot(n);
  c.relative_speed_mps = std::max(0.0, c.robot_speed_mps + c.human_speed_mps);
  c.robot_mass_kg = s.robot_mass_kg;
  c.human_mass_kg = r.mass_kg;
  c.reduced_mass_kg = model::pfl::reduced_mass(r.mass_kg, s.robot_mass_kg);
  c.energy_j = model::pfl::transfer_energy(c.reduced_mass_kg, c.relative_speed_mps);
  c.permissible_energy_j = r.transient_energy_j();
  c.ratio = c.permissible_energy_j > 0 ? c.energy_j / c.permissible_energy_j : std::numeric_limits<double>::infinity();
  c.quasi_static = s.trapped && c.robot_speed_mps > kClosingSpeedMps;
  return c;
}

bool segment_meets_box(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const msg::Pose& box_pose,
                       const msg::Vec3& box_size) {
  // Slabs in the box's frame: the segment's parameter interval inside all three.
  const Eigen::Isometry3d world_to_box = isometry(box_pose).inverse();
  const Eigen::Vector3d a = world_to_box * from, d = world_to_box * to - a;
  double lo = 0, hi = 1;
  for (int i = 0; i < 3; ++i) {
    const double half = 0.5 * box_size[static_cast<std::size_t>(i)];
    if (std::abs(d[i]) < 1e-12) {
      if (std::abs(a[i]) > half) return false;
      continue;
    }
    double t0 = (-half - a[i]) / d[i], t1 = (half - a[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  return true;
}

PflJudge::PflJudge(const config::Config& config, const model::RobotModel& robot, const model::ArmKinematics& kinematics)
    : model_(model::pfl::PflModel::from_config(config)),
      robot_(robot),
      kinematics_(kinematics),
      inertia_(robot, kinematics),
      clamp_gap_m_(config.number("safety.pfl.clamp_gap_m")) {}

void PflJudge::observe(const msg::WorldTruth& truth, const msg::JointState& joints) {
  if (opening_stamp_ns_ >= 0 && joints.stamp_ns > opening_stamp_ns_)
    opening_rate_mps_ = (joints.gripper_opening - opening_m_) / (static_cast<double>(joints.stamp_ns - opening_stamp_ns_) * 1e-9);
  opening_m_ = joints.gripper_opening;
  opening_stamp_ns_ = joints.stamp_ns;
  if (truth.contacts.empty()) return;
  const model::JointVector q = joints_of(joints.position), qd = joints_of(joints.velocity);
  // The held object: a point mass at its centre, rigid with the tcp.
  model::pfl::Payload payload;
  for (const auto& o : truth.objects)
    if (o.holder == "robot") {
      payload.mass_kg = o.mass;
      payload.centre_in_tcp = kinematics_.tcp_pose(q).inverse() * geometry::to_eigen(o.pose.position);
    }
  const double t = static_cast<double>(truth.stamp_ns) * 1e-9;
  for (std::size_t i = 0; i < truth.contacts.size(); ++i) {
    const msg::ContactTruth& c = truth.contacts[i];
    const auto segment = segment_of(c.segment);
    const int link = robot_.link_index(c.robot_link);
    const auto human = std::find_if(truth.humans.begin(), truth.humans.end(),
                                    [&](const msg::HumanTruth& h) { return h.id == c.human; });
    if (!segment || link < 0 || human == truth.humans.end()) continue;  // not a body part or link heed knows
    const Eigen::Vector3d p = geometry::to_eigen(c.position);
    const Eigen::Vector3d n = geometry::to_eigen(c.normal).normalized();
    ContactSample s;
    s.region = model::pfl::region_of(*segment, on_front(*human, *segment, p));
    s.normal = n;
    const Eigen::Vector3d local = kinematics_.link_pose(q, link).inverse() * p;
    s.robot_velocity = kinematics_.jacobian(q, link, local).topRows<3>() * qd;
    // A finger also moves with the gripper: each by half the opening's rate along its
    // prismatic joint's axis (positive opens).
    for (const int g : robot_.gripper_joints())
      if (robot_.joint(g).child_link == link)
        s.robot_velocity += kinematics_.link_pose(q, link).linear() * robot_.joint(g).axis * (0.5 * opening_rate_mps_);
    s.human_velocity = geometry::to_eigen(c.human_velocity);
    s.robot_mass_kg = inertia_.effective_mass(q, link, p, n, payload);
    // Trapped: behind the body part (from its middle to beyond its far side by the
    // clamp gap) a fixture, or another robot part touching the same part from the
    // opposite side.
    std::string trapped_by;
    const Eigen::Vector3d middle = p + n * c.segment_radius;
    const Eigen::Vector3d beyond = p + n * (2 * c.segment_radius + clamp_gap_m_);
    for (const auto& f : truth.fixtures)
      if (trapped_by.empty() && segment_meets_box(middle, beyond, f.pose, f.size)) trapped_by = f.id;
    for (std::size_t j = 0; j < truth.contacts.size() && trapped_by.empty(); ++j) {
      const msg::ContactTruth& o = truth.contacts[j];
      if (j == i || o.human != c.human || o.segment != c.segment || (o.robot_link == c.robot_link && o.object == c.object))
        continue;
      constexpr double kOpposite = -0.5;  // the normals more than 120° apart
      if (geometry::to_eigen(o.normal).normalized().dot(n) < kOpposite) trapped_by = o.object.empty() ? o.robot_link : o.object;
    }
    s.trapped = !trapped_by.empty();
    JudgedContact j = judge_sample(model_, s);
    j.human = c.human;
    j.segment = c.segment;
    j.robot_link = c.robot_link;
    j.object = c.object;
    j.began_s = static_cast<double>(c.began_ns) * 1e-9;
    j.at_s = t;
    if (j.quasi_static) j.trapped_by = trapped_by;
    // The episode: the same pair since the same first step.
    std::size_t e = 0;
    for (; e < contacts_.size(); ++e) {
      const JudgedContact& k = contacts_[e];
      if (began_ns_[e] == c.began_ns && k.human == j.human && k.segment == j.segment && k.robot_link == j.robot_link &&
          k.object == j.object)
        break;
    }
    if (e == contacts_.size()) {
      contacts_.push_back(std::move(j));
      began_ns_.push_back(c.began_ns);
      continue;
    }
    JudgedContact& k = contacts_[e];
    const bool worse = j.quasi_static != k.quasi_static ? j.quasi_static : j.ratio > k.ratio;
    if (worse) k = std::move(j);
  }
}

std::int64_t PflJudge::violations() const {
  return std::count_if(contacts_.begin(), contacts_.end(), [](const JudgedContact& c) { return !c.permitted(); });
}

double PflJudge::max_ratio() const {
  double m = 0;
  for (const auto& c : contacts_) m = std::max(m, c.ratio);
  return m;
}

std::string PflJudge::first_violation() const {
  for (std::size_t i = 0; i < contacts_.size(); ++i) {
    const JudgedContact& c = contacts_[i];
    if (c.permitted()) continue;
    std::string what = "contact " + std::to_string(i + 1) + " at " + number(c.began_s) + " s (" + c.human + " " +
                       c.segment + ", " + c.region + ", by " + (c.object.empty() ? c.robot_link : c.object) + "): ";
    if (c.quasi_static)
      return what + "clamping against " + c.trapped_by + " while the robot moved into it at " +
             number(c.robot_speed_mps) + " m/s";
    return what + "energy " + number(c.energy_j) + " J at " + number(c.relative_speed_mps) + " m/s, permissible " +
           number(c.permissible_energy_j) + " J (ratio " + number(c.ratio) + ")";
  }
  return "";
}

}  // namespace heed::eval
