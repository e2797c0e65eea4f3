#!/usr/bin/env bash
# A scenario run as separate processes over DDS in lock step gives the same
# log as the same scenario and seed run in process.
#
#   dds_vs_inproc_test.sh HEED SCENARIO [SEED]
#
# "The log" is the run's JSON report (heed run --json, RunObserver): the completed
# task sequence, every phase (task, human, object, start, duration, ticks, outcome,
# activations, attenuation), the event log (every Event: the executive's task
# switches and task_done, the twin's grasps and releases, ...), the safety figures
# and the final object poses (the last WorldTruth). Both runs use the same
# RunObserver, which handles each step's samples in one canonical order, and in lock
# step over DDS it is one of the barrier's nodes, so it sees the same samples at the
# same step. Everything must match exactly (ticks, stamps, counts; only the plan
# events' wall-clock planning time is left out); floating-point
# figures and the final poses within TOL (default 1e-9: the same binaries' Bullet and
# planner run on the same inputs, so the runs are expected to agree to the bit; the
# tolerance only absorbs the JSON's decimal round trip).
# Its own DDS domain (from the PID), so that parallel tests do not meet it.
set -u
HEED="$1"
SCENARIO="$2"
SEED="${3:-7}"
TOL="${TOL:-1e-9}"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
DOMAIN=$((1 + ($$ * 13 + 101) % 230))
echo "scenario $SCENARIO, seed $SEED, DDS domain $DOMAIN"

start=$(date +%s.%N)
"$HEED" run "$SCENARIO" --inproc --lockstep --until-done --json --seed "$SEED" >"$WORK/inproc.json" 2>"$WORK/inproc.log"
rc_in=$?
mid=$(date +%s.%N)
# Bounded: a lock-step run that stalls fails here instead of at the ctest timeout.
timeout -s INT 400 "$HEED" run "$SCENARIO" --processes --headless --lockstep --until-done --json --seed "$SEED" \
  --set transport.domain_id=$DOMAIN >"$WORK/dds.json" 2>"$WORK/dds.log"
rc_dds=$?
end=$(date +%s.%N)
echo "in process: exit $rc_in, $(echo "$mid - $start" | bc) s wall; over DDS: exit $rc_dds, $(echo "$end - $mid" | bc) s wall"

node - "$WORK/inproc.json" "$WORK/dds.json" "$TOL" <<'EOF'
const fs = require("fs");
const [inFile, ddsFile, tolText] = process.argv.slice(2);
const tol = Number(tolText);
const read = (f) => { try { return JSON.parse(fs.readFileSync(f, "utf8")); } catch (e) { return null; } };
const a = read(inFile), b = read(ddsFile);
if (!a) { console.log("FAIL: no JSON report from the in-process run"); process.exit(1); }
if (!b) { console.log("FAIL: no JSON report from the DDS run"); process.exit(1); }
// What only the processes run reports (the supervisor's restarts) is not compared,
// nor the wall-clock planning time in the controller's plan events ("planned in
// 0.006 s": the planner's CPU time, not simulated time).
delete b.restarts;
const wallClock = (r) => { for (const e of r.events || []) e.detail = e.detail.replace(/planned in [0-9.]+ s/, "planned in (wall) s"); };
wallClock(a);
wallClock(b);
const diffs = [];
const cmp = (x, y, path) => {
  if (diffs.length > 20) return;
  if (typeof x === "number" && typeof y === "number") {
    if (Number.isInteger(x) && Number.isInteger(y) ? x !== y : Math.abs(x - y) > tol * Math.max(1, Math.abs(x)))
      diffs.push(`${path}: in process ${x}, over DDS ${y}`);
    return;
  }
  if (Array.isArray(x) && Array.isArray(y)) {
    if (x.length !== y.length) diffs.push(`${path}: length in process ${x.length}, over DDS ${y.length}`);
    for (let i = 0; i < Math.min(x.length, y.length); ++i) cmp(x[i], y[i], `${path}[${i}]`);
    return;
  }
  if (x && y && typeof x === "object" && typeof y === "object") {
    for (const k of new Set([...Object.keys(x), ...Object.keys(y)])) {
      if (!(k in x) || !(k in y)) diffs.push(`${path}.${k}: only ${k in x ? "in process" : "over DDS"}`);
      else cmp(x[k], y[k], `${path}.${k}`);
    }
    return;
  }
  if (x !== y) diffs.push(`${path}: in process ${JSON.stringify(x)}, over DDS ${JSON.stringify(y)}`);
};
cmp(a, b, "report");
const summary = (r) => `success ${r.success}, ${r.ticks} ticks, ${r.duration_s} s, tasks [${r.tasks_completed}], ` +
  `${r.phases.length} phases, ${r.task_switches} switches, ${r.events.length} events, ` +
  `${(r.final_objects || []).length} objects`;
console.log("in process: " + summary(a));
console.log("over DDS:   " + summary(b));
if (!a.success) { console.log("FAIL: the in-process run failed: " + a.failure); process.exit(1); }
if (!a.final_objects || a.final_objects.length === 0) { console.log("FAIL: no final object poses"); process.exit(1); }
if (diffs.length) { console.log("FAIL: the logs differ:\n  " + diffs.join("\n  ")); process.exit(1); }
console.log("PASS: the DDS lock-step log matches the in-process one");
EOF
ok=$?
if [ $ok -ne 0 ]; then
  echo "--- DDS run (last lines)"; tail -n 30 "$WORK/dds.log"
  echo "--- in-process run (last lines)"; tail -n 10 "$WORK/inproc.log"
  exit 1
fi
[ $rc_in -eq 0 ] && [ $rc_dds -eq 0 ] || { echo "FAIL: exit codes $rc_in (in process), $rc_dds (DDS)"; exit 1; }
exit 0
