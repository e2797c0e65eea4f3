// Where the task layer puts the tcp: grasp poses of an object, GIVE's handover
// point and RECEIVE's pre-receive pose (SPEC §4, docs/handover.md).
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

// The facts carry no object size: the task layer assumes a 10 cm tall object.
inline constexpr double kAssumedObjectHeight = 0.1;  // m

// A tcp pose whose approach (tcp z) is `approach` with the fingers opening
// horizontally (tcp y horizontal): a side grasp of an upright object.
Eigen::Isometry3d facing(const Eigen::Vector3d& position, const Eigen::Vector3d& approach);

// A tcp pose pointing down (tcp z = −world z), fingers across `yaw`.
Eigen::Isometry3d top_down(const Eigen::Vector3d& position, double yaw);

// The grasp point of an object whose centre is `centre`: grasp_depth_m below its top.
Eigen::Vector3d grasp_point(const Eigen::Vector3d& centre, const TaskParameters& p);

// Unit horizontal direction from a person's pelvis toward the robot base (the origin).
Eigen::Vector3d toward_robot(const Eigen::Vector3d& pelvis);

// Where GIVE presents the object's centre: handover_forward_m in front of the pelvis
// toward the robot, handover_height_m above the floor (pelvis_height below the
// pelvis), `pull` m nearer the robot.
Eigen::Vector3d give_point(const msg::HumanFacts& human, const TaskParameters& p, double pelvis_height,
                           double pull = 0.0);

// RECEIVE's pre-receive pose: the open gripper facing the person with its fingers
// horizontal, between the robot and the offered object and above it. The pose is
// chosen so that
//  - the offering hand (palm to fingertips) is at least receive_clearance_m from the
//    gripper: above the protective separation distance of a still hand (0.2 m with
//    the default margins) with room for the tracker's noise, so the monitor lets the
//    arm arrive; a pose over the object held out at arm's length would be nearer;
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
inline constexpr double kHandRadius = 0.035;  // m, heed's human model

struct ReceivePose {
  Eigen::Isometry3d pose;
  model::JointVector q;
  double clearance;  // m, estimated hand surface to gripper
};

// nullopt when no candidate qualifies (the person stands out of reach, or too near).
// `object_id` picks the hand that holds the object (else the nearer hand).
std::optional<ReceivePose> receive_pose(const msg::ObjectFacts& object, const msg::HumanFacts& human,
                                        const TaskParameters& p, const model::HumanDimensions& body,
                                        const model::ArmKinematics& kinematics, const model::JointVector& q_command);

}  // namespace heed::controller
