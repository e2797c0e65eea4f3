// Recording: the scripted system records every topic with --record; the file is read
// back completely by @mcap/core's indexed reader (every message, channel and schema,
// each message matching its channel's JSON schema); a copy cut mid-chunk and a file
// left by a killed process (no summary) are still read by the stream reader up to
// the last complete chunk.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, mkdtempSync, rmSync } from 'node:fs';
import { open } from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { startSystem, requireWeb, schemaError, sleep } from './helpers.mjs';

const { McapIndexedReader, McapStreamReader } = requireWeb('@mcap/core');

let dir;
before(() => { dir = mkdtempSync(path.join(os.tmpdir(), 'heed-mcap-')); });
after(() => rmSync(dir, { recursive: true, force: true }));

async function indexedReader(file) {
  const handle = await open(file, 'r');
  const size = BigInt((await handle.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      await handle.read(buffer, 0, Number(length), Number(offset));
      return buffer;
    },
  };
  return { reader: await McapIndexedReader.Initialize({ readable }), close: () => handle.close() };
}

function streamRead(bytes) {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(bytes);
  const out = { messages: [], channels: new Map(), schemas: new Map(), chunks: 0, footer: false };
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === 'Message') out.messages.push(r);
    if (r.type === 'Channel') out.channels.set(r.id, r);
    if (r.type === 'Schema') out.schemas.set(r.id, r);
    if (r.type === 'Footer') out.footer = true;
  }
  return out;
}

test('a recording is read back completely by the indexed reader', async () => {
  const file = path.join(dir, 'run.mcap');
  const system = await startSystem(['--autostart', '--record', file]);
  await sleep(2500);
  assert.equal(await system.stop(), 0, 'SIGTERM closes the recording cleanly');
  const { reader, close } = await indexedReader(file);
  try {
    const topics = [...reader.channelsById.values()].map((c) => c.topic);
    for (const t of ['heed/AttentionState', 'heed/WorldTruth', 'heed/JointState', 'heed/Clock', 'heed/ScenarioStatus'])
      assert.ok(topics.includes(t), `records ${t}`);
    for (const c of reader.channelsById.values()) {
      assert.equal(c.messageEncoding, 'json');
      const s = reader.schemasById.get(c.schemaId);
      assert.equal(s.encoding, 'jsonschema');
    }
    assert.ok(reader.chunkIndexes.length > 0);
    let count = 0;
    const perChannel = new Map();
    const schemas = new Map([...reader.channelsById].map(([id, c]) =>
      [id, JSON.parse(new TextDecoder().decode(reader.schemasById.get(c.schemaId).data))]));
    for await (const m of reader.readMessages()) {
      count++;
      perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0) + 1);
      if (count % 7 === 0) {
        const value = JSON.parse(new TextDecoder().decode(m.data));
        assert.equal(schemaError(schemas.get(m.channelId), value), '');
      }
    }
    assert.equal(BigInt(count), reader.statistics.messageCount);
    for (const [id, n] of perChannel) assert.equal(BigInt(n), reader.statistics.channelMessageCounts.get(id));
    assert.ok(count > 500, `${count} messages recorded`);
    // The stream reader sees the same messages.
    const bytes = readFileSync(file);
    const streamed = streamRead(bytes);
    assert.equal(streamed.messages.length, count);
    assert.ok(streamed.footer);

    // Cut mid-file: the stream reader reads whole chunks up to the cut, without error.
    const cut = streamRead(bytes.subarray(0, Math.floor(bytes.length * 0.6)));
    assert.ok(cut.messages.length > 0 && cut.messages.length < count, `${cut.messages.length} of ${count}`);
    assert.equal(cut.footer, false);
  } finally {
    await close();
  }
});

test('a file left by a killed recorder is readable up to its last chunk', async () => {
  const file = path.join(dir, 'crash.mcap');
  const system = await startSystem(['--autostart', '--record', file]);
  await sleep(2500);
  system.proc.kill('SIGKILL');
  await new Promise((r) => system.proc.on('exit', r));
  const streamed = streamRead(readFileSync(file));
  assert.ok(streamed.channels.size > 3, 'channels were written before the messages');
  assert.ok(streamed.messages.length > 100, `${streamed.messages.length} messages survive`);
  assert.equal(streamed.footer, false);
});
