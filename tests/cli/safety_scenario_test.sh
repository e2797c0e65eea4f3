#!/usr/bin/env bash
# One scenario end to end in process (lock-step), judged on its expect block and on
# the observer's safety invariants, plus a scenario-specific check:
#   safety_scenario_test.sh HEED SCENARIO TASKS CHECK [heed run options...]
# TASKS: the completed tasks expected first, comma-separated ("-" for none).
# CHECK: a JavaScript expression over the run's JSON `r` that must be true ("true"
# for none), e.g. 'r.safety.stop_demands >= 1'.
set -u
HEED="$1"; SCENARIO="$2"; TASKS="$3"; CHECK="$4"; shift 4
log="$(mktemp /tmp/heed-safety-scenario.XXXXXX)"
out="$("$HEED" run "$SCENARIO" --inproc --lockstep --until-done --json "$@" 2>"$log")"; rc=$?
fail() { echo "FAIL: $*"; echo "--- events"; cat "$log"; echo "--- json"; echo "$out"; rm -f "$log"; exit 1; }
[ $rc -eq 0 ] || fail "exit code $rc"
node -e '
const r = JSON.parse(process.argv[1]);
const want = process.argv[2] === "-" ? [] : process.argv[2].split(",");
const problems = [];
if (r.success !== true) problems.push("success is " + r.success + ": " + r.failure);
if (JSON.stringify(r.tasks_completed.slice(0, want.length)) !== JSON.stringify(want))
  problems.push("tasks " + JSON.stringify(r.tasks_completed) + ", expected " + JSON.stringify(want));
if (r.contacts !== 0) problems.push(r.contacts + " contacts");
if (!r.safety || r.safety.ok !== true) problems.push("safety invariants: " + JSON.stringify(r.safety));
let ok = false;
try { ok = Boolean(eval(process.argv[3])); } catch (e) { problems.push("check threw: " + e); }
if (!ok) problems.push("check failed: " + process.argv[3]);
if (problems.length) { console.log(problems.join("\n")); process.exit(1); }
const s = r.safety;
console.log("tasks", r.tasks_completed.join(","), "in", r.duration_s.toFixed(1), "s; switches", r.task_switches,
            "; min separation", r.min_separation_m, "; stop demands", s.stop_demands,
            "; reactions", JSON.stringify(s.reaction.reactions_s));
' "$out" "$TASKS" "$CHECK" || fail "report"
rm -f "$log"
echo "1 passed, 0 failed"
