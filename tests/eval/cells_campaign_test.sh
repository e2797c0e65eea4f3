#!/usr/bin/env bash
# heed eval cells, short form (CI): a fixed list of generated cells, run in process and
# in lock step. Other parts of heed are still learning to handle such cells, so this
# asserts what must always hold, whatever the success rate:
#  - the exit code is 0: no contact of the moving arm, no command moving the arm while
#    a protective stop is demanded, the joint limits kept (a failed task alone is not 1);
#  - every generated cell passes `heed scenario check`;
#  - summary.json is complete and consistent (runs, succeeded, success_rate, the
#    failures with seed, scenario file and replay command, the per-intent table, the mix);
# and prints the success rate and the failures by class.
# usage: cells_campaign_test.sh HEED_BIN [COUNT] [SEED]
set -uo pipefail
heed=$1
count=${2:-20}
seed=${3:-1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$heed" eval cells --count "$count" --seed "$seed" --jobs 2 --quiet --mcap none --out "$tmp/cells" \
  --junit "$tmp/cells.xml"
rc=$?
[ -s "$tmp/cells/summary.json" ] || fail "no summary.json (exit $rc)"
node - "$tmp/cells/summary.json" "$count" <<'JS' || fail "summary.json incomplete or inconsistent"
const fs = require('fs');
const s = JSON.parse(fs.readFileSync(process.argv[2], 'utf8'));
const n = +process.argv[3];
const bad = [];
const need = (cond, what) => { if (!cond) bad.push(what); };
for (const k of ['runs', 'succeeded', 'success_rate', 'contacts_with_arm_moving', 'stop_violations', 'failures',
                 'intents', 'mix', 'failures_by_class', 'cells'])
  need(k in s, 'key ' + k);
need(s.runs === n, `runs ${s.runs} != ${n}`);
need(s.succeeded >= 0 && s.succeeded <= s.runs, 'succeeded out of range');
need(Math.abs(s.success_rate - s.succeeded / s.runs) < 1e-9, 'success_rate != succeeded / runs');
need(s.failures.length === s.runs - s.succeeded, 'failures != runs - succeeded');
need(s.cells.length === s.runs, 'one cells entry per run');
need(s.cells.filter(c => c.success).length === s.succeeded, 'cells marked succeeded != succeeded');
for (const f of s.failures) {
  need(Number.isInteger(f.seed), `${f.cell}: seed`);
  need(typeof f.scenario === 'string' && fs.existsSync(f.scenario), `${f.cell}: scenario file`);
  need(typeof f.replay === 'string' && f.replay.startsWith('heed run ' + f.scenario) && f.replay.includes('--seed ' + f.seed),
       `${f.cell}: replay command`);
  need(Array.isArray(f.classes) && f.classes.length > 0, `${f.cell}: failure classes`);
}
const intents = ['take', 'offer', 'watch', 'walk_past', 'beside_basket', 'hesitate', 'leave'];
for (const i of intents) need(s.intents[i] && 'cells' in s.intents[i] && 'handovers_expected' in s.intents[i], 'intent ' + i);
for (const k of ['three_or_more_objects', 'two_or_more_people', 'objects_closer_than_8cm', 'handover_at_robot_side',
                 'no_task_expected'])
  need(typeof s.mix[k] === 'number' && s.mix[k] >= 0 && s.mix[k] <= 1, 'mix ' + k);
const byClass = Object.values(s.failures_by_class).reduce((a, b) => a + b, 0);
need(byClass >= s.failures.length, 'every failure has a class');
need(s.contacts_with_arm_moving === 0, `contacts with the arm moving: ${s.contacts_with_arm_moving}`);
need(s.stop_violations === 0, `commands moving the arm during a protective stop: ${s.stop_violations}`);
console.log(`success rate ${(100 * s.success_rate).toFixed(1)} % (${s.succeeded}/${s.runs}); ` +
            `contacts with the arm moving ${s.contacts_with_arm_moving}; stop violations ${s.stop_violations}`);
for (const [c, k] of Object.entries(s.failures_by_class).sort((a, b) => b[1] - a[1])) console.log(`  ${k}x ${c}`);
if (bad.length) { console.log('FAIL: ' + bad.join('; ')); process.exit(1); }
JS
"$heed" scenario check "$tmp"/cells/scenarios/*.json || fail "a generated cell does not pass heed scenario check"
[ "$(ls "$tmp"/cells/scenarios/*.json | wc -l)" -eq "$count" ] || fail "not $count scenario files"
grep -q "<testsuite" "$tmp/cells.xml" || fail "no JUnit report"
[ $rc -eq 0 ] || fail "heed eval cells exited $rc: a safety invariant failed"
echo "ok: $count generated cells, safety invariants kept"
