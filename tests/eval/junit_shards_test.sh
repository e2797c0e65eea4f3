#!/usr/bin/env bash
# JUnit reports and sharded sweeps, driven as a CI job would:
#  1. a failing `heed run --junit`: the file is valid against the common JUnit schema
#     (fixtures/junit.xsd, xmllint) and names the scenario, the seed, the failure and
#     the replay command; heed eval mirror's file holds a testcase per level;
#  2. --shard K/N is checked (K in 1..N);
#  3. `heed eval safety --seeds 4` on one machine, and the same seeds as two shards
#     joined by `heed eval merge`: the same summary (wall clock and directories aside)
#     and the same JUnit testcases, both files valid;
#  4. merge refuses a missing shard, a shard given twice, a shard of another campaign.
# usage: junit_shards_test.sh HEED_BIN XSD
set -euo pipefail
heed=$1
xsd=$2
root=${HEED_ROOT:?HEED_ROOT must name the source tree}
command -v xmllint >/dev/null || { echo "FAIL: xmllint missing (deploy/install-deps.sh installs libxml2-utils)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# --- 1. a failing run --------------------------------------------------------------
# fast-intrusion (its name stays) with a 2 s limit: pick and place cannot both complete.
sed 's/"duration_limit_s": *[0-9.]*/"duration_limit_s": 2/' "$root/scenarios/fast-intrusion.json" > "$tmp/too-short.json"
grep -q '"duration_limit_s": 2' "$tmp/too-short.json" || fail "could not shorten the scenario"
if "$heed" run "$tmp/too-short.json" --inproc --lockstep --until-done --seed 7 --junit "$tmp/run.xml" 2>"$tmp/run.err"; then
  fail "the 2 s run succeeded"
fi
[ -s "$tmp/run.xml" ] || { cat "$tmp/run.err"; fail "no JUnit file from heed run"; }
xmllint --noout --schema "$xsd" "$tmp/run.xml" || fail "run.xml is not valid JUnit"
grep -q 'classname="run.fast-intrusion"' "$tmp/run.xml" || fail "the testcase does not name the scenario"
grep -q 'name="fast-intrusion seed 7"' "$tmp/run.xml" || fail "the testcase does not name the seed"
grep -q '<failure message="[^"]' "$tmp/run.xml" || fail "no failure message"
grep -q "replay: heed run $tmp/too-short.json --inproc --lockstep --until-done --seed 7" "$tmp/run.xml" ||
  fail "no replay command in system-out"
grep -q -- '--junit' "$tmp/run.xml" && fail "the replay command repeats --junit"
grep -q 'tests="1" failures="1" errors="0"' "$tmp/run.xml" || fail "wrong counts in the testsuite"
echo "ok: failing heed run's JUnit"

# heed eval mirror: one testcase per level, each with its replay command.
"$heed" eval mirror --levels 0,1 --duration 3 --quiet --out "$tmp/mirror" --junit "$tmp/mirror.xml" >/dev/null ||
  fail "heed eval mirror failed"
xmllint --noout --schema "$xsd" "$tmp/mirror.xml" || fail "mirror.xml is not valid JUnit"
[ "$(grep -c '<testcase ' "$tmp/mirror.xml")" = 2 ] || fail "mirror.xml: not one testcase per level"
grep -q 'name="level 1.00 seed [0-9]*"' "$tmp/mirror.xml" || fail "mirror.xml: no level 1 testcase"
grep -q 'replay: heed run .* --set twin.perturbation.level=1' "$tmp/mirror.xml" || fail "mirror.xml: no replay"
echo "ok: heed eval mirror's JUnit"

# --- 2. --shard is checked -----------------------------------------------------------
for bad in 3/2 0/2 2 a/b 1/0; do
  if "$heed" eval safety --seeds 2 --shard "$bad" --out "$tmp/bad" 2>"$tmp/bad.err"; then fail "--shard $bad accepted"; fi
  grep -q -- "--shard '$bad'" "$tmp/bad.err" || { cat "$tmp/bad.err"; fail "--shard $bad: no message naming it"; }
done
echo "ok: --shard validated"

# --- 3. one machine vs two shards ----------------------------------------------------
common=(--seeds 4 --seed 3 --quiet --no-mcap --jobs 2)
set +e
"$heed" eval safety "${common[@]}" --out "$tmp/whole" --junit "$tmp/whole.xml"; rc_whole=$?
"$heed" eval safety "${common[@]}" --shard 1/2 --out "$tmp/s1"; rc1=$?
"$heed" eval safety "${common[@]}" --shard 2/2 --out "$tmp/s2"; rc2=$?
"$heed" eval merge "$tmp/s2" "$tmp/s1" --out "$tmp/merged" --junit "$tmp/merged.xml"; rc_merged=$?
set -e
echo "exit codes: whole $rc_whole, shards $rc1 $rc2, merged $rc_merged"
[ "$rc_whole" -le 1 ] && [ "$rc_merged" = "$rc_whole" ] || fail "merge exit $rc_merged, whole $rc_whole"
[ "$(ls "$tmp/s1/runs" | wc -l)" = 2 ] && [ "$(ls "$tmp/s2/runs" | wc -l)" = 2 ] || fail "shards do not hold 2 runs each"
xmllint --noout --schema "$xsd" "$tmp/whole.xml" "$tmp/merged.xml" || fail "campaign JUnit not valid"
python3 - "$tmp" <<'PY'
import json, re, sys
tmp = sys.argv[1]
def load(d):
    s = json.load(open(f"{tmp}/{d}/summary.json"))
    s.pop("wall_s", None); s.pop("runs_per_minute", None)
    # Generated scenarios live in each report's own directory.
    return json.loads(json.dumps(s).replace(f"{tmp}/{d}/", "DIR/"))
whole, merged = load("whole"), load("merged")
assert whole["runs"] == 4, whole["runs"]
if whole != merged:
    for k in sorted(set(whole) | set(merged)):
        if whole.get(k) != merged.get(k): print("differs:", k, whole.get(k), merged.get(k))
    sys.exit("FAIL: merged summary differs from the single-machine one")
cases = lambda f: sorted(re.findall(r'<testcase classname="([^"]*)" name="([^"]*)"', open(f).read()))
a, b = cases(f"{tmp}/whole.xml"), cases(f"{tmp}/merged.xml")
assert len(a) == 4 and a == b, (a, b)
print("ok: merged summary == single machine:", whole["runs"], "runs,", whole["successes"], "successes,",
      len(whole["failed_runs"]), "failed")
PY

# --- 4. refusals ---------------------------------------------------------------------
expect_refused() {  # message, dirs...
  local msg=$1; shift
  if "$heed" eval merge "$@" --out "$tmp/refused" 2>"$tmp/refused.err"; then fail "merge of $* accepted"; fi
  grep -q "$msg" "$tmp/refused.err" || { cat "$tmp/refused.err"; fail "merge of $*: no '$msg'"; }
}
expect_refused "shard(s) 2/2 missing" "$tmp/s1"
expect_refused "given twice" "$tmp/s1" "$tmp/s1"
cp -r "$tmp/s2" "$tmp/other"
python3 - "$tmp/other/shard.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); m["identity"]["seed"] += 1; json.dump(m, open(sys.argv[1], "w"))
PY
expect_refused "is of another campaign" "$tmp/s1" "$tmp/other"
expect_refused "cannot read" "$tmp/s1" "$tmp/nowhere"
echo "ok: merge refusals"
