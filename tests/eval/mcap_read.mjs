// Reads heed eval's per-trial MCAP logs with @mcap/core's indexed reader (the summary,
// chunk indexes and message indexes; zstd chunks through the zstd command) and prints
// one JSON line per file: messages per topic, channels, and the error if any.
//   node mcap_read.mjs FILE.mcap...     (HEED_WEB_DIR: web/, for node_modules)
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const webDir = process.env.HEED_WEB_DIR ?? path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../web');
const { McapIndexedReader } = createRequire(path.join(webDir, 'package.json'))('@mcap/core');

const decompressHandlers = {
  zstd: (data, size) => {
    const out = execFileSync('zstd', ['-d', '-c', '-q'], { input: data, maxBuffer: 1 << 30 });
    if (BigInt(out.length) !== size) throw new Error(`zstd: ${out.length} bytes, expected ${size}`);
    return new Uint8Array(out.buffer, out.byteOffset, out.length);
  },
};

for (const file of process.argv.slice(2)) {
  const bytes = readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const perTopic = {};
  let messages = 0, error = '', channels = 0, parsed = 0;
  try {
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    channels = reader.channelsById.size;
    const decoder = new TextDecoder();
    for await (const m of reader.readMessages()) {
      messages++;
      const topic = reader.channelsById.get(m.channelId)?.topic ?? `?${m.channelId}`;
      perTopic[topic] = (perTopic[topic] ?? 0) + 1;
      if (perTopic[topic] === 1) { JSON.parse(decoder.decode(m.data)); parsed++; }  // the first of each is JSON
    }
  } catch (e) {
    error = String(e.message ?? e);
  }
  console.log(JSON.stringify({ file: path.basename(file), messages, channels, parsed, error, per_topic: perTopic }));
}
