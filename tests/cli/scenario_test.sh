#!/usr/bin/env bash
# heed run SCENARIO --inproc --lockstep --until-done --json must exit 0, report
# success, complete the expected tasks in order and touch nobody.
set -u
HEED="$1"; SCENARIO="$2"; TASKS="$3"
out="$("$HEED" run "$SCENARIO" --inproc --lockstep --until-done --json 2>/tmp/heed-scenario-$$.log)"; rc=$?
fail() { echo "FAIL: $*"; echo "--- events"; cat /tmp/heed-scenario-$$.log; echo "--- json"; echo "$out"; rm -f /tmp/heed-scenario-$$.log; exit 1; }
[ $rc -eq 0 ] || fail "exit code $rc"
node -e '
const r = JSON.parse(process.argv[1]);
const want = process.argv[2].split(",");
const problems = [];
if (r.success !== true) problems.push("success is " + r.success + ": " + r.failure);
if (JSON.stringify(r.tasks_completed.slice(0, want.length)) !== JSON.stringify(want))
  problems.push("tasks " + JSON.stringify(r.tasks_completed) + ", expected " + JSON.stringify(want));
if (r.contacts !== 0) problems.push(r.contacts + " contacts");
if (!(r.ticks > 100)) problems.push("only " + r.ticks + " attention ticks");
for (const p of r.phases.filter(p => want.includes(p.task))) {
  if (!(p.activation_rate_dominant > 0 && p.activation_rate_dominant <= 1)) problems.push(p.task + " dominant rate " + p.activation_rate_dominant);
  if (!(p.velocity_attenuation >= 0 && p.velocity_attenuation <= 2)) problems.push(p.task + " attenuation " + p.velocity_attenuation);
}
if (problems.length) { console.log(problems.join("\n")); process.exit(1); }
console.log("tasks", r.tasks_completed.join(","), "in", r.duration_s.toFixed(1), "s; min separation", r.min_separation_m);
' "$out" "$TASKS" || fail "report"
rm -f /tmp/heed-scenario-$$.log
echo "1 passed, 0 failed"
