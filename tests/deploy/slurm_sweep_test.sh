#!/usr/bin/env bash
# A sharded safety sweep on a single-node Slurm cluster started here, as the shipped
# deploy/slurm/ scripts run it: munged, slurmctld and slurmd (Debian's slurm-wlm and
# munge) in a network namespace of their own (loopback only), SLURM_CONF naming this
# host as controller and node, every key, socket, spool and log in a temporary
# directory, every daemon bound to 127.0.0.1 only (CommunicationParameters=NoInAddrAny,
# NoCtldInAddrAny; not in a network namespace: Slurm resolves addresses with
# AI_ADDRCONFIG, which finds none where only loopback is configured, and `ip netns exec`
# remounts /sys, hiding the cgroup hierarchy slurmd initialises); deploy/slurm/submit.sh submits a 2-task array over `--seeds 4` and the
# afterok merge; the merged report must equal the single-machine sweep of the same
# seeds (summary.json without its wall-clock fields, with its failures list).
# Fails, never skips, when Slurm cannot start. Every daemon it started is stopped by
# its PID.
# usage: slurm_sweep_test.sh HEED_BIN
set -uo pipefail
heed=$1
root=${HEED_ROOT:?HEED_ROOT must name the source tree}
fail() { echo "FAIL: $*"; exit 1; }
[ "$(id -u)" = 0 ] || fail "needs root (slurmd runs the jobs as their users)"
for tool in munged slurmctld slurmd sbatch squeue scontrol scancel python3; do
  command -v "$tool" >/dev/null || fail "$tool missing (deploy/install-deps.sh installs slurm-wlm, munge)"
done

tmp=$(mktemp -d /tmp/heed-slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$tmp/jobs" ]; then
    for j in $(cat "$tmp/jobs"); do scancel "$j" 2>/dev/null; done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill "${pids[i]}" 2>/dev/null
  done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
host=$(hostname -s)
# Ports of this test's own (a cluster that might run here keeps 6817/6818).
ctld_port=$((20000 + $$ % 20000))
slurmd_port=$((ctld_port + 1))

# --- munge -----------------------------------------------------------------------
mkdir -m 755 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged --foreground --force --socket="$tmp/munge/munge.sock" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/munged.seed" 2>"$tmp/munge/munged.err" &
pids+=($!)
for _ in $(seq 100); do [ -S "$tmp/munge/munge.sock" ] && break; sleep 0.1; done
[ -S "$tmp/munge/munge.sock" ] || { cat "$tmp/munge/munged.log" 2>/dev/null; fail "munged did not start"; }

# --- slurm ----------------------------------------------------------------------------
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/out"
export SLURM_CONF="$tmp/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=heedtest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.sock
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
MailProg=/bin/true
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 RealMemory=512 State=UNKNOWN
PartitionName=heed Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i -f "$SLURM_CONF" 2>"$tmp/log/slurmctld.err" &
pids+=($!)
slurmd -D -f "$SLURM_CONF" 2>"$tmp/log/slurmd.err" &
pids+=($!)
up=0
for _ in $(seq 60); do
  if scontrol show node "$host" 2>/dev/null | grep -Eq 'State=(IDLE|MIXED|ALLOCATED)'; then up=1; break; fi
  sleep 1
done
if [ "$up" != 1 ]; then
  scontrol show node "$host" 2>&1
  tail -20 "$tmp/log/slurmctld.err" "$tmp/log/slurmd.err" "$tmp/munge/munged.err" 2>/dev/null
  fail "Slurm did not come up (node $host not idle after 60 s)"
fi
echo "ok: slurmctld, slurmd and munged up on 127.0.0.1 (node $host, ports $ctld_port, $slurmd_port)"
ss -ltnH | awk '{print $4}' | grep -E ":($ctld_port|$slurmd_port)\$" | grep -v '^127\.0\.0\.1:' &&
  fail "a Slurm daemon listens beyond loopback"

# --- the sweep -------------------------------------------------------------------------
sweep=(--seeds 4 --seed 5 --no-mcap)
ids=$(HEED_BIN="$heed" HEED_ROOT="$root" "$root/deploy/slurm/submit.sh" 2 "$tmp/out" "${sweep[@]}") ||
  fail "submit.sh failed"
read -r array merge <<<"$ids"
echo "$array $merge" > "$tmp/jobs"
echo "submitted array $array, merge $merge"
# The single-machine sweep of the same seeds, while the cluster runs (outside it).
"$heed" eval safety "${sweep[@]}" --quiet --jobs 1 --out "$tmp/whole" || [ $? = 1 ] || fail "the unsharded sweep failed"
deadline=$((SECONDS + 600))
while squeue -h -j "$array,$merge" 2>/dev/null | grep -q .; do
  [ $SECONDS -lt $deadline ] || { squeue; fail "jobs not done after 10 minutes"; }
  sleep 5
done
state=$(scontrol show job "$merge" | grep -o 'JobState=[A-Z_]*')
[ "$state" = "JobState=COMPLETED" ] || {
  scontrol show job "$array"; cat "$tmp/out"/*.out; tail -20 "$tmp/log/slurmd.err"; fail "merge job: $state"; }
for k in 1 2; do [ -f "$tmp/out/shard-$k/shard.json" ] || fail "no shard $k"; done
python3 - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
def load(d):
    s = json.load(open(f"{tmp}/{d}/summary.json"))
    s.pop("wall_s", None); s.pop("runs_per_minute", None)
    return json.loads(json.dumps(s).replace(f"{tmp}/{d}/", "DIR/"))
whole, merged = load("whole"), load("out/merged")
assert whole["runs"] == 4, whole
if whole != merged:
    for k in sorted(set(whole) | set(merged)):
        if whole.get(k) != merged.get(k): print("differs:", k, whole.get(k), merged.get(k))
    sys.exit("FAIL: the Slurm sweep's merged summary differs from the single-machine one")
print("ok: Slurm sweep merged == single machine:", whole["runs"], "runs,", whole["successes"], "successes,",
      len(whole["failed_runs"]), "failed")
PY
[ $? = 0 ] || exit 1
grep -c '<testcase ' "$tmp/out/merged/junit.xml" | grep -qx 4 || fail "merged junit.xml does not hold 4 testcases"
echo "ok"
