#!/usr/bin/env bash
# heed-twin's arm to ROS 2 (twin.ros2.publish), real processes over real DDS
# (loopback; heed's and the ROS 2 traffic on domains of their own). A paused twin
# (its arm at the scenario's start posture) publishes; ros2_probe, a ROS 2 tool in
# plain Cyclone C on the ROS 2 wire types, subscribes as rviz would and gets:
#   - rt/joint_states: the 7 arm joints and the 2 finger joints by their URDF names,
#     the arm at the rest posture (A2 30 deg, A4 90 deg, A6 60 deg), stamped with
#     this host's clock;
#   - rt/robot_description (transient local: the probe joins after it was written):
#     the URDF, byte for byte;
#   - rt/tf: one transform per URDF joint, parent link -> child link; every fixed
#     joint's is its URDF origin.
#
#   ros2_twin_test.sh HEED_TWIN ROS2_PROBE
set -u
ROOT="${HEED_ROOT:?}"
TWIN="$1"
PROBE="$2"
source "$ROOT/tests/lib/harness.sh"
harness_init ros2-twin
XML="$ROOT/deploy/dds/loopback.xml"
HEED_DOMAIN=$((1 + ($$ * 29 + 13) % 230))
ROS_DOMAIN=$((1 + (HEED_DOMAIN + 101) % 230))
echo "heed domain $HEED_DOMAIN, ROS 2 domain $ROS_DOMAIN"

"$TWIN" --scenario pick-and-place --paused --set transport.domain_id=$HEED_DOMAIN \
  --set twin.ros2.publish=true --set twin.ros2.domain_id=$ROS_DOMAIN >"$WORK/twin.log" 2>&1 &
PIDS+=($!)
sleep 1  # robot_description is then written before the probe exists: transient local must deliver it
"$PROBE" capture "$ROS_DOMAIN" "$XML" "$WORK" 20 >"$WORK/probe.log" 2>&1 || fail "the probe did not get all three topics"
cmp -s "$WORK/robot_description.txt" "$ROOT/core/models/lwr4.urdf" || fail "robot_description is not the URDF"

node - "$WORK" "$ROOT/core/models/lwr4.urdf" <<'JS' || fail "what ROS 2 saw"
const fs = require('fs');
const [dir, urdfFile] = process.argv.slice(2);
const fail = (why) => { console.log('FAIL: ' + why); process.exit(1); };
const js = JSON.parse(fs.readFileSync(dir + '/joint_states.json', 'utf8'));
const tf = JSON.parse(fs.readFileSync(dir + '/tf.json', 'utf8')).transforms;
const urdf = fs.readFileSync(urdfFile, 'utf8');
const names = ['lwr_a1', 'lwr_a2', 'lwr_a3', 'lwr_a4', 'lwr_a5', 'lwr_a6', 'lwr_a7',
  'gripper_left_finger_joint', 'gripper_right_finger_joint'];
if (JSON.stringify(js.name) !== JSON.stringify(names)) fail(`joint names ${js.name}`);
if (js.position.length !== 9 || js.velocity.length !== 9 || js.effort.length !== 9) fail('one value per joint');
const rest = [0, 30, 0, 90, 0, 60, 0].map((d) => (d * Math.PI) / 180);
rest.forEach((q, i) => {
  if (!(Math.abs(js.position[i] - q) < 0.01)) fail(`${names[i]} at ${js.position[i]} rad, rest is ${q}`);
});
const stamp = js.sec + js.nanosec * 1e-9;
if (!(Math.abs(stamp - Date.now() / 1000) < 60)) fail(`stamp ${stamp} is not this host's clock`);
// Every URDF joint, parent -> child, in the URDF's terms.
const joints = [...urdf.matchAll(/<joint name="([^"]+)" type="([^"]+)">([\s\S]*?)<\/joint>/g)].map((m) => ({
  name: m[1], type: m[2],
  parent: m[3].match(/<parent link="([^"]+)"/)[1], child: m[3].match(/<child link="([^"]+)"/)[1],
  xyz: (m[3].match(/<origin[^>]*xyz="([^"]+)"/) || [, '0 0 0'])[1].trim().split(/\s+/).map(Number),
}));
if (tf.length !== joints.length) fail(`${tf.length} transforms for ${joints.length} URDF joints`);
for (const j of joints) {
  const t = tf.find((x) => x.child_frame_id === j.child);
  if (!t) fail(`no transform to ${j.child}`);
  if (t.frame_id !== j.parent) fail(`${j.child} in ${t.frame_id}, URDF parent ${j.parent}`);
  if (j.type === 'fixed' || j.type === 'revolute') {
    // A revolute joint rotates about its own origin: the translation is the origin's.
    j.xyz.forEach((v, k) => {
      if (!(Math.abs(t.transform[k] - v) < 1e-9)) fail(`${j.name}: translation ${t.transform.slice(0, 3)}, URDF origin ${j.xyz}`);
    });
  }
  const r = t.transform.slice(3);
  if (!(Math.abs(Math.hypot(...r) - 1) < 1e-9)) fail(`${j.name}: rotation not a unit quaternion`);
}
const a4 = tf.find((x) => x.child_frame_id === joints.find((j) => j.name === 'lwr_a4').child).transform.slice(3);
// lwr_a4 turns about y with no rotation in its origin: (0, sin(q/2), 0, cos(q/2)).
const q4 = js.position[3];
const w4 = [0, Math.sin(q4 / 2), 0, Math.cos(q4 / 2)];
if (!a4.every((v, k) => Math.abs(v - w4[k]) < 2e-3)) fail(`lwr_a4 rotation ${a4}, expected ${w4} at q = ${q4}`);
console.log(`${js.name.length} joints, ${tf.length} transforms; lwr_a4 rotation ${a4.map((v) => v.toFixed(4))}`);
console.log('PASS: ROS 2 saw heed-twin\'s arm');
JS
echo "PASS"
