// The dashboard in a real headless Chromium (playwright-core + Debian's chromium)
// against the scripted system: it loads with no console error, the 3-D view draws
// the arm, the timelines move while the scenario runs, the executive panel shows the
// streamed values, and a command with the token is accepted (the scenario starts)
// while one without it is refused with the reason. Screenshots go to the artefacts.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { startSystem, artifacts, TOKEN, until, launchChromium } from './helpers.mjs';


let system, browser, context, page, userDir;
const consoleErrors = [];

before(async () => {
  system = await startSystem(['--record-dir', artifacts]);
  userDir = mkdtempSync(path.join(os.tmpdir(), 'heed-chromium-'));
  context = await launchChromium(userDir);
  page = context.pages()[0] ?? await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  await page.goto(`${system.url}/`);
});

after(async () => {
  await context?.close();
  if (userDir) rmSync(userDir, { recursive: true, force: true });
  await system?.stop();
});

test('the dashboard loads, connects and draws the arm', async () => {
  await page.waitForSelector('[data-testid=connection].ok', { timeout: 10000 });
  await until(() => page.evaluate(() => window.heed.armLinks > 0), 10000, 'arm drawn');
  const links = await page.evaluate(() => window.heed.armLinks);
  assert.equal(links, 7, 'seven link capsules between eight link poses');
  const renderer = await page.evaluate(() => window.heed.renderer);
  assert.ok(['webgl', '2d'].includes(renderer));
  // The canvas is not blank: sample its pixels.
  const distinct = await page.evaluate(() => window.heed.scene.distinctColours());
  assert.ok(distinct > 5, `the 3-D view shows a scene (${distinct} colours)`);
});

test('a command without the token is refused with the reason', async () => {
  await page.fill('[data-testid=token]', '');
  await page.click('[data-testid=btn-start]');
  await until(async () => (await page.textContent('[data-testid=reply]')).startsWith('refused'), 5000, 'refusal');
  assert.match(await page.textContent('[data-testid=reply]'), /refused: a token is required/);
  await page.fill('[data-testid=token]', 'wrong');
  await page.click('[data-testid=btn-start]');
  await until(async () => (await page.textContent('[data-testid=reply]')).includes('wrong token'), 5000, 'wrong token');
  assert.equal((await page.evaluate(() => window.heed.status.state)), 'loaded', 'the scenario did not start');
});

test('a command with the token starts the scenario and the timelines move', async () => {
  await page.fill('[data-testid=token]', TOKEN);
  await page.click('[data-testid=btn-start]');
  await until(async () => (await page.textContent('[data-testid=reply]')).startsWith('accepted'), 5000, 'accepted');
  await until(() => page.evaluate(() => window.heed.status?.state === 'running'), 5000, 'running');
  assert.match(await page.textContent('[data-testid=scenario-status]'), /running/);
  const first = await page.evaluate(() => window.heed.attention.summary());
  // 150 ticks more than when `first` was taken (the count may already be past 150: the
  // test read the timeline again at once and saw it unmoved, on a busy machine in CI).
  const ticks0 = await page.evaluate(() => window.heed.ticks);
  await until(() => page.evaluate((t0) => window.heed.ticks > t0 + 150, ticks0), 10000, 'ticks');
  const second = await page.evaluate(() => window.heed.attention.summary());
  assert.equal(second.length, 7);
  assert.ok(second[0].lastTime > (first[0].lastTime ?? -1), `the timeline advanced (${JSON.stringify(first[0])} -> ${JSON.stringify(second[0])})`);
  assert.ok(second.some((r) => r.activations > 5), 'activations are drawn');
  assert.ok(second.some((r) => r.releases > 0), 'releases are drawn');
  // The executive panel shows the streamed attention state.
  await until(async () => /Pick|Place|Give|Receive/.test(await page.textContent('[data-testid=exec-state]')), 5000, 'state');
  assert.match(await page.textContent('[data-testid=exec-task]'), /alice/);
  await until(async () => /K_new_old/.test(await page.textContent('[data-testid=exec-reason]')), 10000, 'switch reason');
  const alpha = Number(await page.textContent('[data-testid=exec-alpha]'));
  assert.ok(alpha >= 0 && alpha <= 1);
  assert.ok(await page.evaluate(() => window.heed.events > 0), 'events are logged');
  // The story switches task every 4 s of its time; the switch at its start may have
  // come before this page connected (last_switch still names it, the event log not).
  await until(async () => (await page.textContent('[data-testid=events]')).includes('task_switch'), 15000, 'task_switch event');
});

test('bad parameter edits are refused with the validator message', async () => {
  await page.selectOption('[data-testid=param]', 'clock.real_time_factor');
  await page.fill('[data-testid=param-value]', '1000');
  await page.click('[data-testid=btn-param]');
  await until(async () => (await page.textContent('[data-testid=reply]')).startsWith('refused'), 5000, 'refusal');
  assert.match(await page.textContent('[data-testid=reply]'), /clock\.real_time_factor/);
});

test('speed, event injection and recording are accepted from the controls', async () => {
  await page.fill('[data-testid=speed]', '0.5');
  await page.click('[data-testid=btn-speed]');
  await until(async () => (await page.textContent('[data-testid=reply]')).startsWith('accepted'), 5000, 'speed');
  await page.fill('[data-testid=event-human]', 'alice');
  await page.click('[data-testid=btn-inject]');
  await until(async () => (await page.textContent('[data-testid=events]')).includes('InjectEvent'), 5000, 'inject');
  await page.click('[data-testid=btn-record-start]');
  await until(async () => (await page.textContent('[data-testid=events]')).includes('recording to'), 5000, 'recording');
  await page.waitForTimeout(500);
  await page.click('[data-testid=btn-record-stop]');
  await until(async () => /saved \d+ messages/.test(await page.textContent('[data-testid=events]')), 5000, 'saved');
});

test('no console errors, screenshot saved', async () => {
  await page.check('#costmap-toggle');
  await page.waitForTimeout(600);
  const file = path.join(artifacts, 'dashboard.png');
  await page.screenshot({ path: file, fullPage: true });
  assert.deepEqual(consoleErrors, []);
});
