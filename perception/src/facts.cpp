#include "heed/perception/facts.hpp"

namespace heed::perception {

FactsBuilder::FactsBuilder(const Costmaps& costmaps, const FactsOptions& options)
    : costmaps_(&costmaps), options_(options), body_distance_(costmaps.robot_model(), costmaps.kinematics()) {}

FactsBuilder::~FactsBuilder() = default;

TargetView target_from_fixture(const msg::FixtureFacts& fixture) {
  TargetView t;
  t.id = fixture.id;
  t.pose = fixture.pose;
  t.point = geometry::to_eigen(fixture.pose.position);
  t.point.z() += 0.5 * fixture.size[2];
  return t;
}

void FactsBuilder::build(std::int64_t stamp_ns, const RobotView& robot, std::span<const HumanView> humans,
                         std::span<const ObjectView> objects, std::span<const TargetView> targets,
                         msg::SpatialFacts& out) {
  const model::ArmKinematics& kin = costmaps_->kinematics();
  out.stamp_ns = stamp_ns;
  const Eigen::Vector3d ee = kin.tcp_pose(robot.q).translation();
  const Eigen::Vector3d ee_velocity = (kin.tcp_jacobian(robot.q) * robot.velocity).head<3>();
  out.end_effector = geometry::to_msg(ee);
  out.end_effector_velocity = geometry::to_msg(ee_velocity);
  out.held_object = robot.holding ? robot.held_object : std::string();
  out.gripper = robot.holding ? msg::GripperState::Holding
                : robot.gripper_opening < options_.closed_opening_m ? msg::GripperState::Closed
                                                                     : msg::GripperState::Open;

  // The object in the gripper belongs to the robot's geometry for c_dist(h, r).
  HeldObject held;
  const HeldObject* held_ptr = nullptr;
  if (robot.holding) {
    for (const ObjectView& ob : objects) {
      if (ob.id != robot.held_object || !ob.visible) continue;
      held.shape = ob.shape;
      held.size = ob.size;
      held.pose = geometry::to_eigen(ob.pose);
      held_ptr = &held;
    }
  }

  out.humans.resize(humans.size());
  for (std::size_t i = 0; i < humans.size(); ++i) {
    const HumanView& h = humans[i];
    msg::HumanFacts& f = out.humans[i];
    f.id = h.id;
    f.tracked = h.tracked;
    f.last_seen_ns = h.last_seen_ns;
    f.pelvis = geometry::to_msg(h.pelvis);
    f.pelvis_velocity = geometry::to_msg(h.pelvis_velocity);
    f.gaze = geometry::to_msg(h.gaze);
    f.distance_robot_pelvis = pelvis_distance(options_.robot_base, h.pelvis);
    f.distance_human_robot = h.body.empty() ? f.distance_robot_pelvis
                                            : body_distance_.distance(robot.q, h.body, held_ptr).distance;
    f.visibility_of_robot = visibility_cost(h.eyes, h.gaze, ee);
    for (int side = 0; side < 2; ++side) {
      const auto s = static_cast<std::size_t>(side);
      msg::HandFacts& hand = f.hands[s];
      hand.position = geometry::to_msg(h.hands[s]);
      hand.velocity = geometry::to_msg(h.hand_velocity[s]);
      hand.reach_cost = costmaps_->human_reach_cost(h.shoulders[s], side, h.hands[s]);
      hand.distance_to_ee = (h.hands[s] - ee).norm();
      hand.holding.clear();
    }
  }
  // Who holds what: the localiser's holder "<human id>/left|right".
  for (const ObjectView& ob : objects) {
    const auto slash = ob.holder.find('/');
    if (slash == std::string::npos) continue;
    const std::string_view who(ob.holder.data(), slash);
    const std::string_view side(ob.holder.data() + slash + 1, ob.holder.size() - slash - 1);
    for (msg::HumanFacts& f : out.humans)
      if (f.id == who) f.hands[side == "left" ? 0 : 1].holding = ob.id;
  }

  out.objects.resize(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectView& ob = objects[i];
    msg::ObjectFacts& f = out.objects[i];
    f.id = ob.id;
    f.visible = ob.visible;
    f.pose = ob.pose;
    f.shape = ob.shape;
    f.size = geometry::to_msg(ob.size);
    f.velocity = geometry::to_msg(ob.velocity);
    const Eigen::Vector3d p = geometry::to_eigen(ob.pose.position);
    f.distance_to_gripper = (p - ee).norm();
    f.robot_reach_cost = costmaps_->robot_reach_cost(p - options_.robot_base);
    f.holder = ob.holder;
  }
  out.targets.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    msg::TargetFacts& f = out.targets[i];
    f.id = targets[i].id;
    f.pose = targets[i].pose;
    f.distance_to_gripper = (targets[i].point - ee).norm();
    f.robot_reach_cost = costmaps_->robot_reach_cost(targets[i].point - options_.robot_base);
  }
}

}  // namespace heed::perception
