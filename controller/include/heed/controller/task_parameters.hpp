// The task layer's numbers (SPEC §4 "Task phases"), read once from the
// configuration: every field is a registered parameter (core/src/parameters.cpp,
// values in config/heed.json) and its comment names the key. The defaults here are
// those of config/heed.json, for tests that build parameters without a file.
#pragma once

namespace heed::config {
class Config;
}

namespace heed::controller {

// GIVE's handover pose (handover_pose.hpp); each field names its key.
struct HandoverParameters {
  double grid_step_m = 0.05;          // task.handover.grid_step_m
  double clearance_m = 0.06;          // task.handover.clearance_m: beyond the stopped arm's S_p (GIVE and RECEIVE)
  int candidates = 4;                 // task.handover.candidates: goals given to the planner
  double reach_band = 0.05;           // task.handover.reach_band: reach costs this close rank by the other hand's
  double reach_threshold = 0.5;       // costmap.reach.threshold: K_reachability
  double visibility_threshold = 0.5;  // costmap.visibility.threshold: K_visibility
  double robot_reach_m = 0.793;       // robot.reach_m

  static HandoverParameters from_config(const config::Config& config);
};

// The task layer's numbers; each field names its key (task.*).
struct TaskParameters {
  // PICK and PLACE geometry
  double pre_grasp_height_m = 0.12;      // task.pick.pre_grasp_height_m: back along the approach from the grasp
  double lift_height_m = 0.15;           // task.pick.lift_height_m: lifted after the grasp
  double grasp_depth_m = 0.03;           // task.grasp_depth_m: the tcp past the face it approaches
  double above_place_m = 0.12;           // task.place.above_m: the pre-place pose above the release
  // GIVE (the handover pose: HandoverParameters, task.handover.*)
  double grasped_distance_m = 0.10;      // task.give.grasped_distance_m: the hand is at the object
  double grasped_time_s = 0.25;          // task.give.grasped_time_s: it stays there before the release
  // RECEIVE
  double receive_gripper_half_width_m = 0.03;  // task.receive.gripper_half_width_m: fingers and palm about the tcp axis
  double receive_grasp_above_hand_m = 0.12;    // task.receive.grasp_above_hand_m: the object on the palm
  double receive_reach_margin_m = 0.05;  // task.receive.reach_margin_m: inside the person's stretched arm
  double receive_near_m = 0.60;          // task.receive.near_m: tcp horizontal from the pelvis
  double receive_pitch_rad = 0.5;        // task.receive.pitch_rad: the approach's second candidate below the horizontal
  double receive_retreat_m = 0.12;       // task.receive.retreat_m: back toward the robot after the human let go
  double receive_arrived_m = 0.10;       // task.receive.arrived_m: the object at the gripper before the arm stopped
  double receive_standing_mps = 0.15;    // task.receive.standing_mps: the person has stopped walking
  double in_gripper_tolerance_m = 0.03;  // task.receive.in_gripper_tolerance_m: grasp point to tcp
  double in_gripper_dwell_s = 0.2;       // task.receive.in_gripper_dwell_s: it stays there before the close
  double open_gripper_m = 0.09;          // task.receive.open_gripper_m: the gripper counts as open
  int max_missed_grasps = 3;             // task.receive.max_missed_grasps: closings on nothing, then given up
  // GIVE and RECEIVE
  double follow_threshold_m = 0.05;      // task.handover.follow_threshold_m: the target moved: replan
  double handover_timeout_s = 20.0;      // task.handover.timeout_s: a human may take to grasp or let go
  int handover_plan_retries = 20;        // task.handover.plan_retries: plans retried before the usual ones
  // Every task
  double retry_period_s = 0.5;           // task.retry_period_s: a waiting step is tried again after this
  double gripper_timeout_s = 2.5;        // task.gripper_timeout_s: for a grasp or release to show
  int plan_retries = 2;                  // task.plan_retries: failed plans planned again from where the arm is
  double person_at_arm_m = 0.05;         // task.person_at_arm_m: c_dist below which a colliding start is a touch
  double rest_blocked_s = 1.0;           // task.rest.blocked_s: a stop holds the way to rest before a replan
  int max_rest_replans = 3;              // task.rest.max_replans: then a next task goes first
  double planner_timeout_s = 5.0;        // planner.timeout_s (+ task.planner_grace_s): no answer fails the task
  double planner_grace_s = 1.0;          // task.planner_grace_s
  double interaction_max_m = 3.0;        // spaces.interaction_max_m: a human within it: the planner's human cost
  HandoverParameters handover;           // task.handover.* and the costmaps' thresholds

  static TaskParameters from_config(const config::Config& config);
};

}  // namespace heed::controller
