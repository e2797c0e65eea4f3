#!/usr/bin/env bash
# Multi-host deployment on one machine: heed-twin, heed-perception, heed-controller
# and heed-planner each in its own network namespace ("host"), joined by veth pairs
# on a bridge (deploy/netns/cell.sh), talking over DDS with the shipped unicast-peers
# configuration (deploy/dds/unicast-peers.xml) on domain 7. A fifth namespace
# ("tools") runs `heed topic echo Event` as the judge. Passes when pick-and-place
# completes (task_done pick, then place), nobody is touched, every process is still
# alive at the end, and every host's interface carried DDS traffic. The namespaces are
# removed on every exit (trap). Needs root; skipped (exit 77) when ip netns is refused.
#
#   multihost_test.sh BIN_DIR        (BIN_DIR holds heed, heed-twin, heed-perception, ...)
# Optional: HEED_MH_CONFIG=FILE      parameter file for every process (default theirs)
#           HEED_MH_DEADLINE_S=N     give up after N s of scenario (default 150)
set -u
BIN="${1:?usage: multihost_test.sh BIN_DIR}"
ROOT="${HEED_ROOT:-$(cd "$(dirname "$0")/../.." && pwd)}"
CELL="$ROOT/deploy/netns/cell.sh"
DDS_XML="$ROOT/deploy/dds/unicast-peers.xml"
DOMAIN=7
DEADLINE_S="${HEED_MH_DEADLINE_S:-150}"
PREFIX="hm$$"
HOSTS=(twin perception controller planner tools)
source "$ROOT/tests/lib/harness.sh"
harness_init multihost
harness_teardown '"$CELL" down "$PREFIX"'
harness_need_netns "$PREFIX-probe"

"$CELL" up "$PREFIX" "${HOSTS[@]}" || fail "cannot create the namespaces"
declare -A ADDR
for h in "${HOSTS[@]}"; do ADDR[$h]="$("$CELL" addr "$PREFIX" "$h")"; done
export HEED_DDS_PEER_TWIN="${ADDR[twin]}" HEED_DDS_PEER_PERCEPTION="${ADDR[perception]}" \
       HEED_DDS_PEER_CONTROLLER="${ADDR[controller]}" HEED_DDS_PEER_PLANNER="${ADDR[planner]}" \
       HEED_DDS_PEER_WEB="${ADDR[tools]}" HEED_DDS_PEER_TOOLS="${ADDR[tools]}" HEED_DDS_MAX_PARTICIPANTS=2
echo "hosts: $(for h in "${HOSTS[@]}"; do printf '%s=%s ' "$h" "${ADDR[$h]}"; done)"

CONFIG_ARGS=()
[ -n "${HEED_MH_CONFIG:-}" ] && CONFIG_ARGS=(--config "$HEED_MH_CONFIG")
# The grids every node loads: built (or found valid) once, before anything starts.
"$BIN/heed" costmaps build "${CONFIG_ARGS[@]}" > "$WORK/costmaps.log" 2>&1 || fail "heed costmaps build"

# on HOST CMD...: run CMD in HOST's namespace with that host's address, in the background.
on() {
  local host="$1"; shift
  HEED_DDS_ADDRESS="${ADDR[$host]}" ip netns exec "$PREFIX-$host" "$@" > "$WORK/$host.log" 2>&1 &
  PIDS+=($!)
  eval "PID_$host=$!"
}
DDS=(--dds-config "$DDS_XML" --domain $DOMAIN)
on tools "$BIN/heed" topic echo Event "${DDS[@]}" "${CONFIG_ARGS[@]}"
on planner "$BIN/heed-planner" "${DDS[@]}" "${CONFIG_ARGS[@]}" --realtime
on controller "$BIN/heed-controller" "${DDS[@]}" "${CONFIG_ARGS[@]}" --realtime
on perception "$BIN/heed-perception" "${DDS[@]}" "${CONFIG_ARGS[@]}" --realtime
# Let the consumers come up and discover each other before the clock starts.
sleep 3
on twin "$BIN/heed-twin" --scenario pick-and-place --realtime --until-done "${CONFIG_ARGS[@]}" \
  --set transport.dds_config="$DDS_XML" --set transport.domain_id=$DOMAIN

# tasks_done: the tasks completed so far, in order, comma-separated: from task_done
# events, and from a task_start that says the previous one is done ("(PLACE done;
# start PICK ...)": the controller does not always send task_done before switching);
# a task named by both (task_done, then the switch that says so) counts once.
tasks_done() {
  sed -n -e 's/.*"detail": *"\([a-z_]*\)[^"]*", *"kind": *"task_done".*/\1/p' \
         -e 's/.*"detail": *"[^"]*(\([A-Z_]*\) done;[^"]*", *"kind": *"task_start".*/\L\1/p' \
      "$WORK/tools.log" 2>/dev/null | uniq | paste -sd, -
}
start=$(date +%s)
result=""
while :; do
  done_list="$(tasks_done)"
  case "$done_list" in pick,place*) result=done; break ;; esac
  kill -0 "$PID_twin" 2>/dev/null || { result="twin exited"; break; }
  for h in planner controller perception tools; do
    pid_var="PID_$h"; kill -0 "${!pid_var}" 2>/dev/null || { result="$h exited"; break 2; }
  done
  [ $(( $(date +%s) - start )) -ge "$DEADLINE_S" ] && { result="deadline"; break; }
  sleep 1
done
elapsed=$(( $(date +%s) - start ))
[ "$result" = done ] || fail "$result after ${elapsed} s; tasks done: [$(tasks_done)], expected [pick,place]"
if grep -q '"kind": *"contact"' "$WORK/tools.log"; then fail "contact with a human"; fi
# Every host's only interface carried DDS traffic (nothing went over a shared loopback).
for h in twin perception controller planner; do
  rx=$(ip netns exec "$PREFIX-$h" cat /sys/class/net/eth0/statistics/rx_bytes)
  tx=$(ip netns exec "$PREFIX-$h" cat /sys/class/net/eth0/statistics/tx_bytes)
  echo "$h (${ADDR[$h]}): eth0 rx $rx B, tx $tx B"
  [ "$rx" -gt 10000 ] && [ "$tx" -gt 10000 ] || fail "$h exchanged almost nothing on eth0 (rx $rx, tx $tx)"
done
echo "pick-and-place completed across 4 namespaces in ${elapsed} s (tasks: $(tasks_done))"
echo "1 passed, 0 failed"
