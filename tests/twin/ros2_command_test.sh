#!/usr/bin/env bash
# heed-mirror commanding the ROS 2 robot it follows (twin.ros2.command_out), real
# processes over real DDS (loopback), heed's traffic and the ROS 2 traffic on two
# domains of their own:
#   - heed_ros2_tool plays heed's controller: JointCommand at 1 kHz on heed's domain,
#     motion for 2 s, then Stop;
#   - ros2_probe (plain Cyclone C, the ROS 2 wire types) plays the robot's
#     joint_trajectory_controller: it takes trajectory_msgs/JointTrajectory on
#     rt/arm_controller/joint_trajectory (twin.ros2.command_topic);
#   - Foxglove's @foxglove/rosmsg2-serialization decodes every trajectory (an
#     independent ROS 2 serialiser): the arm's joint names, one point per motion
#     command with a sent position and velocity bit for bit, in order, at most
#     twin.ros2.command_rate_hz, time_from_start twin.ros2.command_lead_s; then
#     exactly one trajectory without points (the stop), within 50 ms of heed's Stop;
#   - heed-mirror says, when it starts, that heed's monitor is not a certified safety
#     function; twin.ros2.command_out with source heed, or a topic that is not a ROS
#     name, is refused before anything starts.
#
#   ros2_command_test.sh HEED_MIRROR HEED_ROS2_TOOL ROS2_PROBE
set -u
ROOT="${HEED_ROOT:?}"
MIRROR="$1"
TOOL="$2"
PROBE="$3"
source "$ROOT/tests/lib/harness.sh"
harness_init ros2-command
XML="$ROOT/deploy/dds/loopback.xml"
export HEED_WEB_DIR="$ROOT/web"
HEED_DOMAIN=$((1 + ($$ * 17 + 43) % 230))
ROS_DOMAIN=$((1 + (HEED_DOMAIN + 101) % 230))
echo "heed domain $HEED_DOMAIN, ROS 2 domain $ROS_DOMAIN"

"$MIRROR" --source heed --domain "$HEED_DOMAIN" --set twin.ros2.command_out=true >"$WORK/refused-source.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "command_out with source heed exited $rc, expected 2"
grep -q "twin.ros2.command_out needs twin.mirror.source = ros2" "$WORK/refused-source.log" || fail "no reason given"
"$MIRROR" --source ros2 --domain "$HEED_DOMAIN" --set twin.ros2.command_out=true \
  --set twin.ros2.command_topic=arm_controller >"$WORK/refused-topic.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "a command_topic without '/' exited $rc, expected 2"
grep -q "twin.ros2.command_topic = 'arm_controller'" "$WORK/refused-topic.log" || fail "the topic is not named"

RATE=100
LEAD=0.02
"$MIRROR" --source ros2 --domain "$HEED_DOMAIN" --set twin.ros2.domain_id=$ROS_DOMAIN \
  --set twin.ros2.command_out=true --set twin.ros2.command_topic=/arm_controller/joint_trajectory \
  --set twin.ros2.command_rate_hz=$RATE --set twin.ros2.command_lead_s=$LEAD >"$WORK/mirror.log" 2>&1 &
PIDS+=($!)
mkdir -p "$WORK/traj"
"$PROBE" trajectories "$ROS_DOMAIN" "$XML" rt/arm_controller/joint_trajectory "$WORK/traj" 6 >"$WORK/probe.log" 2>&1 &
probe=$!
PIDS+=($probe)
sleep 1  # both matched on their domains
"$TOOL" command "$HEED_DOMAIN" 3 "$WORK/sent.json" >"$WORK/tool.log" 2>&1 || fail "heed_ros2_tool command"
wait $probe || fail "the probe received no trajectory"
node "$ROOT/tests/twin/ros2_cdr.mjs" trajectories "$WORK/traj" "$WORK/sent.json" \
  lwr_a1,lwr_a2,lwr_a3,lwr_a4,lwr_a5,lwr_a6,lwr_a7 $RATE 20000000 || fail "the trajectories"
grep -q "is not a certified safety function" "$WORK/mirror.log" || fail "heed-mirror did not say its monitor is not certified"
echo "PASS"
