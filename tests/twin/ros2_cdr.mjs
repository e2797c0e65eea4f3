// An independent ROS 2 serialiser against heed's bytes (tests/twin/ros2_foxglove_test.sh):
// Foxglove's @foxglove/rosmsg2-serialization with the ROS 2 Humble definitions of
// @foxglove/rosmsg-msgs-common, which know nothing of heed's IDL.
//
//   node ros2_cdr.mjs decode DIR EXPECTED_JSON
//       decodes DIR/joint_states.cdr (sensor_msgs/JointState) and DIR/tf.cdr
//       (tf2_msgs/TFMessage), the bytes heed wrote as Cyclone received them, and
//       checks every field against EXPECTED_JSON (heed_ros2_tool write), bit for bit.
//   node ros2_cdr.mjs encode EXPECTED_JSON OUT.cdr OUT.json [SEED]
//       serialises a sensor_msgs/JointState as a ROS 2 driver would (the arm joints
//       of EXPECTED_JSON in a shuffled order, an extra joint, empty velocity) into
//       OUT.cdr, and writes what heed must read from it to OUT.json.
//   node ros2_cdr.mjs check READ_JSONL OUT.json
//       checks heed's reading of those bytes (heed_ros2_tool read).
//   node ros2_cdr.mjs trajectories DIR SENT_JSON NAMES RATE_HZ LEAD_NS
//       decodes DIR/traj-N.cdr (trajectory_msgs/JointTrajectory, as heed-mirror sent
//       heed's JointCommand to a robot; DIR/arrivals.txt their arrival times) and checks
//       them against the commands sent (heed_ros2_tool command): the arm's joint names
//       NAMES (comma-separated), a zero stamp, one point per motion command carrying
//       a sent command's position and velocity bit for bit, in the order sent, at most
//       RATE_HZ, reached LEAD_NS from now; then one trajectory without points (the stop).
// HEED_WEB_DIR: web/, for node_modules.
import { readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const webDir = process.env.HEED_WEB_DIR ?? path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../web');
const require = createRequire(path.join(webDir, 'package.json'));
const { MessageReader, MessageWriter } = require('@foxglove/rosmsg2-serialization');
const { ros2humble } = require('@foxglove/rosmsg-msgs-common');

const fail = (why) => {
  console.log('FAIL: ' + why);
  process.exit(1);
};

// The root definition and every complex type it uses, as the reader wants them.
function definitions(root) {
  const out = [];
  const seen = new Set();
  const visit = (name) => {
    if (seen.has(name)) return;
    seen.add(name);
    const d = ros2humble[name];
    if (!d) fail(`no ROS 2 definition of ${name}`);
    out.push(d);
    for (const f of d.definitions) if (f.isComplex) visit(f.type);
  };
  visit(root);
  return out;
}

// JSON has no NaN: null stands for it on heed's side.
const same = (a, b) => (a === null ? Number.isNaN(b) : Object.is(a, b));
function expectArray(what, got, want) {
  if (got.length !== want.length) fail(`${what}: ${got.length} values, expected ${want.length}`);
  for (let i = 0; i < want.length; ++i)
    if (!(typeof want[i] === 'number' || want[i] === null ? same(want[i], got[i]) : got[i] === want[i]))
      fail(`${what}[${i}] = ${got[i]}, expected ${want[i]}`);
}

function read(file, type) {
  const bytes = readFileSync(file);
  const reader = new MessageReader(definitions(type));
  const message = reader.readMessage(bytes);
  if (reader.lastReadHadTrailingBytes())
    fail(`${file}: ${bytes.length} bytes, ${type} used only ${reader.lastReadByteLength()} (the layouts differ)`);
  return { message, size: bytes.length };
}

const [mode, ...args] = process.argv.slice(2);
if (mode === 'decode') {
  const [dir, expectedFile] = args;
  const expected = JSON.parse(readFileSync(expectedFile, 'utf8'));
  const js = read(path.join(dir, 'joint_states.cdr'), 'sensor_msgs/JointState');
  const e = expected.joint_state;
  const m = js.message;
  if (m.header.stamp.sec !== e.sec || m.header.stamp.nanosec !== e.nanosec)
    fail(`stamp ${m.header.stamp.sec}.${m.header.stamp.nanosec}, expected ${e.sec}.${e.nanosec}`);
  if (m.header.frame_id !== e.frame_id) fail(`frame_id '${m.header.frame_id}', expected '${e.frame_id}'`);
  expectArray('name', m.name, e.name);
  expectArray('position', Array.from(m.position), e.position);
  expectArray('velocity', Array.from(m.velocity), e.velocity);
  expectArray('effort', Array.from(m.effort), e.effort);
  const tf = read(path.join(dir, 'tf.cdr'), 'tf2_msgs/TFMessage');
  const transforms = tf.message.transforms;
  if (transforms.length !== expected.tf.length) fail(`${transforms.length} transforms, expected ${expected.tf.length}`);
  expected.tf.forEach((want, i) => {
    const got = transforms[i];
    if (got.header.frame_id !== want.frame_id || got.child_frame_id !== want.child_frame_id)
      fail(`transform ${i}: ${got.header.frame_id} -> ${got.child_frame_id}, expected ${want.frame_id} -> ${want.child_frame_id}`);
    if (got.header.stamp.sec !== want.sec || got.header.stamp.nanosec !== want.nanosec) fail(`transform ${i}: stamp`);
    const t = got.transform;
    expectArray(`transform ${i} translation`, [t.translation.x, t.translation.y, t.translation.z], want.translation);
    expectArray(`transform ${i} rotation`, [t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w], want.rotation);
  });
  console.log(`PASS: Foxglove decoded heed's JointState (${js.size} bytes, ${m.name.length} joints) and ` +
    `TFMessage (${tf.size} bytes, ${transforms.length} transforms) field for field`);
} else if (mode === 'encode') {
  const [expectedFile, outCdr, outJson, seedArg] = args;
  const arm = JSON.parse(readFileSync(expectedFile, 'utf8')).joint_state.name.slice(0, 7);
  let seed = Number(seedArg ?? Date.now() % 100000);
  console.log(`shuffle seed ${seed}`);
  const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  const position = arm.map((_, i) => -1.2 + 0.37 * i + 1e-7 * (i + 1));
  const effort = arm.map((_, i) => 10 - 3.25 * i);
  const order = arm.map((_, i) => i);
  for (let i = order.length - 1; i > 0; --i) {
    const j = Math.floor(random() * (i + 1));
    [order[i], order[j]] = [order[j], order[i]];
  }
  const names = order.map((i) => arm[i]);
  names.splice(3, 0, 'rail_joint');
  const positions = order.map((i) => position[i]);
  positions.splice(3, 0, 0.75);
  const efforts = order.map((i) => effort[i]);
  efforts.splice(3, 0, 0);
  const message = {
    header: { stamp: { sec: 1765000321, nanosec: 987654321 }, frame_id: '' },
    name: names,
    position: Float64Array.from(positions),
    velocity: new Float64Array(0),
    effort: Float64Array.from(efforts),
  };
  const bytes = new MessageWriter(definitions('sensor_msgs/JointState')).writeMessage(message);
  writeFileSync(outCdr, bytes);
  writeFileSync(outJson, JSON.stringify({ names, stamp_ns: '1765000321987654321', position, effort }) + '\n');
  console.log(`encoded ${bytes.length} bytes: ${names.join(' ')}`);
} else if (mode === 'check') {
  const [readFile, outJson] = args;
  const want = JSON.parse(readFileSync(outJson, 'utf8'));
  const raw = readFileSync(readFile, 'utf8').split('\n').filter(Boolean);
  if (raw.length === 0) fail('heed read nothing from the replayed bytes');
  const got = JSON.parse(raw[0]);
  if (!got.ok) fail(`heed refused Foxglove's JointState: ${got.reason}`);
  expectArray('names as received', got.names, want.names);
  // Past 2^53: compared as text, not as a JavaScript number.
  const stamp = raw[0].match(/"stamp_ns":(-?\d+)/)?.[1];
  if (stamp !== want.stamp_ns) fail(`stamp_ns ${stamp}, expected ${want.stamp_ns}`);
  expectArray('heed position', got.position, want.position);
  expectArray('heed velocity', got.velocity, want.position.map(() => 0));
  expectArray('heed effort', got.effort, want.effort);
  console.log(`PASS: heed read Foxglove's JointState (${raw.length} received): the arm in URDF order`);
} else if (mode === 'trajectories') {
  const [dir, sentFile, namesArg, rateArg, leadArg] = args;
  const sent = JSON.parse(readFileSync(sentFile, 'utf8'));
  const names = namesArg.split(',');
  const rate = Number(rateArg), lead = Number(leadArg);
  const key = (a) => a.join(',');
  const index = new Map();
  sent.commands.forEach((c, i) => { if (c.mode === 'position') index.set(key(c.position), i); });
  const arrivals = readFileSync(path.join(dir, 'arrivals.txt'), 'utf8').split('\n').filter(Boolean).map(BigInt);
  const motion = [], stops = [];
  let last = -1;
  for (let n = 0; n < arrivals.length; ++n) {
    const m = read(path.join(dir, `traj-${n}.cdr`), 'trajectory_msgs/JointTrajectory').message;
    if (m.header.stamp.sec !== 0 || m.header.stamp.nanosec !== 0) fail(`trajectory ${n}: stamp not zero`);
    expectArray(`trajectory ${n} joint_names`, m.joint_names, names);
    if (m.points.length === 0) { stops.push(n); continue; }
    if (stops.length) fail(`trajectory ${n}: motion after the stop`);
    if (m.points.length !== 1) fail(`trajectory ${n}: ${m.points.length} points, expected 1`);
    const p = m.points[0];
    const i = index.get(key(Array.from(p.positions)));
    if (i === undefined) fail(`trajectory ${n}: positions ${Array.from(p.positions)} were never sent`);
    if (i <= last) fail(`trajectory ${n}: command ${i} after command ${last}`);
    last = i;
    expectArray(`trajectory ${n} velocities`, Array.from(p.velocities), sent.commands[i].velocity);
    if (p.accelerations.length || p.effort.length) fail(`trajectory ${n}: accelerations or effort given`);
    if (p.time_from_start.sec * 1e9 + p.time_from_start.nanosec !== lead)
      fail(`trajectory ${n}: time_from_start ${p.time_from_start.sec}.${p.time_from_start.nanosec}, expected ${lead} ns`);
    motion.push(n);
  }
  if (stops.length !== 1) fail(`${stops.length} trajectories without points, expected one (the stop)`);
  const moving = sent.commands.filter((c) => c.mode === 'position').length / 1000;  // s of motion commands
  if (motion.length > rate * moving * 1.05 + 2) fail(`${motion.length} motion trajectories in ${moving} s: more than ${rate} Hz`);
  if (motion.length < rate * moving * 0.5) fail(`${motion.length} motion trajectories in ${moving} s: under half of ${rate} Hz`);
  const latency_ms = Number(arrivals[stops[0]] - BigInt(sent.first_stop_ns)) / 1e6;
  console.log(`PASS: ${motion.length} motion trajectories in ${moving.toFixed(2)} s of commands (${(motion.length / moving).toFixed(1)} Hz), ` +
    `then the stop, ${latency_ms.toFixed(2)} ms after heed's first Stop command`);
  if (latency_ms > 50) fail(`the stop reached the robot ${latency_ms.toFixed(1)} ms after the Stop command`);
} else {
  fail('usage: ros2_cdr.mjs decode|encode|check|trajectories ...');
}
