// The registry of every tunable in heed: key, type, range, unit, meaning.
//
// The values live in config/heed.json and nowhere else; this table says what each
// value may be. The configuration loader, `heed config schema`, the dashboard's
// parameter editor and the benchmarks read this one list. To add a parameter: add a
// row here and its value to config/heed.json (tests/core/config_test.cpp checks that
// the two agree).
#include "heed/core/config.hpp"

#include <array>
#include <limits>

namespace heed::config {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using enum ParamType;

// clang-format off
constexpr ParamSpec kRegistry[] = {
  // --- SPEC §0: clocks -----------------------------------------------------------
  {"clock.physics_step_s", Number, 1e-4, 0.01, "s", "physics and trajectory-controller step (SPEC §0: 1 ms)"},
  {"clock.attention_tick_s", Number, 1e-3, 0.1, "s", "attention/executive tick (SPEC §0: 10 ms)"},
  {"clock.real_time_factor", Number, 0.01, 100, "1", "speed of simulated time against the wall clock in real-time mode", true},
  {"clock.lockstep_timeout_s", Number, 0.1, 600, "s", "how long the clock owner waits for a lock-step node before reporting it stuck"},

  // --- SPEC §1: spaces around the robot ---------------------------------------------
  {"spaces.far_max_m", Number, 1, 20, "m", "outer edge of the far workspace (3, 5] m"},
  {"spaces.interaction_max_m", Number, 0.5, 10, "m", "outer edge of the interaction space (1, 3] m"},
  {"spaces.proximity_max_m", Number, 0.2, 5, "m", "outer edge of the proximity space [0.1, 1] m"},
  {"spaces.contact_m", Number, 0, 1, "m", "below this pelvis distance the human is in contact"},

  // --- SPEC §2: spatial reasoning ---------------------------------------------------
  {"costmap.distance.head_radius_m", Number, 0, 1, "m", "R of Eq. 1: the sphere at the head"},
  {"costmap.distance.closeness_range_m", Number, 0.05, 10, "m", "D of §2.1: closeness cost 1 - min(c_dist, D)/D"},
  {"costmap.visibility.threshold", Number, 0, 1, "1", "K_visibility: visible when c_visib < K (0.5 = within 90 deg)"},
  {"costmap.reach.threshold", Number, 0, 1, "1", "K_reachability: reachable when c_reach < K"},
  {"costmap.reach.w_displacement", Number, 0, 100, "1", "w1 of Eq. 4: weight of f1, displacement from rest"},
  {"costmap.reach.w_potential", Number, 0, 100, "1", "w2 of Eq. 4: weight of f2, potential energy"},
  {"costmap.reach.w_limits", Number, 0, 100, "1", "w3 of Eq. 4: weight of f3, joint-limit penalty"},
  {"costmap.reach.unreachable_tolerance_m", Number, 1e-4, 0.2, "m", "GIK error above which a point is unreachable (cost 1)"},
  {"costmap.grid.resolution_m", Number, 0.005, 0.5, "m", "cell size of the precomputed 3-D grids"},
  {"costmap.grid.human_extent_m", Number, 0.2, 3, "m", "half-width of the human reachability grid around the shoulder"},
  {"costmap.grid.robot_extent_m", Number, 0.2, 3, "m", "half-width of the robot reachability grid around the base"},
  {"costmap.grid.cache_dir", String, 0, 0, "", "where `heed costmaps build` stores the grids, relative to the data root"},
  {"planner.cost.w_distance", Number, 0, 100, "1", "weight of the closeness cost in Eq. 19"},
  {"planner.cost.w_visibility", Number, 0, 100, "1", "weight of the visibility cost in Eq. 19"},
  {"planner.cost.w_reach", Number, 0, 100, "1", "weight of the human reachability cost in Eq. 19"},

  // --- SPEC §3: attentional behaviours ------------------------------------------------
  {"attention.period_min", Integer, 1, 1000, "ticks", "p_min of every behaviour"},
  {"attention.period_max", Integer, 1, 1000, "ticks", "p_max of every behaviour"},
  {"attention.fixed_rate", Boolean, 0, 1, "", "baseline: every behaviour sensed every tick (period 1)", true},
  {"attention.search.period", Integer, 1, 1000, "ticks", "p_sr: SEARCH's constant period"},
  {"attention.track.range_m", Number, 0.1, 20, "m", "TRACK is enabled when a human is within this distance"},
  {"attention.track.beta", Number, 0, 100, "ticks/m", "beta_tr: period per metre of pelvis distance", true},
  {"attention.track.gamma", Number, -100, 100, "ticks/(m/s)", "gamma_tr: period per m/s of radial speed (about 1/v_max)", true},
  {"attention.track.delta", Number, -100, 100, "ticks", "delta_tr: period offset", true},
  {"attention.avoid.beta", Number, 0, 100, "ticks/m", "beta_av: period per metre of pelvis distance", true},
  {"attention.avoid.gamma", Number, 0, 100, "ticks/m", "gamma_av: period per metre of body-robot distance", true},
  {"attention.avoid.delta", Number, -100, 100, "ticks/(m/s)", "delta_av: period per m/s of radial speed (about 1/v_max)", true},
  {"attention.avoid.lambda", Number, -100, 100, "ticks", "lambda_av: period offset", true},
  {"attention.pick.dmax_m", Number, 0.05, 5, "m", "dmax_pk of Eq. 14"},
  {"attention.pick.range_m", Number, 0.1, 10, "m", "PICK considers objects within this distance of the gripper"},
  {"attention.place.dmax_m", Number, 0.05, 5, "m", "dmax_pl"},
  {"attention.give.range_m", Number, 0.1, 10, "m", "GIVE/RECEIVE are released for humans within this pelvis distance"},
  {"attention.give.beta", Number, 0, 1, "1", "beta_gv of Eq. 16: weight of the distance term against the speed term", true},
  {"attention.give.gamma", Number, 0, 100, "s/m", "gamma_gv of Eq. 17: hand-speed normalisation", true},
  {"attention.give.dmax_m", Number, 0.05, 5, "m", "distance normalisation of f1 in Eq. 16"},
  {"attention.give.hand_margin", Number, 0, 1, "1", "GIVE keeps its target hand unless another hand's reach cost is lower by more than this", true},
  {"attention.receive.beta", Number, 0, 1, "1", "beta_rc: as beta_gv for RECEIVE", true},
  {"attention.receive.gamma", Number, 0, 100, "s/m", "gamma_rc: as gamma_gv for RECEIVE", true},
  {"attention.receive.dmax_m", Number, 0.05, 5, "m", "distance normalisation of f1 for RECEIVE"},
  {"attention.receive.hand_margin", Number, 0, 1, "1", "as attention.give.hand_margin for RECEIVE", true},

  // --- SPEC §4: executive ----------------------------------------------------------
  {"executive.k_new_old", Integer, 0, 1000, "ticks", "K_new_old: a conflicting task must be this much shorter in period to win", true},
  {"executive.n_confirm", Integer, 1, 1000, "evaluations", "consecutive evaluations the switch condition must hold"},

  // --- SPEC §4: task phases (controller/include/heed/controller/task_parameters.hpp) ---
  {"task.pick.pre_grasp_height_m", Number, 0, 0.5, "m", "PICK: the pre-grasp pose this far above the grasp, for the straight approach down"},
  {"task.pick.lift_height_m", Number, 0, 0.5, "m", "PICK: lifted this far straight up after the grasp"},
  {"task.grasp_depth_m", Number, 0, 0.05, "m", "the tcp holds an object this far below its top (objects assumed 10 cm tall)"},
  {"task.place.above_m", Number, 0.05, 0.5, "m", "PLACE: above the target before going down (half of it: the release height)"},
  {"task.place.side_held_height_m", Number, 0.05, 0.5, "m", "PLACE of an object held from the side (received): the tcp this far above the target"},
  {"task.give.forward_m", Number, 0.2, 1.0, "m", "GIVE: the object presented this far in front of the pelvis, horizontally toward the robot"},
  {"task.give.height_m", Number, 0.5, 2.0, "m", "GIVE: the object presented this high above the floor"},
  {"task.give.pull_step_m", Number, 0.01, 0.5, "m", "GIVE: a handover point out of reach is pulled toward the robot in steps of this"},
  {"task.give.pull_max_m", Number, 0, 1.0, "m", "GIVE: up to this far"},
  {"task.give.grasped_distance_m", Number, 0.01, 0.5, "m", "GIVE: a hand this near the end effector is at the object"},
  {"task.give.grasped_time_s", Number, 0, 5, "s", "GIVE: the hand stays at the object this long before the gripper opens"},
  {"task.receive.clearance_m", Number, 0.05, 1.0, "m", "RECEIVE: least clearance of the offering hand to the gripper at the pre-receive pose (above S_p of a still hand)"},
  {"task.receive.gripper_half_width_m", Number, 0, 0.2, "m", "RECEIVE: half-width of the gripper about the tcp axis, in that clearance"},
  {"task.receive.grasp_above_hand_m", Number, 0, 0.5, "m", "RECEIVE: the object rests on the palm: its grasp point this far above the hand"},
  {"task.receive.reach_margin_m", Number, 0, 0.5, "m", "RECEIVE: the pre-receive pose this far inside the person's stretched arm"},
  {"task.receive.near_m", Number, 0.2, 1.5, "m", "RECEIVE: the pre-receive tcp at most this far from the pelvis, horizontally"},
  {"task.receive.pitch_rad", Number, 0, 1.5, "rad", "RECEIVE: the approach is horizontal or pitched down by this"},
  {"task.receive.retreat_m", Number, 0, 0.5, "m", "RECEIVE: back this far toward the robot once the human let go"},
  {"task.receive.arrived_m", Number, 0.01, 0.5, "m", "RECEIVE: the object this near the gripper before the arm stopped is presented where it is"},
  {"task.receive.standing_mps", Number, 0.01, 2, "m/s", "RECEIVE: presents to a person whose pelvis is slower than this"},
  {"task.receive.in_gripper_tolerance_m", Number, 0.001, 0.2, "m", "RECEIVE: the object's grasp point this near the tcp is in the gripper"},
  {"task.receive.in_gripper_dwell_s", Number, 0, 5, "s", "RECEIVE: it stays there this long before the gripper closes"},
  {"task.receive.open_gripper_m", Number, 0.01, 0.3, "m", "RECEIVE: an opening of at least this is an open gripper"},
  {"task.receive.max_missed_grasps", Integer, 0, 100, "1", "RECEIVE: closings on nothing before the task is given up"},
  {"task.handover.follow_threshold_m", Number, 0.005, 1.0, "m", "GIVE/RECEIVE: the handover point or offered object moved this far since the plan: replan"},
  {"task.handover.timeout_s", Number, 1, 600, "s", "GIVE/RECEIVE: a human may take this long to grasp or let go"},
  {"task.handover.plan_retries", Integer, 0, 1000, "1", "GIVE/RECEIVE (or a person touching the arm): failed plans retried a retry period apart before the usual ones"},
  {"task.retry_period_s", Number, 0.01, 10, "s", "a step that waits (a person walking up, a failed plan near a person) is tried again after this"},
  {"task.gripper_timeout_s", Number, 0.1, 30, "s", "a grasp or release must show within this"},
  {"task.plan_retries", Integer, 0, 100, "1", "failed plans planned again from where the arm stands before the task fails"},
  {"task.max_failures", Integer, 1, 100, "1", "failures of one task triple before it is given up (until a reset)"},
  {"task.person_at_arm_m", Number, 0, 0.5, "m", "a plan whose start collides while a person is this near (c_dist) is a touch: waited out"},
  {"task.rest.blocked_s", Number, 0.1, 30, "s", "a protective stop that holds the way to rest this long (times the replans so far + 1) replans it"},
  {"task.rest.max_replans", Integer, 0, 100, "1", "replans of the way to rest; then a next task goes first"},
  {"task.planner_grace_s", Number, 0, 60, "s", "a plan request unanswered planner.timeout_s + this fails the task"},

  // --- SPEC §5: motion --------------------------------------------------------------
  {"motion.velocity_scale", Number, 0.01, 1, "1", "fraction of the robot's joint velocity limits used by trajectories"},
  {"motion.acceleration_max", Number, 0.01, 100, "rad/s^2", "joint acceleration bound of soft-motion trajectories"},
  {"motion.jerk_max", Number, 0.1, 10000, "rad/s^3", "joint jerk bound of soft-motion trajectories"},
  {"motion.alpha_rate_max", Number, 0.1, 1000, "1/s", "bound on d(alpha_s)/dt"},
  {"motion.alpha_accel_max", Number, 1, 100000, "1/s^2", "bound on d^2(alpha_s)/dt^2"},
  {"motion.ee_speed_max", Number, 0.01, 10, "m/s", "end-effector max speed (SPEC §6: 2 m/s)"},
  {"planner.timeout_s", Number, 0.01, 60, "s", "a plan request fails with Timeout after this long"},
  {"planner.trrt.temperature", Number, 1e-6, 1e6, "1", "T-RRT initial temperature"},
  {"planner.trrt.range", Number, 0.01, 10, "rad", "T-RRT extension step"},
  {"planner.smoothing.shortcut_iterations", Integer, 0, 100000, "1", "shortcut attempts"},
  {"planner.smoothing.perturbation_iterations", Integer, 0, 100000, "1", "random via-point perturbations"},
  {"planner.collision_margin_m", Number, 0, 0.5, "m", "clearance below which a configuration is in collision"},

  // --- SPEC §6: human and robot limits -----------------------------------------------
  {"human.v_max", Number, 0.1, 20, "m/s", "human pelvis max speed"},
  {"robot.reach_m", Number, 0.1, 5, "m", "arm reach (LWR: 0.793 m)"},

  // --- SPEC §7: speed and separation monitoring ----------------------------------------
  {"safety.ssm.enabled", Boolean, 0, 1, "", "speed and separation monitor (off reproduces the paper)", true},
  {"safety.ssm.reaction_time_s", Number, 0, 5, "s", "sensing and decision latency before a stop begins"},
  {"safety.ssm.sensor_uncertainty_m", Number, 0, 1, "m", "position uncertainty of the human"},
  {"safety.ssm.intrusion_m", Number, 0, 1, "m", "intrusion distance of ISO/TS 15066 (reach of a body part)"},
  {"safety.ssm.min_separation_m", Number, 0, 2, "m", "separation kept even when both are still"},
  {"safety.ssm.retreat_enabled", Boolean, 0, 1, "", "during a protective stop, let the arm move away from every human part (docs/handover.md)", true},
  {"safety.ssm.retreat_speed_mps", Number, 0, 2, "m/s", "end-effector speed bound of that motion away"},
  {"safety.ssm.human_speed_min_mps", Number, 0, 3, "m/s", "least human approach speed S_p assumes (ISO/TS 15066's default 1.6; 0: the measured speed alone)"},

  // --- sensors (perception) -----------------------------------------------------------
  {"sensors.skeleton.rate_hz", Number, 1, 1000, "Hz", "skeleton tracker rate (Kinect: about 30 Hz)"},
  {"sensors.skeleton.latency_s", Number, 0, 1, "s", "skeleton tracker latency"},
  {"sensors.skeleton.noise_m", Number, 0, 0.5, "m", "std dev of Gaussian joint noise"},
  {"sensors.skeleton.dropout_probability", Number, 0, 1, "1", "probability a frame is lost"},
  {"sensors.skeleton.outlier_probability", Number, 0, 1, "1", "probability a joint is an outlier"},
  {"sensors.skeleton.outlier_m", Number, 0, 5, "m", "size of an outlier's error"},
  {"sensors.skeleton.fov_deg", Number, 1, 360, "deg", "horizontal field of view of the tracker"},
  {"sensors.skeleton.range_m", Number, 0.1, 20, "m", "tracker range"},
  {"sensors.objects.rate_hz", Number, 1, 1000, "Hz", "marker localiser rate (about 15 Hz)"},
  {"sensors.objects.latency_s", Number, 0, 1, "s", "marker localiser latency"},
  {"sensors.objects.noise_m", Number, 0, 0.5, "m", "std dev of object position noise"},
  {"sensors.objects.dropout_probability", Number, 0, 1, "1", "probability a marker is not seen"},
  {"sensors.skeleton.gaze_noise_rad", Number, 0, 1, "rad", "std dev of the tracked gaze direction's error (per component)"},
  {"sensors.skeleton.x_m", Number, -20, 20, "m", "skeleton tracker (the robot's camera) position x, world frame"},
  {"sensors.skeleton.y_m", Number, -20, 20, "m", "skeleton tracker position y"},
  {"sensors.skeleton.z_m", Number, 0, 10, "m", "skeleton tracker position z"},
  {"sensors.skeleton.yaw_deg", Number, -180, 180, "deg", "skeleton tracker view direction about z (0 = +x)"},
  {"sensors.seed", Integer, 0, 2147483647, "", "seed of the sensor noise (a scenario's seed overrides it)"},
  {"perception.rate_hz", Number, 1, 1000, "Hz", "rate of perception updates (SpatialFacts)"},
  {"perception.velocity.alpha", Number, 0.01, 1, "1", "alpha-beta velocity filter: position gain"},
  {"perception.velocity.beta", Number, 0.001, 2, "1", "alpha-beta velocity filter: velocity gain"},
  {"perception.outlier_gate_m", Number, 0.01, 5, "m", "a tracked point jumping further than this (+ v_max dt) is an outlier"},
  {"perception.track_timeout_s", Number, 0.01, 10, "s", "a human or object unseen this long is no longer tracked"},

  // --- twin --------------------------------------------------------------------------
  {"twin.motor.max_force", Number, 0, 10000, "N m", "max torque of each arm joint motor"},
  {"twin.motor.position_gain", Number, 0, 10, "1", "Bullet multibody motor position gain (kp)"},
  {"twin.motor.velocity_gain", Number, 0, 10, "1", "Bullet multibody motor velocity gain (kd)"},
  {"twin.gripper.close_speed", Number, 0.001, 1, "m/s", "finger closing speed"},
  {"twin.gripper.max_opening_m", Number, 0.01, 0.3, "m", "gripper stroke"},
  {"twin.handover.grasp_distance_m", Number, 0.001, 0.5, "m", "a hand this close to an object can take it"},
  {"twin.gravity", Number, -20, 0, "m/s^2", "gravity along z"},
  {"twin.command_timeout_s", Number, 0.001, 10, "s", "arm holds still when no JointCommand arrives for this long"},
  {"twin.human.timing_jitter_s", Number, 0, 5, "s", "seeded shift of each human action's start, up to +-this (0: the timeline as written)"},
  {"twin.human.speed_jitter", Number, 0, 0.9, "1", "seeded relative change of each walking speed, up to +-this (0: as written)"},
  {"twin.perturbation.level", Number, 0, 100, "1", "side-by-side runs: how far a sim twin's plant differs from the model (0 = not at all); scales the four below"},
  {"twin.perturbation.mass_fraction", Number, 0, 10, "1", "per unit level: every arm link's mass and inertia times (1 + level * this)"},
  {"twin.perturbation.friction_nm", Number, 0, 100, "N m", "per unit level: Coulomb friction torque on every arm joint"},
  {"twin.perturbation.latency_s", Number, 0, 0.5, "s", "per unit level: delay before a JointCommand or GripperCommand reaches the plant"},
  {"twin.perturbation.noise_rad", Number, 0, 0.5, "rad", "per unit level: std of the Gaussian noise on each reported joint position (velocity: this / physics step / 10)"},
  {"twin.mirror.horizon_s", Number, 0.002, 5, "s", "mirror twin: open-loop prediction horizon (one TwinDivergence per horizon)"},
  {"twin.mirror.enabled", Boolean, 0, 1, "", "heed run --processes starts heed-mirror beside the twin (as --mirror)"},
  {"twin.mirror.source", String, 0, 0, "", "what heed-mirror follows: heed (heed's JointState) or ros2 (sensor_msgs/JointState on rt/joint_states, deploy/ROS2.md)"},
  {"twin.ros2.domain_id", Integer, 0, 232, "", "DDS domain of the ROS 2 traffic (the robot's ROS_DOMAIN_ID)"},
  {"twin.ros2.publish", Boolean, 0, 1, "", "heed-twin also publishes its arm to ROS 2: rt/joint_states, rt/robot_description, rt/tf"},
  {"twin.ros2.publish_rate_hz", Number, 1, 1000, "Hz", "rate of the twin's ROS 2 joint states and transforms"},
  {"twin.ros2.joint_prefix", String, 0, 0, "", "the ROS 2 name of a joint is this prefix + its URDF name (unless twin.ros2.joint_names renames it)"},
  {"twin.ros2.joint_names", String, 0, 0, "", "ROS 2 names of URDF joints: 'urdf_name=ros_name,...'; empty = prefix + URDF name"},
  {"twin.ros2.republish", Boolean, 0, 1, "", "heed-mirror (source ros2) republishes the robot's state as heed's JointState: only where no heed twin publishes the arm"},
  {"twin.ros2.stale_s", Number, 0, 60, "s", "a ROS 2 joint state whose header.stamp is older than this (host clock) is refused as stale; 0 = no check"},

  // --- transport ---------------------------------------------------------------------
  {"transport.domain_id", Integer, 0, 232, "", "DDS domain (one per robot cell)"},
  {"transport.dds_config", String, 0, 0, "", "Cyclone DDS XML file, relative to the data root; loopback by default"},
  {"transport.liveliness_lease_s", Number, 0.005, 60, "s", "lease of safety-relevant writers"},
  {"transport.deadline_factor", Number, 1, 100, "1", "a reader's deadline is this many nominal periods"},

  // --- fail-safe and supervision --------------------------------------------------
  {"failsafe.enabled", Boolean, 0, 1, "", "the controller stops the arm when perception, the twin or the planner goes silent (real time only)"},
  {"failsafe.perception_timeout_s", Number, 0.01, 10, "s", "perception is silent when no SpatialFacts arrive for this long (DDS deadline)"},
  {"failsafe.twin_timeout_s", Number, 0.005, 10, "s", "the twin is silent when no JointState arrives for this long (DDS deadline)"},
  {"failsafe.liveliness_grace_s", Number, 0.01, 10, "s", "after a lost liveliness, a watched node that has not beaten for this long is dead"},
  {"failsafe.heartbeat_timeout_s", Number, 0.1, 600, "s", "a watched node whose heartbeat is older than this is silent (longer than the longest plan)"},
  {"failsafe.degraded_loss_fraction", Number, 0, 1, "", "the controller says it is degraded when more than this fraction of JointState samples went unseen in a second (or a deadline was missed)"},
  {"supervisor.max_restarts", Integer, 0, 100, "", "heed run restarts a crashed process at most this many times, then gives up and stops the cell"},
  {"supervisor.backoff_s", Number, 0, 60, "s", "delay before the first restart of a process; doubles after each crash, up to 8x"},

  // --- web ---------------------------------------------------------------------------
  {"web.bind_address", String, 0, 0, "", "address of the dashboard and Foxglove servers (127.0.0.1 by default)"},
  {"web.http_port", Integer, 0, 65535, "", "dashboard port"},
  {"web.foxglove_port", Integer, 0, 65535, "", "Foxglove WebSocket port"},
  {"web.stream_rate_hz", Number, 1, 240, "Hz", "max rate of the scene/attention stream per client"},
  {"web.client_queue_frames", Integer, 1, 10000, "frames", "bounded send queue per client"},
  {"web.client_unacked_frames", Integer, 0, 10000, "frames", "frames a dashboard may lag behind its last ack before new ones are dropped (0 = no ack flow control)"},
  {"web.token", String, 0, 0, "", "command token; empty = a random one printed at start-up"},
  {"web.client_rate_hz", Number, 0, 100000, "Hz", "inbound WebSocket messages per second per client (token bucket); 0 = no limit"},
  {"web.client_burst", Integer, 1, 100000, "messages", "messages a client may send at once; more than this many refused in a row closes it"},
};
// clang-format on
}  // namespace

std::span<const ParamSpec> registry() { return kRegistry; }

const ParamSpec* find_spec(std::string_view key) {
  for (const auto& spec : kRegistry)
    if (spec.key == key) return &spec;
  return nullptr;
}

}  // namespace heed::config
