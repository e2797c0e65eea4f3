#!/usr/bin/env bash
# `heed run --processes` starts heed-mirror when the run's configuration asks
# for a mirror (twin.mirror.enabled, or --mirror), supervised like the other processes
# and, in lock step, one of the barrier's nodes. A pick-and-place in lock step over
# DDS with a perturbed sim twin (twin.perturbation.level = 1) and the mirror beside
# it: the run succeeds, the launcher started the mirror, and the run report's
# "mirror" block (the TwinDivergence the launcher's observer read) has a window per
# twin.mirror.horizon_s of the run (lock step: every window is delivered reliably)
# with finite, non-zero errors. --mirror with --inproc is refused (exit 2).
#
#   launcher_mirror_test.sh HEED
#
# Its own DDS domain (from the PID); CMake holds RESOURCE_LOCK heed_dds_cell.
set -u
HEED="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
DOMAIN=$((1 + ($$ * 17 + 53) % 230))
echo "DDS domain $DOMAIN"

"$HEED" run pick-and-place --inproc --lockstep --until-done --mirror >"$WORK/inproc.out" 2>"$WORK/inproc.log"
rc=$?
if [ $rc -ne 2 ] || ! grep -q "needs --processes" "$WORK/inproc.log"; then
  echo "FAIL: heed run --inproc --mirror: exit $rc (expected 2, refused)"; cat "$WORK/inproc.log"; exit 1
fi

start=$(date +%s.%N)
# Bounded: a lock-step run that stalls fails here instead of at the ctest timeout.
timeout -s INT 400 "$HEED" run pick-and-place --processes --headless --lockstep --until-done --json --seed 7 \
  --set twin.mirror.enabled=true --set twin.perturbation.level=1 --set transport.domain_id=$DOMAIN \
  >"$WORK/run.json" 2>"$WORK/run.log"
rc=$?
end=$(date +%s.%N)
echo "over DDS with the mirror: exit $rc, $(echo "$end - $start" | bc) s wall"

node - "$WORK/run.json" "$WORK/run.log" <<'EOF'
const fs = require("fs");
const [jsonFile, logFile] = process.argv.slice(2);
const log = fs.readFileSync(logFile, "utf8");
let r = null;
try { r = JSON.parse(fs.readFileSync(jsonFile, "utf8")); } catch (e) {}
const fail = (why) => { console.log("FAIL: " + why); process.exit(1); };
if (!r) fail("no JSON report");
if (!/heed run: started mirror \(pid \d+\)/.test(log)) fail("the launcher did not start heed-mirror");
if (!r.success) fail("the run failed: " + r.failure);
const m = r.mirror;
if (!m) fail("no mirror block in the report");
console.log(`run ${r.duration_s} s simulated; mirror: ${m.windows} windows, joint error mean ` +
  `${m.max_joint_error_rad.mean} rad (max ${m.max_joint_error_rad.max}), EE error mean ` +
  `${m.end_effector_error_m.mean} m (max ${m.end_effector_error_m.max})`);
// One window per 100 ms of the run (twin.mirror.horizon_s); at least half of them,
// so that start-up (the mirror's first state) never matters.
if (!(m.windows >= 0.5 * r.duration_s / 0.1)) fail(`${m.windows} windows for ${r.duration_s} s`);
for (const v of [m.max_joint_error_rad.mean, m.max_joint_error_rad.max, m.end_effector_error_m.mean, m.end_effector_error_m.max])
  if (!Number.isFinite(v)) fail("a divergence figure is not finite");
if (!(m.end_effector_error_m.max > 0)) fail("a perturbed twin with zero end-effector divergence");
if (/did not stop in 3 s/.test(log)) fail("a process had to be killed at the end");
console.log("PASS: heed-mirror ran beside the twin and its divergence reached the launcher");
EOF
ok=$?
if [ $ok -ne 0 ]; then
  echo "--- run (last lines)"; tail -n 40 "$WORK/run.log"
  exit 1
fi
[ $rc -eq 0 ] || { echo "FAIL: exit code $rc"; exit 1; }
exit 0
