// A Foxglove client (@foxglove/ws-protocol over the ws package) against the scripted
// system: serverInfo and advertise arrive, every channel has a JSON schema, and
// subscribed channels deliver messages that decode and match their schemas,
// including foxglove.SceneUpdate, and the arm for the 3D panel's URDF layer: the URDF
// on /robot_description, foxglove.FrameTransforms on /tf, foxglove.JointStates.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startSystem, requireWeb, schemaError, until } from './helpers.mjs';

const { FoxgloveClient } = requireWeb('@foxglove/ws-protocol');
const WebSocket = requireWeb('ws');

let system, client;
const seen = { serverInfo: [], channels: [], messages: new Map(), errors: [] };

before(async () => {
  system = await startSystem(['--autostart']);
  client = new FoxgloveClient({
    ws: new WebSocket(`ws://127.0.0.1:${system.foxglove_port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
  });
  client.on('serverInfo', (m) => seen.serverInfo.push(m));
  client.on('advertise', (channels) => seen.channels.push(...channels));
  client.on('error', (e) => seen.errors.push(String(e)));
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    const list = seen.messages.get(subscriptionId) ?? [];
    list.push({ timestamp, text: new TextDecoder().decode(data) });
    seen.messages.set(subscriptionId, list);
  });
});

after(async () => {
  client?.close();
  await system?.stop();
});

test('serverInfo and advertise arrive with a JSON schema per channel', async () => {
  await until(() => seen.serverInfo.length > 0 && seen.channels.length > 0, 10000, 'handshake');
  assert.equal(seen.serverInfo[0].name, 'heed');
  assert.ok(seen.serverInfo[0].sessionId);
  const topics = seen.channels.map((c) => c.topic);
  for (const t of ['heed/AttentionState', 'heed/WorldTruth', 'heed/JointState', 'heed/Event', '/scene', '/tf',
                   '/robot_description', '/joint_states'])
    assert.ok(topics.includes(t), `advertises ${t}`);
  for (const c of seen.channels) {
    assert.equal(c.encoding, 'json');
    assert.equal(c.schemaEncoding, 'jsonschema');
    assert.equal(JSON.parse(c.schema).type, 'object');
  }
  assert.equal(seen.channels.find((c) => c.topic === '/scene').schemaName, 'foxglove.SceneUpdate');
  assert.equal(seen.channels.find((c) => c.topic === '/tf').schemaName, 'foxglove.FrameTransforms');
  assert.equal(seen.channels.find((c) => c.topic === '/joint_states').schemaName, 'foxglove.JointStates');
  assert.equal(seen.channels.find((c) => c.topic === '/robot_description').schemaName, 'std_msgs/msg/String');
});

test('subscribed channels deliver messages that match their schemas', async () => {
  const wanted = ['heed/AttentionState', 'heed/WorldTruth', 'heed/JointState', 'heed/SpatialFacts', '/scene', '/tf',
                  '/joint_states'];
  const subs = new Map();
  for (const topic of wanted) {
    const channel = seen.channels.find((c) => c.topic === topic);
    subs.set(client.subscribe(channel.id), channel);
  }
  await until(() => [...subs.keys()].every((id) => (seen.messages.get(id) ?? []).length >= 3), 15000, 'messages');
  for (const [id, channel] of subs) {
    const schema = JSON.parse(channel.schema);
    for (const m of seen.messages.get(id)) {
      const value = JSON.parse(m.text);
      assert.equal(schemaError(schema, value), '', `${channel.topic} matches its schema`);
      assert.equal(typeof m.timestamp, 'bigint');
    }
  }
  const attention = seen.messages.get([...subs].find(([, c]) => c.topic === 'heed/AttentionState')[0]).at(-1);
  assert.equal(JSON.parse(attention.text).behaviours.length, 7);
  const scene = JSON.parse(seen.messages.get([...subs].find(([, c]) => c.topic === '/scene')[0]).at(-1).text);
  assert.ok(scene.entities.some((e) => e.id === 'robot' && e.spheres.length === 8));
  assert.ok(scene.entities.some((e) => e.id === 'human/alice' && e.arrows.length === 1));
  const tf = JSON.parse(seen.messages.get([...subs].find(([, c]) => c.topic === '/tf')[0]).at(-1).text);
  // world -> the URDF's root link, then one transform per URDF joint: a tree that
  // reaches the tool frame.
  assert.equal(tf.transforms[0].parent_frame_id, 'world');
  assert.equal(tf.transforms[0].child_frame_id, 'base_link');
  const parentOf = new Map(tf.transforms.map((t) => [t.child_frame_id, t.parent_frame_id]));
  const chain = ['tcp'];
  while (parentOf.has(chain.at(-1))) chain.push(parentOf.get(chain.at(-1)));
  assert.equal(chain.at(-1), 'world');
  assert.ok(chain.includes('lwr_link_4'), chain.join(' <- '));
  const joints = JSON.parse(seen.messages.get([...subs].find(([, c]) => c.topic === '/joint_states')[0]).at(-1).text);
  assert.deepEqual(joints.joints.slice(0, 7).map((j) => j.name), ['lwr_a1', 'lwr_a2', 'lwr_a3', 'lwr_a4', 'lwr_a5', 'lwr_a6', 'lwr_a7']);
  const arm = JSON.parse(seen.messages.get([...subs].find(([, c]) => c.topic === 'heed/JointState')[0]).at(-1).text);
  assert.ok(arm.position.every((q) => Number.isFinite(q)));
  // Unsubscribing stops the flow.
  const [firstId] = subs.keys();
  client.unsubscribe(firstId);
  await new Promise((r) => setTimeout(r, 200));
  const before = seen.messages.get(firstId).length;
  await new Promise((r) => setTimeout(r, 400));
  assert.equal(seen.messages.get(firstId).length, before);
  assert.deepEqual(seen.errors, []);
});

test('a late subscriber gets the URDF at once, as from a transient-local topic', async () => {
  const channel = seen.channels.find((c) => c.topic === '/robot_description');
  const id = client.subscribe(channel.id);
  await until(() => (seen.messages.get(id) ?? []).length >= 1, 10000, 'robot description');
  const value = JSON.parse(seen.messages.get(id)[0].text);
  assert.equal(schemaError(JSON.parse(channel.schema), value), '');
  assert.match(value.data, /<robot name="[^"]+"/);
  assert.match(value.data, /<joint name="lwr_a1" type="revolute">/);
  client.unsubscribe(id);
});

test('a client without the subprotocol is refused', async () => {
  const ws = new WebSocket(`ws://127.0.0.1:${system.foxglove_port}`);
  const status = await new Promise((resolve) => {
    ws.on('unexpected-response', (_req, res) => resolve(res.statusCode));
    ws.on('open', () => resolve('open'));
    ws.on('error', () => {});
  });
  assert.equal(status, 403);
});

test('a client offering only foxglove.sdk.v1 (the current SDK\'s name) is served', async () => {
  const ws = new WebSocket(`ws://127.0.0.1:${system.foxglove_port}`, ['foxglove.sdk.v1']);
  const sdk = new FoxgloveClient({ ws });
  const got = { serverInfo: [], channels: [], messages: [], errors: [] };
  sdk.on('serverInfo', (m) => got.serverInfo.push(m));
  sdk.on('advertise', (channels) => got.channels.push(...channels));
  sdk.on('error', (e) => got.errors.push(String(e)));
  sdk.on('message', ({ subscriptionId, data }) => got.messages.push({ subscriptionId, text: new TextDecoder().decode(data) }));
  try {
    await until(() => got.serverInfo.length > 0 && got.channels.length > 0, 10000, 'handshake');
    assert.equal(ws.protocol, 'foxglove.sdk.v1');
    assert.equal(got.serverInfo[0].name, 'heed');
    const topics = got.channels.map((c) => c.topic);
    for (const t of ['heed/AttentionState', 'heed/WorldTruth', 'heed/Event', '/scene', '/tf'])
      assert.ok(topics.includes(t), `advertises ${t}`);
    const channel = got.channels.find((c) => c.topic === 'heed/AttentionState');
    const id = sdk.subscribe(channel.id);
    const mine = () => got.messages.filter((m) => m.subscriptionId === id);
    await until(() => mine().length >= 3, 15000, 'messages');
    const value = JSON.parse(mine().at(-1).text);
    assert.equal(schemaError(JSON.parse(channel.schema), value), '');
    assert.equal(value.behaviours.length, 7);
    assert.deepEqual(got.errors, []);
  } finally {
    sdk.close();
  }
});
