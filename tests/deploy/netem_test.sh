#!/usr/bin/env bash
# Degraded links: the multi-host cell of multihost_test.sh (twin,
# perception, controller, planner and a "tools" judge each in its own network
# namespace, deploy/netns/cell.sh, unicast peers on domain 8), with the controller's
# link impaired while pick-and-place runs in real time:
#   mild   5 % of the UDP packets into and out of the controller dropped (and, where
#          the kernel has sch_netem, delayed 20 ms +- 10 ms): the controller must say
#          it is degraded (Event "degraded", from the fail-safe monitor's count of
#          JointState samples it never saw) and nobody may be touched;
#   heavy  every packet dropped for HEED_NETEM_BLACKOUT_S (default 2) s while the arm
#          moves: the deadlines trip, so the twin holds the arm (its Event "failsafe":
#          no JointCommand) and the controller stops it (its "failsafe": JointState
#          silent); then back to mild: the controller resumes ("failsafe_cleared") and
#          the task in progress completes (task_done), still with no contact.
# Impairment: `tc qdisc ... netem` on the controller's eth0 and on its port of the
# bridge when the kernel has sch_netem; otherwise (this CI's kernel has none: it is
# reported) nftables `numgen random` drop rules in the controller's namespace, which
# drop but cannot delay. Skipped (exit 77) without root / ip netns, or with neither
# netem nor nft. Every namespace is removed on exit (trap); every wait is bounded.
#
#   netem_test.sh BIN_DIR        (BIN_DIR holds heed, heed-twin, heed-perception, ...)
# Optional: HEED_NETEM_DEADLINE_S=N   give up after N s of scenario (default 180)
set -u
BIN="${1:?usage: netem_test.sh BIN_DIR}"
ROOT="${HEED_ROOT:-$(cd "$(dirname "$0")/../.." && pwd)}"
CELL="$ROOT/deploy/netns/cell.sh"
DDS_XML="$ROOT/deploy/dds/unicast-peers.xml"
DOMAIN=8
DEADLINE_S="${HEED_NETEM_DEADLINE_S:-180}"
BLACKOUT_S="${HEED_NETEM_BLACKOUT_S:-2}"
PREFIX="hn$$"
export HEED_NETNS_SUBNET="${HEED_NETNS_SUBNET:-10.78.$(( $$ % 200 + 20 ))}"
HOSTS=(twin perception controller planner tools)
source "$ROOT/tests/lib/harness.sh"
harness_init netem
harness_teardown '"$CELL" down "$PREFIX"'

if [ "$(id -u)" != 0 ] || ! ip netns add "$PREFIX-probe" 2>/dev/null; then
  echo "SKIP: ip netns needs root here"; exit 77
fi
# Which impairment this kernel offers.
ip -n "$PREFIX-probe" link set lo up
MODE=""
if command -v tc >/dev/null && ip netns exec "$PREFIX-probe" tc qdisc add dev lo root netem delay 1ms 2>/dev/null; then
  MODE=netem
elif command -v nft >/dev/null && ip netns exec "$PREFIX-probe" nft add table inet heed_probe 2>/dev/null; then
  MODE=nft
  echo "NOTE: this kernel has no sch_netem (tc qdisc add ... netem: unknown qdisc kind):"
  echo "      packets are dropped with nftables (numgen random); no delay is emulated"
fi
ip netns del "$PREFIX-probe"
if [ -z "$MODE" ]; then
  command -v tc >/dev/null || echo "SKIP: tc (iproute2) is missing"
  echo "SKIP: neither tc netem (kernel module sch_netem) nor nft (package nftables) is available"
  exit 77
fi

"$CELL" up "$PREFIX" "${HOSTS[@]}" || fail "cannot create the namespaces"
CTL_NS="$PREFIX-controller"
CTL_PORT=v3  # the controller is host 3: its port on the bridge (cell.sh)

# impair LEVEL: none, mild or heavy, on the controller's link (both directions).
impair() {
  local level="$1"
  if [ "$MODE" = netem ]; then
    local spec
    case "$level" in
      none) spec="" ;;
      mild) spec="delay 20ms 10ms distribution normal loss 5%" ;;
      heavy) spec="loss 100%" ;;
    esac
    ip netns exec "$CTL_NS" tc qdisc del dev eth0 root 2>/dev/null
    ip netns exec "$PREFIX-sw" tc qdisc del dev "$CTL_PORT" root 2>/dev/null
    if [ -n "$spec" ]; then
      # shellcheck disable=SC2086
      ip netns exec "$CTL_NS" tc qdisc add dev eth0 root netem $spec || return 1
      # shellcheck disable=SC2086
      ip netns exec "$PREFIX-sw" tc qdisc add dev "$CTL_PORT" root netem $spec || return 1
    fi
  else
    local rule
    case "$level" in
      none) rule="" ;;
      mild) rule="meta l4proto udp numgen random mod 1000 < 50 counter name dropped drop" ;;
      heavy) rule="meta l4proto udp counter name dropped drop" ;;
    esac
    if ! ip netns exec "$CTL_NS" nft list table inet heed_impair >/dev/null 2>&1; then
      ip netns exec "$CTL_NS" nft -f - <<'EOF' || return 1
table inet heed_impair {
  counter dropped {}
  chain input { type filter hook input priority 0; policy accept; }
  chain output { type filter hook output priority 0; policy accept; }
}
EOF
    fi
    ip netns exec "$CTL_NS" nft flush chain inet heed_impair input || return 1
    ip netns exec "$CTL_NS" nft flush chain inet heed_impair output || return 1
    if [ -n "$rule" ]; then
      ip netns exec "$CTL_NS" nft add rule inet heed_impair input $rule || return 1
      ip netns exec "$CTL_NS" nft add rule inet heed_impair output $rule || return 1
    fi
  fi
  echo "$(date +%T.%N | cut -c1-12) controller link: $level ($MODE)"
}
dropped() {  # packets dropped so far (nft mode), or the netem qdiscs' drop counts
  if [ "$MODE" = nft ]; then
    ip netns exec "$CTL_NS" nft list counter inet heed_impair dropped 2>/dev/null | sed -n 's/.*packets \([0-9]*\).*/\1/p'
  else
    local a b
    a=$(ip netns exec "$CTL_NS" tc -s qdisc show dev eth0 | sed -n 's/.*dropped \([0-9]*\).*/\1/p' | head -1)
    b=$(ip netns exec "$PREFIX-sw" tc -s qdisc show dev "$CTL_PORT" | sed -n 's/.*dropped \([0-9]*\).*/\1/p' | head -1)
    echo $(( ${a:-0} + ${b:-0} ))
  fi
}

declare -A ADDR
for h in "${HOSTS[@]}"; do ADDR[$h]="$("$CELL" addr "$PREFIX" "$h")"; done
export HEED_DDS_PEER_TWIN="${ADDR[twin]}" HEED_DDS_PEER_PERCEPTION="${ADDR[perception]}" \
       HEED_DDS_PEER_CONTROLLER="${ADDR[controller]}" HEED_DDS_PEER_PLANNER="${ADDR[planner]}" \
       HEED_DDS_PEER_WEB="${ADDR[tools]}" HEED_DDS_PEER_TOOLS="${ADDR[tools]}" HEED_DDS_MAX_PARTICIPANTS=2
echo "hosts: $(for h in "${HOSTS[@]}"; do printf '%s=%s ' "$h" "${ADDR[$h]}"; done)"

"$BIN/heed" costmaps build > "$WORK/costmaps.log" 2>&1 || fail "heed costmaps build"

on() {
  local host="$1"; shift
  HEED_DDS_ADDRESS="${ADDR[$host]}" ip netns exec "$PREFIX-$host" "$@" > "$WORK/$host.log" 2>&1 &
  PIDS+=($!)
  eval "PID_$host=$!"
}
DDS=(--dds-config "$DDS_XML" --domain $DOMAIN)
on tools "$BIN/heed" topic echo Event "${DDS[@]}"
on planner "$BIN/heed-planner" "${DDS[@]}" --realtime
on controller "$BIN/heed-controller" "${DDS[@]}" --realtime
on perception "$BIN/heed-perception" "${DDS[@]}" --realtime
sleep 3
on twin "$BIN/heed-twin" --scenario pick-and-place --realtime --until-done \
  --set transport.dds_config="$DDS_XML" --set transport.domain_id=$DOMAIN
start=$(date +%s)

EV="$WORK/tools.log"
# seen KIND [SOURCE]: an Event of that kind (from that source) was echoed.
seen() {
  if [ $# -ge 2 ]; then grep "\"kind\": *\"$1\"" "$EV" 2>/dev/null | grep -q "\"source\": *\"$2\""
  else grep -q "\"kind\": *\"$1\"" "$EV" 2>/dev/null; fi
}
alive_all() {
  for h in twin planner controller perception tools; do
    pid_var="PID_$h"; kill -0 "${!pid_var}" 2>/dev/null || { echo "$h exited"; return 1; }
  done
}
# wait_for WHAT SECONDS CONDITION...: polls CONDITION every 0.5 s.
wait_for() {
  local what="$1" limit="$2"; shift 2
  local t0; t0=$(date +%s)
  until "$@"; do
    local why; why=$(alive_all) || fail "$why while waiting for $what"
    [ $(( $(date +%s) - t0 )) -ge "$limit" ] && fail "no $what within $limit s"
    [ $(( $(date +%s) - start )) -ge "$DEADLINE_S" ] && fail "scenario deadline ($DEADLINE_S s) while waiting for $what"
    sleep 0.5
  done
  echo "$(date +%T.%N | cut -c1-12) seen: $what ($(( $(date +%s) - start )) s into the run)"
}

# 1. Mild: the controller says it is degraded.
wait_for "the first task_start" 90 seen task_start
impair mild || fail "cannot impair the controller's link"
wait_for "Event degraded from the controller" 60 seen degraded controller
# 2. Heavy, while the arm moves (the first plan is ready and running a few seconds
# after the start): the deadlines trip and the arm is stopped.
sleep 6
impair heavy || fail "cannot black out the controller's link"
sleep "$BLACKOUT_S"
wait_for "the twin's fail-safe hold (no JointCommand)" 30 seen failsafe twin
impair mild || fail "cannot restore the controller's link"
wait_for "the controller's fail-safe stop (a silent stream)" 60 seen failsafe controller
wait_for "the controller resuming (failsafe_cleared)" 60 seen failsafe_cleared controller
# 3. The task in progress completes under the mild impairment.
wait_for "a task_done after the blackout" 120 seen task_done
drops=$(dropped)
impair none
if grep -q '"kind": *"contact"' "$EV"; then fail "contact with a human"; fi
why=$(alive_all) || fail "$why"
echo "--- the controller's degraded and fail-safe Events"
grep -E '"kind": *"(degraded|degraded_cleared|failsafe|failsafe_cleared)"' "$EV" | sed 's/"stamp_ns": *[0-9]*, *//' | head -20
echo "controller link: $drops packets dropped ($MODE); no contact; every process alive; $(( $(date +%s) - start )) s"
echo "1 passed, 0 failed"
