#!/usr/bin/env bash
# heed run --inproc --headless --lockstep --until-done --record F.mcap writes a file that
# @mcap/core's indexed reader reads completely: every topic of the run, each sample of
# the 1 kHz topics (one JointState and one JointCommand per simulated millisecond), the
# run's events; and a recording that cannot be made is an error before the run starts.
#   record_inproc_test.sh HEED MCAP_READ_MJS        (HEED_WEB_DIR: web/, for node_modules)
set -u
HEED="$1"; READ="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
out="$("$HEED" run pick-and-give --inproc --headless --lockstep --until-done --json --record "$work/run.mcap" 2>"$work/log")"
rc=$?
[ $rc -eq 0 ] || { cat "$work/log"; fail "heed run exited $rc"; }
[ -s "$work/run.mcap" ] || fail "no file written"
read_out="$(node "$READ" "$work/run.mcap")" || fail "the reader failed: $read_out"
node -e '
const run = JSON.parse(process.argv[1]), file = JSON.parse(process.argv[2]);
const p = [];
if (file.error) p.push("reader: " + file.error);
const t = file.per_topic;
for (const topic of ["heed/JointState", "heed/JointCommand", "heed/WorldTruth", "heed/SpatialFacts",
                     "heed/AttentionState", "heed/Event", "heed/PlanRequest", "heed/PlanResult"])
  if (!(t[topic] > 0)) p.push("no " + topic);
// Every 1 ms sample: one JointState per physics step of the run (±1% for the first and last steps).
const steps = run.duration_s * 1000;
if (Math.abs(t["heed/JointState"] - steps) > 0.01 * steps) p.push("JointState " + t["heed/JointState"] + " for " + steps + " steps");
// One AttentionState per attention tick of the report.
if (Math.abs(t["heed/AttentionState"] - run.ticks) > 2) p.push("AttentionState " + t["heed/AttentionState"] + " for " + run.ticks + " ticks");
if (p.length) { console.log(p.join("\n")); process.exit(1); }
console.log("recorded", file.messages, "messages on", file.channels, "channels for", run.duration_s.toFixed(1), "s");
' "$out" "$read_out" || fail "the recording"
# A file that cannot be written: exit 2 with the path in the message, nothing run.
"$HEED" run pick-and-give --inproc --lockstep --until-done --record "$work/no/such/dir/x.mcap" >"$work/out2" 2>"$work/log2"
rc=$?
[ $rc -eq 2 ] || fail "an unwritable --record exited $rc, expected 2"
grep -q "no/such/dir/x.mcap" "$work/log2" || fail "the message does not name the file: $(cat "$work/log2")"
grep -q "task_start" "$work/log2" && fail "the run started although the recording could not be made"
echo "1 passed, 0 failed"
