// A Foxglove client (@foxglove/ws-protocol over the ws package) against the scripted
// system: serverInfo and advertise arrive, every channel has a JSON schema, and
// subscribed channels deliver messages that decode and match their schemas,
// including foxglove.SceneUpdate and foxglove.FrameTransform.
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
  for (const t of ['heed/AttentionState', 'heed/WorldTruth', 'heed/JointState', 'heed/Event', '/scene', '/tf'])
    assert.ok(topics.includes(t), `advertises ${t}`);
  for (const c of seen.channels) {
    assert.equal(c.encoding, 'json');
    assert.equal(c.schemaEncoding, 'jsonschema');
    assert.equal(JSON.parse(c.schema).type, 'object');
  }
  assert.equal(seen.channels.find((c) => c.topic === '/scene').schemaName, 'foxglove.SceneUpdate');
  assert.equal(seen.channels.find((c) => c.topic === '/tf').schemaName, 'foxglove.FrameTransform');
});

test('subscribed channels deliver messages that match their schemas', async () => {
  const wanted = ['heed/AttentionState', 'heed/WorldTruth', 'heed/JointState', 'heed/SpatialFacts', '/scene', '/tf'];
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
  assert.equal(tf.parent_frame_id, 'world');
  // Unsubscribing stops the flow.
  const [firstId] = subs.keys();
  client.unsubscribe(firstId);
  await new Promise((r) => setTimeout(r, 200));
  const before = seen.messages.get(firstId).length;
  await new Promise((r) => setTimeout(r, 400));
  assert.equal(seen.messages.get(firstId).length, before);
  assert.deepEqual(seen.errors, []);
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
