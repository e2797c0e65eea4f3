#!/usr/bin/env bash
# heed eval mirror, short form: two perturbation levels (0 and 1) of the
# first 5 simulated seconds of pick-and-give, in process and in lock step, each with
# a mirror twin beside the sim twin. The report (mirror.md, mirror.csv,
# divergence.csv) is written, its numbers are finite, every window of both levels is
# there, and the perturbed run diverges more than the unperturbed one (joint and
# end-effector error, measured values).
set -u
HEED="$1"
out="$(mktemp -d /tmp/heed-eval-mirror.XXXXXX)"
fail() { echo "FAIL: $*"; echo "--- stderr"; cat "$out/stderr.log" 2>/dev/null; rm -rf "$out"; exit 1; }
"$HEED" eval mirror --levels 0,1 --duration 5 --out "$out" >"$out/stdout.md" 2>"$out/stderr.log"; rc=$?
[ $rc -eq 0 ] || fail "exit code $rc"
for f in mirror.md mirror.csv divergence.csv; do [ -s "$out/$f" ] || fail "$f missing"; done
grep -q "| level | masses" "$out/mirror.md" || fail "mirror.md has no table"
node -e '
const fs = require("fs");
const rows = (f) => { const [h, ...r] = fs.readFileSync(f, "utf8").trim().split("\n"); const k = h.split(",");
  return r.map(l => Object.fromEntries(l.split(",").map((v, i) => [k[i], Number(v)]))); };
const table = rows(process.argv[1] + "/mirror.csv"), windows = rows(process.argv[1] + "/divergence.csv");
const problems = [];
if (table.length !== 2) problems.push(table.length + " levels, expected 2");
for (const r of table) for (const [k, v] of Object.entries(r)) if (!Number.isFinite(v)) problems.push("level " + r.level + ": " + k + " = " + v);
for (const r of table) if (!(r.windows >= 40)) problems.push("level " + r.level + ": " + r.windows + " windows in 5 s");
if (windows.length !== table.reduce((s, r) => s + r.windows, 0)) problems.push("divergence.csv rows do not match the windows");
const [a, b] = table;
if (table.length === 2) {
  if (!(b.joint_mean_rad > a.joint_mean_rad)) problems.push("joint error: level 1 " + b.joint_mean_rad + " <= level 0 " + a.joint_mean_rad);
  if (!(b.ee_mean_m > a.ee_mean_m)) problems.push("EE error: level 1 " + b.ee_mean_m + " <= level 0 " + a.ee_mean_m);
}
if (problems.length) { console.log(problems.join("\n")); process.exit(1); }
for (const r of table) console.log("level", r.level, "windows", r.windows, "joint mean", (r.joint_mean_rad * 1e3).toFixed(4), "mrad, EE mean", (r.ee_mean_m * 1e3).toFixed(4), "mm, separation error mean", (r.separation_mean_m * 1e3).toFixed(4), "mm");
' "$out" || fail "report"
rm -rf "$out"
echo "1 passed, 0 failed"
