// Reads an MCAP file with @mcap/core's stream reader (CRCs checked), as far as it is
// complete, and prints one JSON summary line: messages per topic, chunks, whether the
// footer was reached, whether reading stopped on an error, and the numbered probe
// Events (record_probe.cpp) found: how many, the highest, and the first gap.
//   node record_read.mjs FILE.mcap     (HEED_WEB_DIR: web/, for node_modules)
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const webDir = process.env.HEED_WEB_DIR ?? path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../web');
const { McapStreamReader } = createRequire(path.join(webDir, 'package.json'))('@mcap/core');

const bytes = readFileSync(process.argv[2]);
const reader = new McapStreamReader({ validateCrcs: true });
reader.append(bytes);
const channels = new Map();
const perTopic = {};
const probe = new Set();
let chunks = 0, footer = false, error = '', messages = 0;
const decoder = new TextDecoder();
try {
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === 'Channel') channels.set(r.id, r.topic);
    if (r.type === 'Chunk') chunks++;  // (the stream reader decompresses chunks itself)
    if (r.type === 'Footer') footer = true;
    if (r.type === 'Message') {
      messages++;
      const topic = channels.get(r.channelId) ?? `?${r.channelId}`;
      perTopic[topic] = (perTopic[topic] ?? 0) + 1;
      if (topic === 'heed/Event') {
        const e = JSON.parse(decoder.decode(r.data));
        if (e.source === 'record_probe') probe.add(Number(e.detail));
      }
    }
  }
} catch (e) {
  error = String(e.message ?? e);
}
let gap = -1;
const max = probe.size ? Math.max(...probe) : -1;
for (let i = 0; i <= max; i++) if (!probe.has(i)) { gap = i; break; }
console.log(JSON.stringify({ bytes: bytes.length, messages, chunks, footer, error, channels: channels.size,
  probe_count: probe.size, probe_max: max, probe_first_gap: gap, per_topic: perTopic }));
