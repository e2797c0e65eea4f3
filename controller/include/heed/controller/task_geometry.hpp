// Where the task layer puts the tcp for RECEIVE: the grasp point of an offered object
// and the pre-receive pose (SPEC §4, docs/handover.md). PICK's grasps and PLACE's
// place poses are the planner's (planner/task_goals.hpp); GIVE's handover pose is
// HandoverPlanner's (handover_pose.hpp).
//
// The handover under the separation monitor (SPEC §7): the monitor never lets the
// arm move toward a hand closer than the protective separation distance (0.2 m at
// rest with the default margins), so the robot meets the human the way ISO/TS 15066
// allows a handover under speed and separation monitoring: it presents the object
// (or its open gripper) at a comfortable point in front of the human, slowing as the
// separation shrinks, and holds still there; the human's hand closes the last gap to
// a stopped robot; the robot lets go (or closes) and moves again once the hand has
// drawn back beyond the protective separation distance. (Near contact is the handed
// object in the hand: the object the gripper holds is part of the robot's geometry
// in c_dist(h, r).)
//
// Pure functions of the facts and the parameters; not real-time safe (IK).
#pragma once

#include <optional>

#include <Eigen/Geometry>

#include "heed/controller/task_parameters.hpp"
#include "heed/core/human_model.hpp"
#include "heed/core/kinematics.hpp"
#include "heed/core/messages.hpp"

namespace heed::controller {

// A tcp pose whose approach (tcp z) is `approach` with the fingers opening
// horizontally (tcp y horizontal): a side grasp of an upright object.
Eigen::Isometry3d facing(const Eigen::Vector3d& position, const Eigen::Vector3d& approach);

// A tcp pose pointing down (tcp z = −world z), fingers across `yaw`.
Eigen::Isometry3d top_down(const Eigen::Vector3d& position, double yaw);

// The vertical half extent of an object as perceived (shape, size and orientation).
double half_height(const msg::ObjectFacts& object);

// The grasp point of an object: grasp_depth_m below its top (at most its centre).
Eigen::Vector3d grasp_point(const msg::ObjectFacts& object, const TaskParameters& p);

// Unit horizontal direction from a person's pelvis toward the robot base (the origin).
Eigen::Vector3d toward_robot(const Eigen::Vector3d& pelvis);

// RECEIVE's pre-receive pose: the open gripper facing the person with its fingers
// horizontal, between the robot and the offered object and above it. The pose is
// chosen so that
//  - the offering hand (palm to fingertips, `hand_radius` thick: heed's human model)
//    is at least `protective_m` + task.handover.clearance_m from the gripper: beyond the
//    protective separation distance of a stopped arm and a still hand (the separation
//    monitor's own S_p) with room for the tracker's noise, so the monitor lets the arm
//    arrive; a pose over the object held out at arm's length would be nearer;
//  - the person reaches it: the hand, receive_grasp_above_hand_m below the object's
//    grasp point, within the arm's reach of the shoulder (heed's human model) less
//    receive_reach_margin_m, and the tcp within receive_near_m of the pelvis
//    horizontally (where a person takes an offered gripper to be presented to them);
//  - the arm reaches it (IK).
// Candidates, in this order: kReceiveUp m above the object's grasp point, kReceiveForward
// m from the pelvis toward the robot (the object's lateral offset kept), the approach
// horizontal or pitched down by receive_pitch_rad.
inline constexpr double kReceiveForward[] = {0.56, 0.52, 0.58, 0.48, 0.44};  // far first: the arm held out straight keeps the fingers low
inline constexpr double kReceiveUp[] = {0.20, 0.25, 0.15, 0.30, 0.10, 0.35};

struct ReceivePose {
  Eigen::Isometry3d pose;
  model::JointVector q;
  double clearance;  // m, estimated hand surface to gripper
};

// nullopt when no candidate qualifies (the person stands out of reach, or too near).
// `object_id` picks the hand that holds the object (else the nearer hand).
std::optional<ReceivePose> receive_pose(const msg::ObjectFacts& object, const msg::HumanFacts& human,
                                        const TaskParameters& p, const model::HumanDimensions& body, double hand_radius,
                                        double protective_m, const model::ArmKinematics& kinematics,
                                        const model::JointVector& q_command);

}  // namespace heed::controller
