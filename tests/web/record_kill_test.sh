#!/usr/bin/env bash
# The recorder as a process: heed-web --record on a DDS domain of its own,
# while heed-twin runs pick-and-place in real time (Clock and JointState at 1 kHz,
# WorldTruth, statuses: the recorder's normal load) and record_probe publishes
# numbered Events (reliable) at 200 Hz once it sees the recorder's reader.
#   1. No loss: the probe publishes 1000 Events, heed-web is stopped with SIGTERM;
#      the file, read with @mcap/core's stream reader (CRCs checked), holds all 1000,
#      each once, and ends with its footer.
#   2. kill -9: heed-web records while the probe publishes without end; after the
#      file has some chunks (and at least 300 probe Events were published), heed-web
#      is killed with SIGKILL. The file reads without error up to its last complete
#      chunk (no footer), with channels and messages, and the probe Events in it are
#      exactly 0..k-1 for some k > 0: nothing lost before the cut.
# No wall-clock bound is asserted; every wait is bounded (generous, for a loaded
# 2-core CI). Processes started here are ended by PID on every exit (trap).
#
#   record_kill_test.sh BIN_DIR PROBE      (BIN_DIR holds heed-web and heed-twin)
# Skips (exit 77) without node or web/node_modules/@mcap/core.
set -u
BIN="${1:?usage: record_kill_test.sh BIN_DIR PROBE}"
PROBE="${2:?usage: record_kill_test.sh BIN_DIR PROBE}"
ROOT="${HEED_ROOT:-$(cd "$(dirname "$0")/../.." && pwd)}"
HERE="$(cd "$(dirname "$0")" && pwd)"
export HEED_WEB_DIR="${HEED_WEB_DIR:-$ROOT/web}"
DOMAIN=$((30 + ($$ * 7 + 11) % 200))
source "$ROOT/tests/lib/harness.sh"
harness_init record-kill
HARNESS_LOG_LINES=15

command -v node >/dev/null || { echo "SKIP: node is missing"; exit 77; }
[ -d "$HEED_WEB_DIR/node_modules/@mcap/core" ] || { echo "SKIP: $HEED_WEB_DIR/node_modules/@mcap/core is missing (npm ci in web/)"; exit 77; }

# The parameter file every process loads: the shipped one on this test's domain, web
# on free ports.
sed -e "s/\"domain_id\": *[0-9]*/\"domain_id\": $DOMAIN/" "$ROOT/config/heed.json" > "$WORK/heed.json"
grep -q "\"domain_id\": $DOMAIN" "$WORK/heed.json" || fail "cannot set the domain in the parameter file"
echo "domain $DOMAIN"

# field JSON KEY: a number or boolean of the summary line.
field() { sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p" <<< "$1"; }

"$BIN/heed-twin" --config "$WORK/heed.json" --scenario pick-and-place --realtime > "$WORK/twin.log" 2>&1 &
PIDS+=($!)
TWIN=$!

start_web() {  # start_web FILE: heed-web recording FILE, in the background; sets WEB
  "$BIN/heed-web" --config "$WORK/heed.json" --http-port 0 --foxglove-port 0 --record "$1" > "$WORK/web-$2.log" 2>&1 &
  WEB=$!
  PIDS+=($WEB)
}

# --- 1. no message lost under normal load ------------------------------------------
start_web "$WORK/clean.mcap" clean
"$PROBE" --domain "$DOMAIN" --count 1000 --rate 200 --match-timeout 60 > "$WORK/probe-clean.log" 2>&1 ||
  fail "the probe did not publish (no recorder matched?)"
published=$(sed -n 's/^published //p' "$WORK/probe-clean.log" | tail -1)
[ "$published" = 1000 ] || fail "the probe published '$published', expected 1000"
sleep 1  # the last reliable samples reach the recorder
kill -TERM "$WEB"
for _ in $(seq 300); do kill -0 "$WEB" 2>/dev/null || break; sleep 0.1; done
kill -0 "$WEB" 2>/dev/null && fail "heed-web did not stop within 30 s of SIGTERM"
kill -0 "$TWIN" 2>/dev/null || fail "heed-twin exited"
summary=$(node "$HERE/record_read.mjs" "$WORK/clean.mcap") || fail "record_read.mjs failed on clean.mcap"
echo "clean: $summary"
[ "$(field "$summary" error)" = '""' ] || fail "clean.mcap: read error"
[ "$(field "$summary" footer)" = true ] || fail "clean.mcap: no footer after SIGTERM"
[ "$(field "$summary" probe_count)" = 1000 ] || fail "clean.mcap: $(field "$summary" probe_count) of 1000 probe Events recorded"
[ "$(field "$summary" probe_first_gap)" = -1 ] || fail "clean.mcap: probe Events missing"
clean_messages=$(field "$summary" messages)
[ "$clean_messages" -gt 1000 ] || fail "clean.mcap: only $clean_messages messages (the twin's topics are missing)"

# --- 2. kill -9 while recording -----------------------------------------------------
start_web "$WORK/killed.mcap" killed
"$PROBE" --domain "$DOMAIN" --count 100000000 --rate 200 --match-timeout 60 > "$WORK/probe-kill.log" 2>&1 &
PROBE_PID=$!
PIDS+=($PROBE_PID)
published=0
for _ in $(seq 1200); do  # at most 120 s
  published=$(sed -n 's/^published //p' "$WORK/probe-kill.log" | tail -1)
  size=$(stat -c %s "$WORK/killed.mcap" 2>/dev/null || echo 0)
  [ "${published:-0}" -ge 300 ] && [ "$size" -gt 200000 ] && break
  kill -0 "$PROBE_PID" 2>/dev/null || fail "the probe exited"
  sleep 0.1
done
[ "${published:-0}" -ge 300 ] || fail "the probe published only ${published:-0} Events in 120 s"
kill -KILL "$WEB"
wait "$WEB" 2>/dev/null
size=$(stat -c %s "$WORK/killed.mcap")
summary=$(node "$HERE/record_read.mjs" "$WORK/killed.mcap") || fail "record_read.mjs failed on killed.mcap"
echo "killed after ${published}+ probe Events, $size bytes: $summary"
[ "$(field "$summary" error)" = '""' ] || fail "killed.mcap: the stream reader failed before the end of its complete chunks"
[ "$(field "$summary" footer)" = false ] || fail "killed.mcap has a footer (was it really killed?)"
[ "$(field "$summary" channels)" -gt 3 ] || fail "killed.mcap: channels missing"
[ "$(field "$summary" messages)" -gt 1000 ] || fail "killed.mcap: only $(field "$summary" messages) messages survive"
count=$(field "$summary" probe_count)
[ "$count" -gt 0 ] || fail "killed.mcap: no probe Event survives"
[ "$(field "$summary" probe_first_gap)" = -1 ] || fail "killed.mcap: a probe Event is missing before the cut"
[ "$(field "$summary" probe_max)" = $((count - 1)) ] || fail "killed.mcap: probe Events not a prefix"
kill -0 "$TWIN" 2>/dev/null || fail "heed-twin exited"
echo "recorder: 1000/1000 Events recorded under load (and $clean_messages messages in all); after kill -9, $count Events and $(field "$summary" messages) messages read back to the last complete chunk of $size bytes"
echo "1 passed, 0 failed"
