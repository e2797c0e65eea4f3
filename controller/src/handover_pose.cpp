// GIVE's handover pose from the human's reach (see handover_pose.hpp).
#include "heed/controller/handover_pose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "heed/core/geometry.hpp"
#include "heed/perception/human_view.hpp"
#include "heed/perception/visibility.hpp"

namespace heed::controller {

using geometry::to_eigen;

HandoverPlanner::HandoverPlanner(const model::RobotModel& robot, const model::ArmKinematics& kinematics,
                                 SeparationMonitor monitor, HandoverParameters parameters,
                                 const model::HumanModel& human, std::shared_ptr<const perception::Costmaps> costmaps)
    : kinematics_(kinematics),
      monitor_(monitor),
      p_(parameters),
      body_(human.dimensions()),
      costmaps_(std::move(costmaps)),
      distance_(std::make_unique<perception::BodyDistance>(robot, kinematics)) {}

HandoverPlanner::~HandoverPlanner() = default;

int HandoverPlanner::chosen_hand(const msg::HumanFacts& human, int preferred) {
  if (preferred == 0 || preferred == 1) return preferred;
  return human.hands[1].reach_cost <= human.hands[0].reach_cost ? 1 : 0;
}

double HandoverPlanner::protective_distance() const {
  SeparationInput still;  // a still person, a stopped arm
  still.human_speed_toward = 0.0;
  still.robot_speed_full = 0.0;
  still.alpha_s = 0.0;
  return monitor_.protective_distance(still, 0.0);
}

double HandoverPlanner::reach_cost(const msg::HumanFacts& human, int hand, const Eigen::Vector3d& p) const {
  perception::HumanView view;
  perception::view_from_facts(human, view);
  return reach_cost_at(view.shoulders[static_cast<std::size_t>(hand)], view.hands[static_cast<std::size_t>(hand)], hand, p);
}

double HandoverPlanner::reach_cost_at(const perception::ShoulderFrame& shoulder, const Eigen::Vector3d& hand_now,
                                      int hand, const Eigen::Vector3d& p) const {
  if (costmaps_) return costmaps_->human_reach_cost(shoulder, hand, p);
  // The stand-in: the hand's displacement from where it is, as a share of the arm's
  // length (out of the arm's reach: 1).
  const double arm = body_.upper_arm + body_.forearm + body_.grasp;
  if ((p - shoulder.shoulder).norm() > arm) return 1.0;
  return std::min(1.0, (p - hand_now).norm() / arm);
}

std::vector<HandoverPlanner::Scored> HandoverPlanner::scored_points(const msg::HumanFacts& human, int hand) const {
  std::vector<Scored> scored;
  if ((hand != 0 && hand != 1) || !(p_.grid_step_m > 0.0)) return scored;
  perception::HumanView view;
  perception::view_from_facts(human, view);
  const perception::ShoulderFrame& frame = view.shoulders[static_cast<std::size_t>(hand)];
  const Eigen::Vector3d shoulder = frame.shoulder;
  const double arm = body_.upper_arm + body_.forearm + body_.grasp;
  // The grid's forward axis points from the shoulder toward the robot's base: the
  // points lie between the person and the robot whichever way the person faces.
  Eigen::Vector3d toward(-shoulder.x(), -shoulder.y(), 0.0);
  toward = toward.norm() > 1e-9 ? toward.normalized() : Eigen::Vector3d(-1, 0, 0);
  const Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(toward);
  const int n = static_cast<int>(std::floor(arm / p_.grid_step_m));
  for (int f = 1; f <= n; ++f)
    for (int l = -n; l <= n; ++l)
      for (int u = -n; u <= n; ++u) {
        const Eigen::Vector3d p = shoulder + toward * (f * p_.grid_step_m) + lateral * (l * p_.grid_step_m) +
                                  Eigen::Vector3d::UnitZ() * (u * p_.grid_step_m);
        if ((p - shoulder).norm() > arm) continue;
        if (p.head<2>().norm() > p_.robot_reach_m) continue;
        const double reach = reach_cost_at(frame, view.hands[static_cast<std::size_t>(hand)], hand, p);
        if (!(reach < p_.reach_threshold)) continue;
        // The person sees what they take: kept within their view (c_visib < K_vis).
        const double visibility = perception::visibility_cost(view.eyes, view.gaze, p);
        if (!(visibility < p_.visibility_threshold)) continue;
        const int other = 1 - hand;
        const double other_reach = reach_cost_at(view.shoulders[static_cast<std::size_t>(other)],
                                                 view.hands[static_cast<std::size_t>(other)], other, p);
        scored.push_back({p, reach, std::floor(reach / std::max(1e-6, p_.reach_band)), other_reach});
      }
  std::stable_sort(scored.begin(), scored.end(), [](const Scored& a, const Scored& b) {
    return a.band != b.band ? a.band < b.band : a.other_reach < b.other_reach;
  });
  return scored;
}

std::optional<Eigen::Vector3d> HandoverPlanner::point(const msg::HumanFacts& human, int hand) const {
  const auto scored = scored_points(human, hand);
  if (scored.empty()) return std::nullopt;
  return scored.front().point;
}

std::vector<HandoverCandidate> HandoverPlanner::give(const msg::HumanFacts& human, int hand,
                                                     const msg::ObjectFacts& object,
                                                     const Eigen::Isometry3d& object_in_tcp,
                                                     const model::JointVector& seed) {
  std::vector<HandoverCandidate> out;
  const auto scored = scored_points(human, hand);
  if (scored.empty()) return out;
  perception::HumanView view;
  perception::view_from_facts(human, view);
  const double protective = protective_distance();
  const Eigen::Isometry3d held_pose = kinematics_.tcp_pose(seed) * object_in_tcp;
  perception::HeldObject held;
  held.shape = static_cast<msg::ObjectShape>(object.shape);
  held.size = to_eigen(object.size);
  model::IkOptions options;
  options.position_tolerance = 1e-3;
  options.orientation_tolerance = 1e-2;
  // The object's bounding sphere about its centre: a point where the sphere is too
  // near the body cannot pass the test of the whole configuration.
  const Eigen::Vector3d size = to_eigen(object.size);
  const double radius = held.shape == msg::ObjectShape::Cylinder ? std::hypot(size.x(), 0.5 * size.z()) : 0.5 * size.norm();
  const double needed = protective + p_.clearance_m;
  for (const Scored& s : scored) {
    if (static_cast<int>(out.size()) >= p_.candidates) break;
    double nearest = 1e9;
    for (const auto& part : view.body)
      nearest = std::min(nearest, geometry::point_segment_distance(s.point, part.a, part.b) - part.radius - radius);
    if (nearest < needed) continue;
    // The object as it is held now, moved to the point.
    Eigen::Isometry3d at = held_pose;
    at.translation() = s.point;
    const Eigen::Isometry3d tcp = at * object_in_tcp.inverse();
    const auto ik = kinematics_.solve_pose(tcp, seed, options);
    if (!ik.converged) continue;
    held.pose = at;
    const double separation = distance_->distance(ik.q, view.body, &held).distance;
    if (separation < needed) continue;
    out.push_back({s.point, tcp, ik.q, s.reach, separation, protective});
  }
  return out;
}

}  // namespace heed::controller
