// The spatial facts of SPEC §2.5 from what perception knows at one instant.
//
// FactsBuilder::build() is the one place the SPARK "poster" is computed, from the
// perceived humans (HumanView), objects, place targets and the robot's joint state:
// per human the pelvis distance c_dist(r, p), the exact body–robot distance
// c_dist(h, r) (FCL, body_distance.hpp), the visibility of the end effector
// c_visib(h, r), per hand its reach cost, distance to the end effector and held
// object; per object d_go, c_reach(r, o) and its holder; per target d_gt and
// c_reach(r, t); the gripper state. After the first call with as many humans and
// objects it allocates only for the strings of the output message.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "heed/perception/body_distance.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/human_view.hpp"

namespace heed::perception {

struct ObjectView {
  std::string id;
  bool visible = false;
  msg::Pose pose;
  Eigen::Vector3d velocity{0, 0, 0};
  msg::ObjectShape shape = msg::ObjectShape::Box;
  Eigen::Vector3d size{0.05, 0.05, 0.1};
  std::string holder;  // "", "robot", "<human id>/left|right"
};

struct TargetView {
  std::string id;
  msg::Pose pose;               // the fixture's pose
  Eigen::Vector3d point{0, 0, 0};  // where an object is put (the top centre)
};

struct RobotView {
  model::JointVector q = model::JointVector::Zero();
  model::JointVector velocity = model::JointVector::Zero();
  double gripper_opening = 0.0;
  bool holding = false;
  std::string held_object;
};

struct FactsOptions {
  Eigen::Vector3d robot_base{0, 0, 0};
  double closed_opening_m = 0.01;  // a gripper opened less than this (and empty) is Closed
};

class FactsBuilder {
 public:
  FactsBuilder(const Costmaps& costmaps, const FactsOptions& options = {});
  ~FactsBuilder();

  void build(std::int64_t stamp_ns, const RobotView& robot, std::span<const HumanView> humans,
             std::span<const ObjectView> objects, std::span<const TargetView> targets, msg::SpatialFacts& out);

 private:
  const Costmaps* costmaps_;
  FactsOptions options_;
  BodyDistance body_distance_;
};

// A fixture of kind "basket" (or any kind but "table") as a place target.
TargetView target_from_fixture(const msg::FixtureFacts& fixture);

}  // namespace heed::perception
