// Side-by-side runs on the dashboard, in a real headless Chromium against
// the scripted system: with a mirror twin publishing TwinDivergence (--mirror) the
// mirror's arm is drawn over the robot's (translucent) and the divergence plot
// appears; without one, neither is shown. Waits on counts, never on one sample.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { startSystem, artifacts, until, launchChromium } from './helpers.mjs';


let withMirror, without, context, userDir;
const consoleErrors = [];

async function open(system) {
  const page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  await page.goto(`${system.url}/`);
  await page.waitForSelector('[data-testid=connection].ok', { timeout: 45000 });
  await until(() => page.evaluate(() => window.heed.armLinks > 0), 45000, 'arm drawn');
  return page;
}

before(async () => {
  withMirror = await startSystem(['--mirror', '--autostart']);
  without = await startSystem(['--autostart']);
  userDir = mkdtempSync(path.join(os.tmpdir(), 'heed-chromium-'));
  context = await launchChromium(userDir);
});

after(async () => {
  await context?.close();
  if (userDir) rmSync(userDir, { recursive: true, force: true });
  await withMirror?.stop();
  await without?.stop();
});

test('with a mirror twin: its arm is overlaid and the divergence is plotted', async () => {
  const page = await open(withMirror);
  await until(() => page.evaluate(() => window.heed.divergences >= 3), 45000, 'three divergence frames');
  await until(() => page.evaluate(() => window.heed.mirrorLinks > 0), 45000, 'mirror arm drawn');
  assert.equal(await page.evaluate(() => window.heed.mirrorLinks), 7, 'seven capsules between eight predicted links');
  const d = await page.evaluate(() => window.heed.lastDivergence);
  assert.equal(d.predicted_links.length, 8);
  assert.ok(d.max_joint_error > 0 && d.end_effector_error > 0);
  assert.ok(await page.isVisible('[data-testid=divergence-block]'), 'the divergence block is shown');
  assert.ok(await page.isVisible('[data-testid=divergence] canvas'), 'the plot is drawn');
  await page.screenshot({ path: path.join(artifacts, 'dashboard-mirror.png'), fullPage: true });
  await page.close();
});

test('without a mirror twin: no overlay, no divergence block', async () => {
  const page = await open(without);
  await page.waitForTimeout(1500);
  assert.equal(await page.evaluate(() => window.heed.divergences), 0);
  assert.equal(await page.evaluate(() => window.heed.mirrorLinks), 0);
  assert.equal(await page.isVisible('[data-testid=divergence-block]'), false);
  await page.close();
});

test('no console errors', () => {
  assert.deepEqual(consoleErrors, []);
});
