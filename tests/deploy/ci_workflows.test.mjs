// The example CI pipelines of deploy/ci/ parse as YAML and call what the repository
// provides: the scenario check, run-scenarios.sh with --junit and --record, the
// JUnit reports published and the MCAP logs of failed runs kept. (They cannot run
// here: deploy/ci/README.md.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const root = process.env.HEED_ROOT;
const require = createRequire(path.join(root, 'web', 'package.json'));
const YAML = require('yaml');
const read = (f) => YAML.parse(fs.readFileSync(path.join(root, 'deploy', 'ci', f), 'utf8'), { strict: true });

test('github-actions.yml', () => {
  const wf = read('github-actions.yml');
  assert.ok(wf.on.push !== undefined && wf.on.pull_request !== undefined);
  const steps = wf.jobs.scenarios.steps;
  const runs = steps.filter((s) => s.run).map((s) => s.run);
  assert.ok(runs.includes('./deploy/install-deps.sh'));
  assert.ok(runs.includes('./build/bin/heed scenario check scenarios/*.json'));
  assert.ok(runs.includes('./deploy/ci/run-scenarios.sh scenarios/*.json'));
  const reporter = steps.find((s) => (s.uses ?? '').startsWith('dorny/test-reporter'));
  assert.equal(reporter.with.reporter, 'java-junit');
  assert.equal(reporter.with.path, 'results/*.xml');
  const mcap = steps.find((s) => s.with?.name === 'failed-run-mcap');
  assert.equal(mcap.if, '${{ failure() }}');
  assert.equal(mcap.with.path, 'results/*.mcap');
});

test('gitlab-ci.yml', () => {
  const ci = read('gitlab-ci.yml');
  assert.deepEqual(ci.stages, ['build', 'test']);
  assert.ok(ci.default.before_script.includes('./deploy/install-deps.sh'));
  assert.ok(ci['scenario-check'].script.includes('./build/bin/heed scenario check scenarios/*.json'));
  const s = ci.scenarios;
  assert.ok(s.script.includes('./deploy/ci/run-scenarios.sh scenarios/*.json'));
  assert.equal(s.artifacts.when, 'always');
  assert.equal(s.artifacts.reports.junit, 'results/*.xml');
  assert.deepEqual(s.artifacts.paths, ['results/*.mcap']);
});

test('run-scenarios.sh runs heed with --junit and --record per scenario', () => {
  const script = fs.readFileSync(path.join(root, 'deploy', 'ci', 'run-scenarios.sh'), 'utf8');
  assert.match(script, /run "\$file" --inproc --lockstep --until-done/);
  assert.match(script, /--junit "\$RESULTS\/\$name\.xml" --record "\$RESULTS\/\$name\.mcap"/);
  assert.ok(fs.statSync(path.join(root, 'deploy', 'ci', 'run-scenarios.sh')).mode & 0o111);
});
