#!/usr/bin/env bash
# A robot cell's network on one machine, for tests and for trying the multi-host
# configurations (deploy/MULTIHOST.md) without several hosts: one network namespace
# per "host", each with one interface eth0 on a private /24, joined by a bridge in
# a namespace of its own (PREFIX-sw). Nothing is added to the machine's own network
# namespace. Needs root (ip netns).
#
#   cell.sh up PREFIX HOST...   create PREFIX-sw and PREFIX-HOST for each HOST;
#                               HOST number i (from 1) gets SUBNET.i, e.g. 10.77.0.1
#   cell.sh down PREFIX         delete every namespace named PREFIX-* (idempotent)
#   cell.sh addr PREFIX HOST    print HOST's address
#   cell.sh exec PREFIX HOST CMD...   run CMD in HOST's namespace
# SUBNET is HEED_NETNS_SUBNET (default 10.77.0: first three octets).
set -euo pipefail
SUBNET="${HEED_NETNS_SUBNET:-10.77.0}"
cmd="${1:-}"; prefix="${2:-}"
[ -n "$cmd" ] && [ -n "$prefix" ] || { sed -n '2,16p' "$0"; exit 2; }
shift 2

case "$cmd" in
  up)
    [ $# -ge 1 ] || { echo "cell.sh up: name at least one host" >&2; exit 2; }
    sw="$prefix-sw"
    ip netns add "$sw"
    ip -n "$sw" link set lo up
    ip -n "$sw" link add br0 type bridge
    ip -n "$sw" link set br0 up
    i=0
    for host in "$@"; do
      i=$((i + 1))
      ns="$prefix-$host"
      ip netns add "$ns"
      ip -n "$ns" link set lo up
      # Both ends are created inside the namespaces: the machine's own never sees them.
      ip -n "$sw" link add "v$i" type veth peer name eth0 netns "$ns"
      ip -n "$sw" link set "v$i" master br0 up
      ip -n "$ns" addr add "$SUBNET.$i/24" dev eth0
      ip -n "$ns" link set eth0 up multicast on
    done
    ;;
  down)
    for ns in $(ip netns list | awk '{print $1}'); do
      case "$ns" in "$prefix"-*) ip netns del "$ns" 2>/dev/null || true ;; esac
    done
    ;;
  addr)
    host="${1:?cell.sh addr PREFIX HOST}"
    ip -n "$prefix-$host" -4 -o addr show dev eth0 | awk '{print $4}' | cut -d/ -f1
    ;;
  exec)
    host="${1:?cell.sh exec PREFIX HOST CMD...}"; shift
    exec ip netns exec "$prefix-$host" "$@"
    ;;
  *)
    echo "cell.sh: unknown command $cmd (up, down, addr, exec)" >&2; exit 2 ;;
esac
