#!/usr/bin/env bash
# `heed topic list | echo | hz` against a running publisher (heed_dds_probe publish),
# driven as a person drives them. Usage: topic_cli_test.sh HEED PROBE
set -euo pipefail
heed=$1
probe=$2
domain=$(( ($$ % 200) + 20 ))
fail() { echo "FAIL: $*" >&2; exit 1; }

"$probe" publish "$domain" 8 > /dev/null &
pub=$!
trap 'kill $pub 2>/dev/null || true; wait $pub 2>/dev/null || true' EXIT
sleep 0.5

list=$("$heed" topic list --json --domain "$domain" --settle 1)
echo "$list" | grep -q '"name":"JointState"' || fail "list has no JointState: $list"
# The publisher (node "probe") has one JointState writer and one JointCommand reader.
row() { echo "$list" | grep -o "{\"dds_name\":\"heed/$1\"[^}]*}"; }
state=$(row JointState)
command=$(row JointCommand)
echo "$state" | grep -q '"writers":1' || fail "list does not show the JointState writer: $state"
echo "$state" | grep -q '"writer_nodes":\["probe"\]' || fail "list does not name the writer's node: $state"
echo "$state" | grep -q '"type":"heed::msg::JointState"' || fail "list has the wrong type: $state"
echo "$command" | grep -q '"readers":1' || fail "list does not show the JointCommand reader: $command"
"$heed" topic list --domain "$domain" --settle 0.2 | grep -q '^JointState ' || fail "the table has no JointState row"

echo_out=$("$heed" topic echo JointState --count 3 --timeout 5 --domain "$domain")
[ "$(echo "$echo_out" | wc -l)" -eq 3 ] || fail "echo --count 3 printed: $echo_out"
echo "$echo_out" | while read -r line; do
  case "$line" in
    '{'*'"stamp_ns":'*'}') ;;
    *) fail "not a JSON sample line: $line" ;;
  esac
done
"$heed" topic echo Heartbeat --count 1 --timeout 5 --domain "$domain" | grep -q '"node":"probe"' \
  || fail "echo Heartbeat did not show the probe"
if "$heed" topic echo PlanResult --count 1 --timeout 0.5 --domain "$domain" > /dev/null; then
  fail "echo of a silent topic should fail after --timeout"
fi
if "$heed" topic echo NoSuchTopic --domain "$domain" 2> /dev/null; then fail "an unknown topic must fail"; fi

hz_out=$("$heed" topic hz JointState --window 1 --duration 2.5 --domain "$domain")
rate=$(echo "$hz_out" | sed -n 's/^average rate: \([0-9.]*\) Hz/\1/p' | tail -1)
[ -n "$rate" ] || fail "hz printed no rate: $hz_out"
# The probe publishes about every millisecond (paced by a 1 ms wait): a few hundred Hz at least.
awk -v r="$rate" 'BEGIN { exit !(r > 200 && r < 2000) }' || fail "implausible rate $rate Hz"
echo "topic cli: ok (JointState at $rate Hz)"
