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

# 2. A node that crashes is reported with its signal, the rest stopped, exit 1.
mk perception 'sleep 0.3; kill -SEGV $$'
mk twin 'trap "exit 0" TERM; while true; do sleep 0.05; done'
out="$("$HEED" run --headless --bin-dir "$WORK/bin" 2>&1)"; rc=$?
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

echo "$pass passed, 0 failed"
