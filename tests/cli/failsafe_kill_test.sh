#!/usr/bin/env bash
# Fail-safe and supervision end to end: a real-time processes-mode
# pick-and-give (twin, perception, planner, controller over DDS, headless; SCENARIO
# may name another) in which
# failsafe_probe kills -9 each process in turn while the arm is commanded to move.
# Per fault it must hold that:
#   - the fail-safe noticed it (an Event "failsafe") within the reaction time the
#     separation monitor's protective distance assumes (safety.ssm.reaction_time_s,
#     read from `heed config show`), and the stop began at once: perception, planner:
#     the controller's commanded velocity reached 0 within the stopping time the
#     separation monitor's S_p assumed when the fault struck (AttentionState
#     stop_time_s: T_r + one tick + the executor's stop from its speed then, within its
#     jerk limit; at least the speed scale's longest stop from 1 at
#     motion.alpha_rate_max and motion.alpha_accel_max), plus one tick and two physics
#     steps, and stayed 0 until the controller said the stream was back; controller: the twin held the arm
#     (measured |q̇| < 0.01 rad/s) within BOUND_S; twin: the controller reported it
#     silent and stopped commanding;
#   - the launcher restarted the process (the twin: the whole cell);
# and for the run: no contact with the human, and the scenario completed or ended
# with a clear reason. The twin goes first (a new world restarts the scenario), so
# the other faults hit the run that then completes.
# Its own DDS domain, so parallel tests do not meet it. FAULTS and BOUND_S may be
# overridden from the environment.
set -u
HEED="$1"; PROBE="$2"
FAULTS="${FAULTS:-twin,perception,planner,controller}"
SCENARIO="${SCENARIO:-pick-and-give}"
BOUND_S="${BOUND_S:-2.5}"
WORK="$(mktemp -d)"
DOMAIN=$((120 + $$ % 100))
launcher=""
cleanup() {
  if [ -n "$launcher" ] && kill -0 "$launcher" 2>/dev/null; then
    kill -INT "$launcher"; wait "$launcher" 2>/dev/null
  fi
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  echo "--- faults"; cat "$WORK/faults.jsonl" 2>/dev/null
  echo "--- probe (last 40 lines)"; tail -40 "$WORK/probe.log" 2>/dev/null
  echo "--- launcher (last 80 lines)"; tail -80 "$WORK/run.log" 2>/dev/null
  echo "--- json"; cat "$WORK/run.json" 2>/dev/null
  exit 1
}

"$HEED" config show >"$WORK/config.json" || fail "heed config show"

SECONDS=0
"$HEED" run "$SCENARIO" --processes --headless --realtime --until-done --json \
  --set transport.domain_id=$DOMAIN --set supervisor.backoff_s=0.5 >"$WORK/run.json" 2>"$WORK/run.log" &
launcher=$!
# Bounded: the probe at most 150 s, the rest of the run at most 60 s (TIMEOUT 240).
timeout -s INT 150 "$PROBE" --launcher "$launcher" --domain "$DOMAIN" --faults "$FAULTS" --move-timeout 45 \
  >"$WORK/faults.jsonl" 2>"$WORK/probe.log"
probe_rc=$?
[ $probe_rc -eq 0 ] || fail "the probe could not inject or measure every fault (exit $probe_rc)"
# The scenario then completes or ends (its limit); at most 60 s more.
for _ in $(seq 600); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$launcher" 2>/dev/null; then kill -INT "$launcher"; fi
wait "$launcher"; rc=$?
launcher=""
wall=$SECONDS

node -e '
const fs = require("fs");
const bound = Number(process.argv[3]);
const config = JSON.parse(fs.readFileSync(process.argv[1] + "/config.json", "utf8"));
const reaction = config.safety.ssm.reaction_time_s;
const rate = config.motion.alpha_rate_max, accel = config.motion.alpha_accel_max;
// The speed scale from 1 to 0 under its rate and acceleration bounds (eval/iso_ts_15066.hpp).
const stop = 1 >= rate * rate / accel ? 1 / rate + rate / accel : 2 * Math.sqrt(1 / accel);
const tick = config.clock.attention_tick_s, step = config.clock.physics_step_s;
const stopped_by = reaction + stop + tick;
// The stopping time the monitor assumed when the fault struck (the jerk-limited stop
// of the executor from that speed), with the slack of the judge (eval/src/run_observer.cpp).
const stop_bound = (f) => Math.max(stopped_by, f.stop_time_assumed_s + tick + 2 * step);
const noticed = (v) => v >= 0 && v <= reaction;
const faults = fs.readFileSync(process.argv[1] + "/faults.jsonl", "utf8").trim().split("\n").filter(Boolean).map(JSON.parse);
let run;
try { run = JSON.parse(fs.readFileSync(process.argv[1] + "/run.json", "utf8").trim().split("\n").pop()); }
catch (e) { console.log("no JSON report from heed run"); process.exit(1); }
const problems = [];
const want = process.argv[2].split(",");
if (faults.length !== want.length) problems.push(faults.length + " faults measured, expected " + want.length);
const within = (v) => v >= 0 && v <= bound;
for (const f of faults) {
  if (!(f.restarted_s >= 0)) problems.push(f.fault + ": not restarted");
  if (!(f.detected_s >= 0)) problems.push(f.fault + ": no failsafe event");
  else if (!noticed(f.detected_s))
    problems.push(f.fault + ": noticed after " + f.detected_s + " s, the monitor assumes a reaction time of " + reaction + " s");
  if (f.fault === "perception" || f.fault === "planner") {
    if (!(f.command_zero_s >= 0 && f.command_zero_s <= stop_bound(f)))
      problems.push(f.fault + ": commanded velocity 0 after " + f.command_zero_s + " s (bound " + stop_bound(f).toFixed(3) + " s)");
    if (f.moved_while_stopped !== 0) problems.push(f.fault + ": " + f.moved_while_stopped + " moving commands while stopped");
    if (f.detected_by !== "controller") problems.push(f.fault + ": detected by " + f.detected_by);
  } else if (f.fault === "controller") {
    if (!within(f.arm_rest_s)) problems.push("controller: arm at rest after " + f.arm_rest_s + " s (bound " + bound + ")");
    if (f.detected_by !== "twin") problems.push("controller: detected by " + f.detected_by);
  } else if (f.fault === "twin") {
    if (!within(f.detected_s)) problems.push("twin: detected after " + f.detected_s + " s");
    if (!(f.commands_end_s <= bound)) problems.push("twin: commands went on for " + f.commands_end_s + " s");
  }
}
if (run.contacts !== 0) problems.push(run.contacts + " contacts");
if (run.success !== true && !(typeof run.failure === "string" && run.failure.length > 0))
  problems.push("the run neither succeeded nor said why");
for (const f of want) if (!(run.restarts && run.restarts[f] >= 1)) problems.push("launcher did not report restarting " + f);
for (const f of faults)
  console.log(`${f.fault.padEnd(11)} detected ${f.detected_s.toFixed(3)} s (${f.detected_by}), cmd 0 ${f.command_zero_s.toFixed(3)} s, ` +
              `(bound ${stop_bound(f).toFixed(3)} s), arm at rest ${f.arm_rest_s.toFixed(3)} s, restarted ${f.restarted_s.toFixed(3)} s`);
console.log("bounds: noticed within " + reaction + " s, commanded velocity 0 within the stopping time of S_p when the fault struck (at least " +
            stopped_by.toFixed(3) + " s)");
console.log("run: success " + run.success + (run.failure ? " (" + run.failure + ")" : "") + ", contacts " + run.contacts +
            ", restarts " + JSON.stringify(run.restarts));
if (problems.length) { console.log(problems.join("\n")); process.exit(1); }
' "$WORK" "$FAULTS" "$BOUND_S" || fail "figures"
grep -E 'heed run: .*(restarting|restarted|GIVING UP)' "$WORK/run.log"
echo "wall ${wall} s, heed run exit $rc"
echo "1 passed, 0 failed"
