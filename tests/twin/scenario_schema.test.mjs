// The scenario JSON Schema that `heed scenario schema` generates from the loader's
// rules, checked with an independent validator (ajv, draft 2020-12): every scenario in
// scenarios/ is valid under it, and each bad file of fixtures/bad-scenarios/ is refused
// by `heed scenario check` with its JSON path (and by ajv where JSON Schema can say
// the rule: fixtures/bad-scenarios/expected.json, "schema").
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = process.env.HEED_ROOT;
const heed = process.env.HEED_BIN;
const webDir = process.env.HEED_WEB_DIR ?? path.join(root, 'web');
assert.ok(root && heed, 'HEED_ROOT and HEED_BIN must be set');
const require = createRequire(path.join(webDir, 'package.json'));
const Ajv2020 = require('ajv/dist/2020').default;

const here = path.dirname(fileURLToPath(import.meta.url));
const badDir = path.join(here, 'fixtures', 'bad-scenarios');
const expected = JSON.parse(fs.readFileSync(path.join(badDir, 'expected.json'), 'utf8'));
const scenarioDir = path.join(root, 'scenarios');
const scenarios = fs.readdirSync(scenarioDir).filter((f) => f.endsWith('.json')).sort();

function run(...args) {
  return spawnSync(heed, args, { encoding: 'utf8' });
}

const schemaRun = run('scenario', 'schema');
assert.equal(schemaRun.status, 0, schemaRun.stderr);
const schema = JSON.parse(schemaRun.stdout);
const ajv = new Ajv2020({ strict: true, allErrors: true });
const validate = ajv.compile(schema);

test('the schema is draft 2020-12 and refuses unknown keys', () => {
  assert.equal(schema.$schema, 'https://json-schema.org/draft/2020-12/schema');
  assert.equal(schema.additionalProperties, false);
  assert.deepEqual(schema.required, ['name', 'duration_limit_s', 'scene', 'robot']);
});

test('every scenario in scenarios/ is valid under the schema', () => {
  assert.ok(scenarios.length >= 3, `scenarios found: ${scenarios}`);
  for (const f of scenarios) {
    const doc = JSON.parse(fs.readFileSync(path.join(scenarioDir, f), 'utf8'));
    assert.ok(validate(doc), `${f}: ${ajv.errorsText(validate.errors)}`);
  }
});

test('heed scenario check accepts every scenario in scenarios/', () => {
  const r = run('scenario', 'check', ...scenarios.map((f) => path.join(scenarioDir, f)));
  assert.equal(r.status, 0, r.stderr);
  assert.equal(r.stdout.trim().split('\n').length, scenarios.length);
});

test('every bad fixture is listed in expected.json', () => {
  const files = fs.readdirSync(badDir).filter((f) => f.endsWith('.json') && f !== 'expected.json').sort();
  assert.deepEqual(files, Object.keys(expected).sort());
});

for (const [file, want] of Object.entries(expected)) {
  const full = path.join(badDir, file);
  test(`${file}: refused by heed scenario check with its JSON path`, () => {
    const r = run('scenario', 'check', full);
    assert.equal(r.status, 1, `exit ${r.status}: ${r.stdout}${r.stderr}`);
    for (const p of want.paths) assert.ok(r.stderr.includes(`${full}: ${p}`), `no "${p}" in:\n${r.stderr}`);
    // One line per problem, plus the summary.
    assert.equal(r.stderr.trim().split('\n').length, want.paths.length + 1, r.stderr);
  });
  test(`${file}: ${want.schema ? 'refused' : 'accepted (a rule across keys)'} by ajv`, () => {
    const doc = JSON.parse(fs.readFileSync(full, 'utf8'));
    assert.equal(validate(doc), !want.schema, ajv.errorsText(validate.errors));
  });
}

test('heed scenario check: a mix of good and bad files fails; no file is a usage error', () => {
  const mixed = run('scenario', 'check', path.join(scenarioDir, scenarios[0]), path.join(badDir, 'bad-enum.json'));
  assert.equal(mixed.status, 1);
  assert.match(mixed.stderr, /1 of 2 files invalid/);
  assert.equal(run('scenario', 'check').status, 2);
  assert.equal(run('scenario', 'frobnicate').status, 2);
  const missing = run('scenario', 'check', path.join(badDir, 'no-such-file.json'));
  assert.equal(missing.status, 1);
  assert.match(missing.stderr, /no-such-file\.json: cannot be read/);
});
