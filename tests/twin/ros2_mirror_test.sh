#!/usr/bin/env bash
# heed-mirror following a ROS 2 robot (twin.mirror.source = ros2), real processes over
# real DDS (loopback), the ROS 2 traffic and heed's on two domains of their own.
# ros2_probe (plain Cyclone C, the ROS 2 wire types) plays a sensor driver:
# sensor_msgs/JointState on rt/joint_states, best effort, the arm joints in a
# shuffled order with an extra joint among them, empty velocity, NaN effort, stamped
# with this host's clock. Then:
#   - heed's JointState (twin.ros2.republish: the mirror republishes what it follows) has the published
#     positions in URDF order, velocity 0, effort NaN; the mirror publishes
#     TwinDivergence windows from the robot's stamps;
#   - a message lacking arm joint lwr_a4 is refused: an Event names the joint, and
#     none of its positions reach heed;
#   - a message 5 s older than the host's clock (twin.ros2.stale_s = 0.5) is refused
#     as stale, with its age; nothing usable for longer than that is an Event too;
#   - the mirror is still running.
#
#   ros2_mirror_test.sh HEED_MIRROR HEED_ROS2_TOOL ROS2_PROBE
set -u
ROOT="${HEED_ROOT:?}"
MIRROR="$1"
TOOL="$2"
PROBE="$3"
source "$ROOT/tests/lib/harness.sh"
harness_init ros2-mirror
XML="$ROOT/deploy/dds/loopback.xml"
HEED_DOMAIN=$((1 + ($$ * 23 + 29) % 230))
ROS_DOMAIN=$((1 + (HEED_DOMAIN + 97) % 230))
echo "heed domain $HEED_DOMAIN, ROS 2 domain $ROS_DOMAIN"

"$TOOL" echo "$HEED_DOMAIN" 60 >"$WORK/echo.jsonl" 2>"$WORK/echo.log" &
echo_pid=$!
PIDS+=($echo_pid)
"$MIRROR" --source ros2 --domain "$HEED_DOMAIN" --set twin.ros2.domain_id=$ROS_DOMAIN \
  --set twin.ros2.stale_s=0.5 --set twin.ros2.republish=true >"$WORK/mirror.log" 2>&1 &
mirror_pid=$!
PIDS+=($mirror_pid)

# The arm: lwr_a1..a7 at 0.11, -0.22, ... in a shuffled order, a rail among them.
"$PROBE" joints "$ROS_DOMAIN" "$XML" 100 150 0 \
  lwr_a5=0.55 lwr_a2=-0.22 rail_joint=nan lwr_a7=0.77 lwr_a1=0.11 lwr_a4=-0.44 lwr_a6=-0.66 lwr_a3=0.33 \
  >"$WORK/probe-good.log" 2>&1 || fail "the probe could not publish (no subscriber?)"
# lwr_a4 missing.
"$PROBE" joints "$ROS_DOMAIN" "$XML" 100 50 0 \
  lwr_a1=0.91 lwr_a2=0.92 lwr_a3=0.93 lwr_a5=0.95 lwr_a6=0.96 lwr_a7=0.97 gripper_left_finger_joint=0.01 \
  >"$WORK/probe-missing.log" 2>&1 || fail "the probe could not publish the incomplete message"
# Complete but 5 s old: long enough (1.5 s) for the once-a-second refusal report.
"$PROBE" joints "$ROS_DOMAIN" "$XML" 100 150 5 \
  lwr_a1=0.81 lwr_a2=0.82 lwr_a3=0.83 lwr_a4=0.84 lwr_a5=0.85 lwr_a6=0.86 lwr_a7=0.87 \
  >"$WORK/probe-stale.log" 2>&1 || fail "the probe could not publish the stale message"
sleep 1
kill -0 $mirror_pid 2>/dev/null || fail "heed-mirror died"
kill -TERM $echo_pid 2>/dev/null; wait $echo_pid 2>/dev/null

node - "$WORK/echo.jsonl" <<'JS' || fail "what heed saw"
const fs = require('fs');
const lines = fs.readFileSync(process.argv[2], 'utf8').split('\n').filter(Boolean).map((l) => JSON.parse(l));
const fail = (why) => { console.log('FAIL: ' + why); process.exit(1); };
const states = lines.filter((l) => l.topic === 'JointState').map((l) => l.sample);
const events = lines.filter((l) => l.topic === 'Event').map((l) => l.sample);
const windows = lines.filter((l) => l.topic === 'TwinDivergence').map((l) => l.sample);
console.log(`${states.length} JointState, ${events.length} Event, ${windows.length} TwinDivergence`);
const want = [0.11, -0.22, 0.33, -0.44, 0.55, -0.66, 0.77];
const good = states.filter((s) => JSON.stringify(s.position) === JSON.stringify(want));
// Best effort on loopback: most of the 150 arrive; never more than were sent.
if (good.length < 50 || good.length > 150) fail(`${good.length} JointStates with the published arm (150 sent)`);
for (const s of good) {
  if (!s.velocity.every((v) => v === 0)) fail(`velocity ${s.velocity}, expected 0 (it was empty)`);
  if (!s.effort.every((v) => v === null)) fail(`effort ${s.effort}, expected NaN`);
}
const now = Date.now() * 1e6;
if (!(Math.abs(good[0].stamp_ns - now) < 60e9)) fail(`stamp_ns ${good[0].stamp_ns} is not this host's clock`);
const others = states.filter((s) => JSON.stringify(s.position) !== JSON.stringify(want));
if (others.length) fail(`${others.length} JointStates from refused messages, e.g. ${others[0].position}`);
const refused = events.filter((e) => e.kind === 'ros2_joint_state_refused');
const missing = refused.find((e) => /lacks arm joint\(s\) 'lwr_a4'/.test(e.detail));
if (!missing) fail('no refusal naming lwr_a4: ' + JSON.stringify(refused));
console.log('refused: ' + missing.detail);
const stale = refused.find((e) => /behind this host's clock/.test(e.detail));
if (!stale) fail('no refusal of the 5 s old message: ' + JSON.stringify(refused));
const age = Number(stale.detail.match(/is ([0-9.]+) s behind/)[1]);
if (!(age > 4.9 && age < 6)) fail(`stale by ${age} s, expected about 5`);
console.log('refused: ' + stale.detail);
if (refused.some((e) => e.level !== 'Warning' || e.source !== 'mirror')) fail('a refusal that is not a mirror warning');
// Over 2 s with nothing usable (the incomplete and the stale messages): said once.
const silent = events.filter((e) => e.kind === 'ros2_joint_states_stale');
if (silent.length < 1) fail('no ros2_joint_states_stale Event while nothing usable came');
console.log('stale: ' + silent[0].detail);
// 150 messages at 100 Hz: 1.5 s of robot time, one window per 0.1 s.
if (windows.length < 5) fail(`${windows.length} TwinDivergence windows over 1.5 s of robot time`);
for (const w of windows) if (!Number.isFinite(w.max_joint_error)) fail('a non-finite divergence');
console.log(`divergence over ${windows.length} windows: max joint error ` +
  `${Math.max(...windows.map((w) => w.max_joint_error)).toExponential(2)} rad`);
console.log('PASS: heed-mirror followed the ROS 2 robot and refused what it must');
JS
grep -q "following ROS 2 rt/joint_states on domain $ROS_DOMAIN" "$WORK/mirror.log" || fail "heed-mirror did not say what it follows"
echo "PASS"
