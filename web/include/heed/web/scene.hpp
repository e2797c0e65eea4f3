// The cell as Foxglove's well-known types, as JSON for the Foxglove bridge:
// foxglove.SceneUpdate (table, basket, objects, robot links, humans with their gaze,
// the selected target) from WorldTruth and the attention state; and the arm for the 3D
// panel's URDF layer: the URDF as a std_msgs/msg/String ({"data": ...}, the layer's
// topic source), foxglove.FrameTransforms (world -> root link, then parent link ->
// child link for every URDF joint at the measured positions) and foxglove.JointStates.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "heed/core/messages.hpp"

namespace heed::model {
class RobotModel;
}

namespace heed::web {

// The JSON text of a foxglove.SceneUpdate. `target` is the id of the object or
// fixture the executive works on ("" if none); it is drawn highlighted.
std::string scene_update_json(const msg::WorldTruth& world, const std::string& target);

// The arm for the URDF layer, from the transforms and joint states the twin publishes
// to ROS 2 (ros2::TransformTree, ros2::from_heed with the URDF's joint names), so
// Foxglove and rviz see the same frames.
class RobotFrames {
 public:
  explicit RobotFrames(const model::RobotModel& robot);  // `robot` outlives this
  ~RobotFrames();
  RobotFrames(const RobotFrames&) = delete;
  RobotFrames& operator=(const RobotFrames&) = delete;
  // foxglove.FrameTransforms: "world" -> the root link at `base`, then one transform
  // per URDF joint (parent link -> child link, fixed joints included), stamped with
  // the state's stamp.
  std::string transforms_json(const msg::JointState& joints, const msg::Pose& base) const;
  // foxglove.JointStates: every movable joint by its URDF name, position and velocity.
  std::string joint_states_json(const msg::JointState& joints) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
// {"data": urdf}: a std_msgs/msg/String message.
std::string robot_description_json(const std::string& urdf);

// JSON Schemas (jsonschema encoding) of these types, as text.
std::string scene_update_schema();
std::string frame_transforms_schema();
std::string joint_states_schema();
std::string string_schema();

}  // namespace heed::web
