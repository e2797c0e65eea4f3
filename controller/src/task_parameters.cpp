#include "heed/controller/task_parameters.hpp"

#include "heed/core/config.hpp"

namespace heed::controller {

HandoverParameters HandoverParameters::from_config(const config::Config& c) {
  HandoverParameters p;
  p.grid_step_m = c.number("task.handover.grid_step_m");
  p.clearance_m = c.number("task.handover.clearance_m");
  p.candidates = c.integer("task.handover.candidates");
  p.reach_band = c.number("task.handover.reach_band");
  p.reach_threshold = c.number("costmap.reach.threshold");
  p.visibility_threshold = c.number("costmap.visibility.threshold");
  p.robot_reach_m = c.number("robot.reach_m");
  return p;
}

TaskParameters TaskParameters::from_config(const config::Config& c) {
  TaskParameters p;
  p.pre_grasp_height_m = c.number("task.pick.pre_grasp_height_m");
  p.lift_height_m = c.number("task.pick.lift_height_m");
  p.grasp_depth_m = c.number("task.grasp_depth_m");
  p.above_place_m = c.number("task.place.above_m");
  p.grasped_distance_m = c.number("task.give.grasped_distance_m");
  p.grasped_time_s = c.number("task.give.grasped_time_s");
  p.receive_gripper_half_width_m = c.number("task.receive.gripper_half_width_m");
  p.receive_grasp_above_hand_m = c.number("task.receive.grasp_above_hand_m");
  p.receive_reach_margin_m = c.number("task.receive.reach_margin_m");
  p.receive_near_m = c.number("task.receive.near_m");
  p.receive_pitch_rad = c.number("task.receive.pitch_rad");
  p.receive_retreat_m = c.number("task.receive.retreat_m");
  p.receive_arrived_m = c.number("task.receive.arrived_m");
  p.receive_standing_mps = c.number("task.receive.standing_mps");
  p.in_gripper_tolerance_m = c.number("task.receive.in_gripper_tolerance_m");
  p.in_gripper_dwell_s = c.number("task.receive.in_gripper_dwell_s");
  p.open_gripper_m = c.number("task.receive.open_gripper_m");
  p.max_missed_grasps = c.integer("task.receive.max_missed_grasps");
  p.follow_threshold_m = c.number("task.handover.follow_threshold_m");
  p.handover_timeout_s = c.number("task.handover.timeout_s");
  p.handover_plan_retries = c.integer("task.handover.plan_retries");
  p.retry_period_s = c.number("task.retry_period_s");
  p.gripper_timeout_s = c.number("task.gripper_timeout_s");
  p.plan_retries = c.integer("task.plan_retries");
  p.person_at_arm_m = c.number("task.person_at_arm_m");
  p.rest_blocked_s = c.number("task.rest.blocked_s");
  p.max_rest_replans = c.integer("task.rest.max_replans");
  p.planner_timeout_s = c.number("planner.timeout_s");
  p.planner_grace_s = c.number("task.planner_grace_s");
  p.interaction_max_m = c.number("spaces.interaction_max_m");
  p.handover = HandoverParameters::from_config(c);
  return p;
}

}  // namespace heed::controller
