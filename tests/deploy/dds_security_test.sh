#!/usr/bin/env bash
# DDS Security through heed's transport (deploy/dds/secure.xml and
# deploy/security/make-test-ca.sh), in a network namespace of its own so that no
# other test's participants can be seen. Five participants at once on domain 9:
#   alice, bob   identities signed by the cell's CA, permissions signed by it;
#   mallory      a complete PKI of its own (another CA): secured, but not by ours;
#   plain, plain2  no security at all (deploy/dds/loopback.xml): they talk to each
#                other, in clear, which shows the capture below works.
# Each writes Event, Heartbeat and ScenarioControl stamped with its name and records
# whose samples it reads. Passes when alice and bob hear each other on all three
# topics and nobody else, mallory hears nobody, plain and plain2 only each other; a capture of the wire shows
# plain's samples in clear text and never alice's or bob's; and a participant whose
# permissions are signed by another CA is refused at start.
#   dds_security_test.sh SECURE_PROBE
set -u
PROBE="${1:?usage: dds_security_test.sh SECURE_PROBE}"
ROOT="${HEED_ROOT:-$(cd "$(dirname "$0")/../.." && pwd)}"
NS="heedsec$$"
WORK="$(mktemp -d /tmp/heed-security.XXXXXX)"
PIDS=()
cleanup() {
  [ -n "${TCPDUMP:-}" ] && kill -KILL "$TCPDUMP" 2>/dev/null
  for pid in "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  wait 2>/dev/null
  ip netns del "$NS" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() {
  echo "FAIL: $*"
  for f in "$WORK"/*.out; do echo "--- $(basename "$f")"; cat "$f"; done
  exit 1
}
if [ "$(id -u)" != 0 ] || ! ip netns add "$NS" 2>/dev/null; then
  echo "SKIP: ip netns needs root here"; exit 77
fi
ip -n "$NS" link set lo up

"$ROOT/deploy/security/make-test-ca.sh" "$WORK/pki" alice bob > /dev/null || fail "make-test-ca.sh"
HEED_CA_SUBJECT="/O=elsewhere/CN=rogue CA" "$ROOT/deploy/security/make-test-ca.sh" "$WORK/rogue" mallory alice \
  > /dev/null || fail "make-test-ca.sh (rogue)"
# forged: alice's real identity, but governance and permissions signed by the rogue CA.
mkdir -p "$WORK/forged"
cp "$WORK/pki/ca.cert.pem" "$WORK/pki/alice.cert.pem" "$WORK/pki/alice.key.pem" "$WORK/forged/"
cp "$WORK/rogue/governance.p7s" "$WORK/rogue/permissions.p7s" "$WORK/forged/"

SECURE="$ROOT/deploy/dds/secure.xml"
probe() {  # probe NAME PKI_DIR|- CONFIG ARGS...
  local name="$1" dir="$2" cfg="$3"; shift 3
  HEED_DDS_SECURITY_DIR="$dir" HEED_DDS_IDENTITY="$name" \
    ip netns exec "$NS" "$PROBE" "$name" --dds-config "$cfg" --domain 9 "$@" > "$WORK/$name.out" 2>&1 &
  PIDS+=($!)
}
# A capture of everything on the namespace's loopback while the probes run.
if command -v tcpdump > /dev/null; then
  ip netns exec "$NS" tcpdump -i lo -U -w "$WORK/wire.pcap" udp > "$WORK/tcpdump.log" 2>&1 &
  TCPDUMP=$!
  sleep 1
fi
probe mallory "$WORK/rogue" "$SECURE" --min-s 20 --max-s 20
probe plain - "$ROOT/deploy/dds/loopback.xml" --min-s 20 --max-s 20
probe plain2 - "$ROOT/deploy/dds/loopback.xml" --min-s 20 --max-s 20
probe alice "$WORK/pki" "$SECURE" --min-s 15 --max-s 60 --until bob
probe bob "$WORK/pki" "$SECURE" --min-s 15 --max-s 60 --until alice
for pid in "${PIDS[@]}"; do wait "$pid" || fail "a probe exited with $?"; done
if [ -n "${TCPDUMP:-}" ]; then
  sleep 0.5
  kill -INT "$TCPDUMP"; wait "$TCPDUMP" 2>/dev/null; TCPDUMP=""
  # plain's samples (to plain2) are in clear, so the capture works; alice's and bob's never are.
  grep -qa "payload-of-plain" "$WORK/wire.pcap" || fail "the capture does not show plain's clear-text samples"
  for n in alice bob; do
    if grep -qa "payload-of-$n" "$WORK/wire.pcap"; then fail "$n's Event went over the wire in clear"; fi
  done
  echo "wire: plain's samples in clear text, alice's and bob's encrypted ($(stat -c %s "$WORK/wire.pcap") bytes captured)"
fi

heard() { sed -n "s/^heard $2: //p" "$WORK/$1.out"; }
for topic in Event Heartbeat ScenarioControl; do
  [ "$(heard alice $topic)" = bob ] || fail "alice heard [$(heard alice $topic)] on $topic, expected [bob]"
  [ "$(heard bob $topic)" = alice ] || fail "bob heard [$(heard bob $topic)] on $topic, expected [alice]"
  [ -z "$(heard mallory $topic)" ] || fail "mallory (another CA) read $topic from [$(heard mallory $topic)]"
  [ "$(heard plain $topic)" = plain2 ] || fail "plain (no security) heard [$(heard plain $topic)] on $topic, expected [plain2]"
  [ "$(heard plain2 $topic)" = plain ] || fail "plain2 (no security) heard [$(heard plain2 $topic)] on $topic, expected [plain]"
done
echo "alice <-> bob on Event, Heartbeat, ScenarioControl; mallory read nothing, plain and plain2 only each other; nothing they wrote reached alice or bob"

# Permissions signed by another CA: refused before the participant exists.
HEED_DDS_SECURITY_DIR="$WORK/forged" HEED_DDS_IDENTITY=alice \
  ip netns exec "$NS" "$PROBE" alice --dds-config "$SECURE" --domain 9 --max-s 2 > "$WORK/forged.out" 2>&1
rc=$?
[ $rc = 1 ] && grep -q "transport refused" "$WORK/forged.out" || fail "forged permissions: exit $rc, expected a refused transport"
echo "forged permissions refused: $(grep -o 'transport refused.*' "$WORK/forged.out" | head -1)"
echo "1 passed, 0 failed"
