#!/usr/bin/env bash
# heed run --headless --lockstep --until-done --record F.mcap writes a file that
# @mcap/core's indexed reader reads completely, in process (--inproc) and as separate
# processes over DDS (--processes, recorded by heed run itself, there being no
# heed-web): every topic of the run, each sample of the 1 kHz topics (one JointState
# and one JointCommand per simulated millisecond), the run's events; and a recording
# that cannot be made is an error before the run starts.
#   record_test.sh HEED MCAP_READ_MJS        (HEED_WEB_DIR: web/, for node_modules)
# The processes run on a DDS domain of their own (from the PID).
set -u
HEED="$1"; READ="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
DOMAIN=$((1 + ($$ * 13 + 101) % 230))
pass=0
for mode in --inproc --processes; do
  # Bounded: a lock-step run that stalls fails here instead of at the ctest timeout.
  out="$(timeout -s INT 400 "$HEED" run pick-and-give $mode --headless --lockstep --until-done --json \
           --set transport.domain_id=$DOMAIN --record "$work/run$mode.mcap" 2>"$work/log$mode")"
  rc=$?
  [ $rc -eq 0 ] || { cat "$work/log$mode"; fail "heed run $mode exited $rc"; }
  [ -s "$work/run$mode.mcap" ] || fail "$mode: no file written"
  grep -q "recorded [0-9]* messages to $work/run$mode.mcap" "$work/log$mode" || fail "$mode: no 'recorded' line"
  read_out="$(node "$READ" "$work/run$mode.mcap")" || fail "$mode: the reader failed: $read_out"
  node -e '
const run = JSON.parse(process.argv[1]), file = JSON.parse(process.argv[2]), mode = process.argv[3];
const p = [];
if (file.error) p.push("reader: " + file.error);
const t = file.per_topic;
for (const topic of ["heed/JointState", "heed/JointCommand", "heed/WorldTruth", "heed/SpatialFacts",
                     "heed/AttentionState", "heed/Event", "heed/PlanRequest", "heed/PlanResult"])
  if (!(t[topic] > 0)) p.push("no " + topic);
// Every 1 ms sample: one JointState per physics step of the run (within 1% for the first and last steps).
const steps = run.duration_s * 1000;
if (Math.abs(t["heed/JointState"] - steps) > 0.01 * steps) p.push("JointState " + t["heed/JointState"] + " for " + steps + " steps");
// One AttentionState per attention tick of the report. Over DDS the cell runs on for
// the few steps until the twin is told to stop, and the file keeps them (at most 1%).
const ticks = t["heed/AttentionState"], extra = mode === "--processes" ? Math.ceil(0.01 * run.ticks) : 2;
if (ticks < run.ticks - 2 || ticks > run.ticks + extra) p.push("AttentionState " + ticks + " for " + run.ticks + " ticks");
if (p.length) { console.log(mode + ": " + p.join("\n")); process.exit(1); }
console.log(mode, "recorded", file.messages, "messages on", file.channels, "channels for", run.duration_s.toFixed(1), "s");
' "$out" "$read_out" "$mode" || fail "the recording"
  # A file that cannot be written: exit 2 with the path in the message, nothing run.
  "$HEED" run pick-and-give $mode --headless --lockstep --until-done --set transport.domain_id=$DOMAIN \
    --record "$work/no/such/dir/x.mcap" >"$work/out2" 2>"$work/log2"
  rc=$?
  [ $rc -eq 2 ] || fail "$mode: an unwritable --record exited $rc, expected 2"
  grep -q "no/such/dir/x.mcap" "$work/log2" || fail "$mode: the message does not name the file: $(cat "$work/log2")"
  grep -q "task_start\|heed run: started" "$work/log2" && fail "$mode: the run started although the recording could not be made"
  pass=$((pass+1))
done
echo "$pass passed, 0 failed"
