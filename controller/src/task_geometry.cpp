#include "heed/controller/task_geometry.hpp"

#include <algorithm>
#include <cmath>

#include "heed/core/geometry.hpp"

namespace heed::controller {

using geometry::to_eigen;

Eigen::Isometry3d facing(const Eigen::Vector3d& position, const Eigen::Vector3d& approach) {
  const Eigen::Vector3d z = approach.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(z);
  y = y.norm() > 1e-6 ? y.normalized() : Eigen::Vector3d::UnitY();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = y.cross(z);
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

Eigen::Isometry3d top_down(const Eigen::Vector3d& position, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = position;
  return pose;
}

double half_height(const msg::ObjectFacts& object) {
  const Eigen::Matrix3d r = geometry::to_eigen(object.pose.orientation).toRotationMatrix();
  const Eigen::Vector3d size = to_eigen(object.size);
  if (static_cast<msg::ObjectShape>(object.shape) == msg::ObjectShape::Cylinder) {
    const double az = std::abs(r(2, 2));
    return az * 0.5 * size.z() + std::sqrt(std::max(0.0, 1.0 - az * az)) * size.x();
  }
  double half = 0.0;
  for (int k = 0; k < 3; ++k) half += 0.5 * std::abs(r(2, k)) * size[k];
  return half;
}

Eigen::Vector3d grasp_point(const msg::ObjectFacts& object, const TaskParameters& p) {
  const double half = half_height(object);
  return to_eigen(object.pose.position) + Eigen::Vector3d(0, 0, half - std::min(half, p.grasp_depth_m));
}

Eigen::Vector3d toward_robot(const Eigen::Vector3d& pelvis) {
  Eigen::Vector3d toward(-pelvis.x(), -pelvis.y(), 0.0);
  return toward.norm() > 1e-6 ? toward.normalized() : Eigen::Vector3d(-1, 0, 0);
}

std::optional<ReceivePose> receive_pose(const msg::ObjectFacts& object, const msg::HumanFacts& human,
                                        const TaskParameters& p, const model::HumanDimensions& body, double hand_radius,
                                        double protective_m, const model::ArmKinematics& kinematics,
                                        const model::JointVector& q_command) {
  const Eigen::Vector3d pelvis = to_eigen(human.pelvis);
  const Eigen::Vector3d centre = to_eigen(object.pose.position);
  const Eigen::Vector3d grasp = grasp_point(object, p);
  int k = human.hands[0].holding == object.id ? 0 : human.hands[1].holding == object.id ? 1 : -1;
  if (k < 0)
    k = (to_eigen(human.hands[0].position) - centre).norm() < (to_eigen(human.hands[1].position) - centre).norm() ? 0
                                                                                                                 : 1;
  const Eigen::Vector3d hand = to_eigen(human.hands[static_cast<std::size_t>(k)].position);
  const Eigen::Vector3d toward = toward_robot(pelvis);  // from the person toward the robot
  const Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(toward);
  const double hand_side = (hand - pelvis).dot(lateral) >= 0 ? 1.0 : -1.0;
  const Eigen::Vector3d shoulder = pelvis +
                                   Eigen::Vector3d(0, 0, body.spine_offset + body.chest_offset + body.shoulder_above_chest) +
                                   lateral * hand_side * body.shoulder_half_width;
  const double arm_reach = body.upper_arm + body.forearm + body.grasp;
  // The hand as a capsule from the grasp point in the palm to the fingertips,
  // pointing away from the shoulder.
  const Eigen::Vector3d fingertips = hand + (hand - shoulder).normalized() * (body.hand - body.grasp);
  const auto to_hand = [&](const Eigen::Vector3d& point) {
    const Eigen::Vector3d ab = fingertips - hand;
    const double t = std::clamp((point - hand).dot(ab) / std::max(1e-9, ab.squaredNorm()), 0.0, 1.0);
    return (point - (hand + t * ab)).norm() - hand_radius - p.receive_gripper_half_width_m;
  };
  const double side_offset = (centre - pelvis).dot(lateral);
  model::IkOptions options;
  options.position_tolerance = 1e-3;
  options.orientation_tolerance = 1e-2;
  const double pitches[] = {0.0, p.receive_pitch_rad};
  for (const double up : kReceiveUp)
    for (const double forward : kReceiveForward)
      for (const double pitch : pitches) {
        if (std::hypot(forward, side_offset) > p.receive_near_m) continue;
        Eigen::Vector3d point = pelvis + toward * forward + lateral * side_offset;
        point.z() = grasp.z() + up;
        if ((point - Eigen::Vector3d(0, 0, p.receive_grasp_above_hand_m) - shoulder).norm() >
            arm_reach - p.receive_reach_margin_m)
          continue;
        const Eigen::Vector3d approach = -toward * std::cos(pitch) - Eigen::Vector3d::UnitZ() * std::sin(pitch);
        double clearance = 1e9;
        for (const double along : {0.02, 0.0, -0.05, -0.10})
          clearance = std::min(clearance, to_hand(point + approach * along));
        if (clearance < protective_m + p.handover.clearance_m) continue;
        const auto pose = facing(point, approach);
        // Seeded from the rest posture: the same arm configuration however the arm
        // stands (a RECEIVE may begin away from rest, rest_skipped), so the retreat and
        // the PLACE that follow it start from the configuration they were made for.
        auto ik = kinematics.solve_pose(pose, kinematics.rest_posture(), options);
        if (!ik.converged) ik = kinematics.solve_pose(pose, q_command, options);
        if (ik.converged) return ReceivePose{pose, ik.q, clearance};
      }
  return std::nullopt;
}

}  // namespace heed::controller
