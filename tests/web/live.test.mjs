// The dashboard against the real cell: `heed run` of a pick-and-place with a person
// standing by (tests/web/fixtures/live-inject.json, nothing scheduled) starts the twin,
// perception, planner, controller and web processes over DDS (real time, a DDS domain
// of this test's own), and headless Chromium drives the dashboard's controls. An
// injected event travels browser → heed-web (token, validation) → ScenarioControl over
// DDS → the Bullet twin, which makes the person act on it; the twin's answer comes back
// as the scenario status, and the person's motion in the streamed world truth. A bad
// event is refused by the twin with the reason, shown on the page.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { artifacts, TOKEN, until, sleep, launchChromium } from './helpers.mjs';

const HEED = process.env.HEED_BIN;

let launcher, log = '', browser, context, page, userDir, url;
const consoleErrors = [];

const freePort = () => new Promise((resolve, reject) => {
  const s = net.createServer();
  s.on('error', reject);
  s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
});

before(async () => {
  if (!HEED) throw new Error('HEED_BIN is not set (path of the heed executable)');
  const [http, foxglove] = [await freePort(), await freePort()];
  const domain = 150 + (process.pid % 80);
  const scenario = path.join(process.env.HEED_ROOT, 'tests/web/fixtures/live-inject.json');
  launcher = spawn(HEED, ['run', scenario, '--processes', '--realtime', '--http-port', String(http),
    '--foxglove-port', String(foxglove), '--set', `transport.domain_id=${domain}`, '--set', `web.token=${TOKEN}`],
  { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env } });
  launcher.stdout.on('data', (d) => { log += d; });
  launcher.stderr.on('data', (d) => { log += d; });
  url = `http://127.0.0.1:${http}`;
  await until(async () => {
    if (launcher.exitCode !== null) throw new Error(`heed run exited ${launcher.exitCode}:\n${log}`);
    try { return (await fetch(`${url}/api/info`)).ok; } catch { return false; }
  }, 60000, 'the dashboard of heed run');
  userDir = mkdtempSync(path.join(os.tmpdir(), 'heed-chromium-'));
  context = await launchChromium(userDir);
  page = context.pages()[0] ?? await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  await page.goto(`${url}/#token=${TOKEN}`);
});

after(async () => {
  await context?.close();
  if (userDir) rmSync(userDir, { recursive: true, force: true });
  if (launcher && launcher.exitCode === null) {
    const done = new Promise((r) => launcher.on('exit', r));
    launcher.kill('SIGINT');
    const timer = setTimeout(() => launcher.kill('SIGKILL'), 20000);
    await done;
    clearTimeout(timer);
  }
});

// World truth samples of one person, collected in the page over a WebSocket of its
// own (same origin as the dashboard), opened once: a fresh socket can take seconds to
// get its first frame on a loaded machine.
async function collect(person) {
  await page.evaluate((id) => {
    window.__samples = [];
    const ws = new WebSocket(`ws://${location.host}/ws`);
    ws.onmessage = (m) => {
      const msg = JSON.parse(m.data);
      const h = msg.type === 'frame' && msg.world?.humans?.find((x) => x.id === id);
      if (h) window.__samples.push({ wall: Date.now(), t: msg.world.stamp_ns / 1e9, x: h.pelvis.position[0], vx: h.pelvis_velocity[0] });
    };
  }, person);
}

// The samples that arrive in the next `ms`.
async function watch(ms) {
  const from = await page.evaluate(() => Date.now());
  await sleep(ms);
  return page.evaluate((t0) => window.__samples.filter((s) => s.wall >= t0), from);
}

test('the real cell runs and its person is streamed to the dashboard', async () => {
  await page.waitForSelector('[data-testid=connection].ok', { timeout: 60000 });
  await until(() => page.evaluate(() => window.heed.status?.state === 'running'), 60000, 'scenario running');
  await until(() => page.evaluate(() => window.heed.armLinks > 0), 60000, 'arm drawn');
  await collect('dana');
  await until(async () => (await watch(500)).length > 3, 30000, 'world frames with dana');
  const still = await watch(1000);
  assert.ok(Math.abs(still.at(-1).vx) < 0.05, `dana stands still (vx = ${still.at(-1).vx})`);
});

test('an injected walk_out makes the twin\'s person walk away', async () => {
  const from = await page.evaluate(() => Date.now());
  const t0 = Date.now();
  await page.selectOption('[data-testid=event-kind]', 'walk_out');
  await page.fill('[data-testid=event-human]', 'dana');
  await page.click('[data-testid=btn-inject]');
  await until(async () => (await page.textContent('[data-testid=reply]')).startsWith('accepted'), 30000, 'accepted by heed-web');
  const accepted = Date.now() - t0;
  const id = await page.evaluate(() => window.heed.lastReply.command_id);
  await until(async () => (await page.textContent('[data-testid=command-result]')) === `command ${id}: ok`, 30000,
    'the twin\'s answer');
  const answered = Date.now() - t0;
  await until(async () => (await page.textContent('[data-testid=events]')).includes('dana: walk_out'), 30000, 'injected event logged');
  // She walks 3 m out at 1 m/s and is then gone from the scene: look at every sample
  // since the click.
  await until(async () => (await page.evaluate((w) => window.__samples.filter((s) => s.wall >= w && s.vx > 0.5).length, from)) > 2,
    30000, 'dana walking away');
  const samples = await page.evaluate((w) => window.__samples.filter((s) => s.wall >= w), from);
  console.log(`accepted after ${accepted} ms, answered by the twin after ${answered} ms, ${samples.length} samples`);
  const fastest = Math.max(...samples.map((s) => s.vx));
  assert.ok(fastest > 0.8 && fastest < 1.2, `dana walks away from the robot at about 1 m/s (${fastest})`);
  assert.ok(Math.max(...samples.map((s) => s.x)) > samples[0].x + 0.5, 'and her distance grows');
});

test('an event the twin cannot apply is refused with its reason', async () => {
  await page.selectOption('[data-testid=event-kind]', 'look_away');
  await page.fill('[data-testid=event-human]', 'zoe');
  await page.click('[data-testid=btn-inject]');
  await until(async () => (await page.textContent('[data-testid=reply]')).startsWith('accepted'), 30000, 'accepted by heed-web');
  const id = await page.evaluate(() => window.heed.lastReply.command_id);
  await until(async () => (await page.textContent('[data-testid=command-result]')).startsWith(`command ${id}:`), 30000,
    'the twin\'s answer');
  assert.match(await page.textContent('[data-testid=command-result]'), /no human "zoe" in scenario live-inject \(humans: dana\)/);
  await page.screenshot({ path: path.join(artifacts, 'dashboard-live.png'), fullPage: true });
  assert.deepEqual(consoleErrors, []);
});
