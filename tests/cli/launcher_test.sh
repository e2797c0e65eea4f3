#!/usr/bin/env bash
# The launcher with stand-in processes (small shell scripts named heed-twin etc. in
# a temporary bin dir): it starts them, prefixes their output, stops the others
# when the scenario ends, reports a crash and returns non-zero, and refuses bad
# arguments and bad parameter values before starting anything.
set -u
HEED="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
pass=0

mk() { printf '#!/usr/bin/env bash\n%s\n' "$2" > "$WORK/bin/heed-$1"; chmod +x "$WORK/bin/heed-$1"; }
mkdir -p "$WORK/bin"

# 1. --until-done: the twin ends with 0, a long-running node is stopped, exit 0.
mk perception 'echo "perception up $*"; echo $$ > '"$WORK"'/perception.pid; trap "echo bye; exit 0" TERM; while true; do sleep 0.05; done'
mk twin 'echo "twin args: $*"; sleep 0.5; exit 0'
# A scenario without an expect block: success is the twin's exit code alone (the
# stand-in twin plays nothing the observer could judge).
node -e 'const fs=require("fs");const s=JSON.parse(fs.readFileSync(process.argv[1]));delete s.expect;fs.writeFileSync(process.argv[2],JSON.stringify(s))' \
  "$HEED_ROOT/scenarios/pick-and-place.json" "$WORK/pick-and-place.json"
out="$("$HEED" run "$WORK/pick-and-place.json" --headless --until-done --seed 7 --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 0 ] || fail "until-done run exited $rc: $out"
grep -q '^\[twin\] twin args: .*--seed 7.*--scenario .*pick-and-place.json.*--until-done' <<<"$out" || fail "twin did not get its arguments: $out"
grep -q '^\[perception\] perception up' <<<"$out" || fail "perception output not prefixed: $out"
grep -q '^\[perception\] bye' <<<"$out" || fail "perception was not stopped with SIGTERM: $out"
pid=$(cat "$WORK/perception.pid"); kill -0 "$pid" 2>/dev/null && fail "perception ($pid) still running"
pass=$((pass+1))

# 2. Without restarts (supervisor.max_restarts = 0) a node that crashes is reported
#    with its signal, the rest stopped, exit 1.
mk perception 'sleep 0.3; kill -SEGV $$'
mk twin 'trap "exit 0" TERM; while true; do sleep 0.05; done'
out="$("$HEED" run --headless --set supervisor.max_restarts=0 --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 1 ] || fail "crash run exited $rc: $out"
grep -q 'perception (pid [0-9]*) killed by signal 11' <<<"$out" || fail "crash not reported: $out"
pass=$((pass+1))

# 3. A twin that fails its scenario makes the run fail.
mk perception 'trap "exit 0" TERM; while true; do sleep 0.05; done'
mk twin 'exit 3'
"$HEED" run --headless --until-done --bin-dir "$WORK/bin" >/dev/null 2>&1; rc=$?
[ $rc -eq 1 ] || fail "failed scenario exited $rc"
pass=$((pass+1))

# 4. Bad input is refused before anything starts, naming what was wrong.
mk twin 'touch '"$WORK"'/started; exit 0'
out="$("$HEED" run --set attention.period_max=0 --headless --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 2 ] || fail "bad --set exited $rc"
grep -q 'attention.period_max = 0: expected an integer in \[1, 1000\]' <<<"$out" || fail "bad --set message: $out"
out="$("$HEED" run --attention sometimes --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 2 ] && grep -q "expected adaptive or fixed" <<<"$out" || fail "bad --attention: $rc $out"
[ -e "$WORK/started" ] && fail "a process was started despite bad input"
pass=$((pass+1))

# 5. Ctrl-C (SIGINT to the launcher) stops every process.
mk perception 'echo $$ > '"$WORK"'/p2.pid; trap "exit 0" TERM; while true; do sleep 0.05; done'
mk twin 'echo $$ > '"$WORK"'/t2.pid; trap "exit 0" TERM; while true; do sleep 0.05; done'
"$HEED" run --headless --bin-dir "$WORK/bin" >/dev/null 2>&1 &
launcher=$!
for _ in $(seq 50); do [ -s "$WORK/t2.pid" ] && [ -s "$WORK/p2.pid" ] && break; sleep 0.1; done
kill -INT $launcher; wait $launcher; rc=$?
[ $rc -eq 130 ] || fail "interrupted launcher exited $rc"
for f in p2 t2; do pid=$(cat "$WORK/$f.pid"); kill -0 "$pid" 2>/dev/null && fail "$f ($pid) survived Ctrl-C"; done
pass=$((pass+1))

# 6. Supervision: a node that crashes is restarted with a doubling back-off and
#    reported; the others keep running; the run ends normally.
rm -f "$WORK"/starts "$WORK"/twin-starts
mk perception 'echo x >> '"$WORK"'/starts; n=$(wc -l < '"$WORK"'/starts); echo "perception start $n"
[ "$n" -le 2 ] && { sleep 0.2; kill -KILL $$; }
trap "exit 0" TERM; while true; do sleep 0.05; done'
# The twin ends the run once perception has started a third time (at most 20 s).
mk twin 'echo x >> '"$WORK"'/twin-starts; trap "exit 0" TERM
for i in $(seq 400); do [ "$(wc -l < '"$WORK"'/starts)" -ge 3 ] && break; sleep 0.05; done; sleep 0.2; exit 0'
out="$("$HEED" run --headless --set supervisor.backoff_s=0.2 --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 0 ] || fail "supervised run exited $rc: $out"
grep -q 'perception (pid [0-9]*) killed by signal 9 (Killed); restarting it in 0.20 s (restart 1 of 3)' <<<"$out" || fail "first restart not reported: $out"
grep -q 'perception (pid [0-9]*) killed by signal 9 (Killed); restarting it in 0.40 s (restart 2 of 3)' <<<"$out" || fail "back-off did not double: $out"
[ "$(grep -c 'heed run: restarted perception (pid [0-9]*)' <<<"$out")" -eq 2 ] || fail "not restarted twice: $out"
grep -q '^\[perception\] perception start 3' <<<"$out" || fail "third start missing: $out"
[ "$(wc -l < "$WORK/twin-starts")" -eq 1 ] || fail "the twin was restarted for a node crash"
pass=$((pass+1))

# 7. ... and gives up loudly after supervisor.max_restarts restarts: the cell is
#    stopped and the run fails; with --json the reason is the report's failure.
rm -f "$WORK"/starts
mk perception 'echo x >> '"$WORK"'/starts; sleep 0.1; exit 1'
mk twin 'echo $$ > '"$WORK"'/t7.pid; trap "exit 0" TERM; while true; do sleep 0.05; done'
out="$("$HEED" run --headless --set supervisor.max_restarts=2 --set supervisor.backoff_s=0.05 --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 1 ] || fail "give-up run exited $rc: $out"
grep -q 'perception (pid [0-9]*) exited with code 1; GIVING UP: it crashed 3 time(s), restarted 2 time(s) (supervisor.max_restarts = 2); stopping the cell' <<<"$out" || fail "give-up not loud: $out"
[ "$(wc -l < "$WORK/starts")" -eq 3 ] || fail "perception started $(wc -l < "$WORK/starts") times, expected 3"
pid=$(cat "$WORK/t7.pid"); kill -0 "$pid" 2>/dev/null && fail "twin ($pid) still running after give-up"
pass=$((pass+1))

# 8. The twin is the world: when it crashes every process starts afresh.
rm -f "$WORK"/starts "$WORK"/twin-starts
mk perception 'echo x >> '"$WORK"'/starts; trap "exit 0" TERM; while true; do sleep 0.05; done'
mk twin 'echo x >> '"$WORK"'/twin-starts; n=$(wc -l < '"$WORK"'/twin-starts)
[ "$n" -le 1 ] && { sleep 0.3; kill -SEGV $$; }
trap "exit 0" TERM
for i in $(seq 400); do [ "$(wc -l < '"$WORK"'/starts)" -ge 2 ] && break; sleep 0.05; done; sleep 0.2; exit 0'
out="$("$HEED" run --headless --set supervisor.backoff_s=0.1 --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 0 ] || fail "twin-crash run exited $rc: $out"
grep -q 'twin (pid [0-9]*) killed by signal 11 (Segmentation fault); restarting the whole cell in 0.10 s (restart 1 of 3)' <<<"$out" || fail "cell restart not reported: $out"
[ "$(wc -l < "$WORK/starts")" -eq 2 ] || fail "perception not restarted with the twin"
[ "$(wc -l < "$WORK/twin-starts")" -eq 2 ] || fail "twin not restarted"
pass=$((pass+1))

# 9. A process that refuses its arguments (exit 2) is not restarted: it would fail again.
rm -f "$WORK"/starts
mk perception 'echo x >> '"$WORK"'/starts; exit 2'
mk twin 'trap "exit 0" TERM; while true; do sleep 0.05; done'
out="$("$HEED" run --headless --set supervisor.backoff_s=0.05 --bin-dir "$WORK/bin" 2>&1)"; rc=$?
[ $rc -eq 1 ] || fail "exit-2 run exited $rc: $out"
grep -q 'perception (pid [0-9]*) exited with code 2; not restarting it' <<<"$out" || fail "exit 2 message: $out"
[ "$(wc -l < "$WORK/starts")" -eq 1 ] || fail "a process that exits 2 was restarted"
pass=$((pass+1))

# 10. Nothing starts on bad input: the scenario (loaded with the twin's loader), the
#     parameter file and every --set are checked first; each refusal names what was
#     wrong (the file, the key or JSON path, the value, the range) and exits 2, and no
#     process was started (no stand-in ran, no "started" line).
rm -f "$WORK/started"
for p in web planner controller perception twin; do mk "$p" 'touch '"$WORK"'/started; sleep 5'; done
refused() {  # MESSAGE ARGS...: heed run ARGS is refused with MESSAGE before any start
  local message="$1"; shift
  out="$("$HEED" run "$@" --bin-dir "$WORK/bin" 2>&1)"; rc=$?
  [ $rc -eq 2 ] || fail "heed run $* exited $rc (expected 2): $out"
  grep -qF -- "$message" <<<"$out" || fail "heed run $*: no '$message' in: $out"
  grep -q 'heed run: started' <<<"$out" && fail "heed run $*: a process was started: $out"
  [ -e "$WORK/started" ] && fail "heed run $*: a stand-in process ran"
  return 0
}
refused 'no scenario named "NO-SUCH-SCENARIO"' NO-SUCH-SCENARIO --headless
refused 'no scenario named "NO-SUCH-SCENARIO"' NO-SUCH-SCENARIO --inproc --lockstep
node -e 'const fs=require("fs");const s=JSON.parse(fs.readFileSync(process.argv[1]));s.duration_limit_s=-5;fs.writeFileSync(process.argv[2],JSON.stringify(s))' \
  "$HEED_ROOT/scenarios/pick-and-place.json" "$WORK/bad-field.json"
refused "$WORK/bad-field.json: duration_limit_s = -5" "$WORK/bad-field.json" --headless
refused 'attention.no_such_key' --set attention.no_such_key=1 --headless
refused 'unknown parameter' --set attention.no_such_key=1 --headless
refused 'supervisor.max_restarts = -1: expected an integer in' pick-and-place --set supervisor.max_restarts=-1
node -e 'const fs=require("fs");const c=JSON.parse(fs.readFileSync(process.argv[1]));c.supervisor.backoff_s=-2;fs.writeFileSync(process.argv[2],JSON.stringify(c))' \
  "$HEED_ROOT/config/heed.json" "$WORK/bad-config.json"
refused "$WORK/bad-config.json: supervisor.backoff_s = -2" --config "$WORK/bad-config.json" --headless
refused '--seed: Value x not in range 0 to 2147483647' --seed x
refused '--realtime excludes --lockstep' --lockstep --realtime
refused 'twin.mirror.source = ros2 follows a ROS 2 robot' --mirror --lockstep --set twin.mirror.source=ros2 --headless
refused 'The following argument was not expected: --no-such-option' --no-such-option
pass=$((pass+1))

# 11. --help describes every option, with its default.
out="$("$HEED" run --help)"; rc=$?
[ $rc -eq 0 ] || fail "heed run --help exited $rc"
for o in SCENARIO --headless --processes --inproc --realtime --lockstep --attention --seed --until-done --json \
         --mirror --record --config --set --http-port --foxglove-port --bin-dir "default: pick-and-give" \
         "default: web.http_port, 8080" "Exit status"; do
  grep -qF -- "$o" <<<"$out" || fail "heed run --help lacks $o: $out"
done
pass=$((pass+1))

echo "$pass passed, 0 failed"
