// Shared by the Node test suites: start the scripted system (tests/web/scripted_system.cpp)
// on ephemeral ports and load the npm packages from web/node_modules.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const webDir = process.env.HEED_WEB_DIR ?? path.resolve(here, '../../web');
export const requireWeb = createRequire(path.join(webDir, 'package.json'));
export const artifacts = process.env.HEED_TEST_ARTIFACTS ?? path.resolve(here, '../../build/test-artifacts/web');
mkdirSync(artifacts, { recursive: true });

export const TOKEN = 'test-token-0123';

export async function startSystem(extra = []) {
  const exe = process.env.HEED_WEB_SCRIPTED;
  if (!exe) throw new Error('HEED_WEB_SCRIPTED is not set (path of web_scripted_system)');
  const proc = spawn(exe, ['--http-port', '0', '--foxglove-port', '0', '--token', TOKEN, '--ready-json', ...extra],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  const ready = await new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error('scripted system did not start: ' + stderr)), 20000);
    proc.stdout.on('data', (d) => {
      out += d;
      const nl = out.indexOf('\n');
      if (nl >= 0) { clearTimeout(timer); resolve(JSON.parse(out.slice(0, nl))); }
    });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`exited ${code}: ${stderr}`)); });
  });
  return {
    ...ready,
    proc,
    stderr: () => stderr,
    url: `http://127.0.0.1:${ready.http_port}`,
    async stop() {
      if (proc.exitCode !== null) return proc.exitCode;
      const done = new Promise((r) => proc.on('exit', (code, signal) => r(code ?? signal)));
      proc.kill('SIGTERM');
      return done;
    },
  };
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export async function until(fn, timeoutMs = 10000, what = 'condition') {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error('timed out waiting for ' + what);
    await sleep(50);
  }
}

// The JSON Schema keywords that heed's schemas use (type, properties, required,
// items, minItems, maxItems, enum): returns "" or where `value` breaks `schema`.
export function schemaError(schema, value, at = '$') {
  const t = schema.type;
  if (t === 'object') {
    if (typeof value !== 'object' || value === null || Array.isArray(value)) return `${at}: not an object`;
    for (const k of schema.required ?? []) if (!(k in value)) return `${at}: missing ${k}`;
    for (const [k, v] of Object.entries(value)) {
      if (schema.properties && !(k in schema.properties)) return `${at}: unexpected ${k}`;
      const e = schema.properties ? schemaError(schema.properties[k], v, `${at}.${k}`) : '';
      if (e) return e;
    }
  } else if (t === 'array') {
    if (!Array.isArray(value)) return `${at}: not an array`;
    if (schema.minItems !== undefined && value.length < schema.minItems) return `${at}: too short`;
    if (schema.maxItems !== undefined && value.length > schema.maxItems) return `${at}: too long`;
    for (let i = 0; i < value.length; ++i) {
      const e = schema.items ? schemaError(schema.items, value[i], `${at}[${i}]`) : '';
      if (e) return e;
    }
  } else if (t === 'string') {
    if (typeof value !== 'string') return `${at}: not a string`;
  } else if (t === 'integer') {
    if (!Number.isInteger(value)) return `${at}: not an integer`;
  } else if (t === 'number') {
    if (typeof value !== 'number') return `${at}: not a number`;
  } else if (t === 'boolean') {
    if (typeof value !== 'boolean') return `${at}: not a boolean`;
  }
  if (schema.enum && !schema.enum.includes(value)) return `${at}: ${JSON.stringify(value)} not in enum`;
  return '';
}

// Debian's headless Chromium with the flags every browser test uses, in a fresh
// user-data-dir (the caller removes it).
export async function launchChromium(userDir) {
  const { chromium } = requireWeb('playwright-core');
  return chromium.launchPersistentContext(userDir, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run', '--enable-unsafe-swiftshader'],
    viewport: { width: 1400, height: 1000 },
  });
}
