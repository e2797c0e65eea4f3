#!/usr/bin/env bash
# Seed campaign: one scenario over a range of seeds, every node in process in
# lock-step. Each seed changes the sensor noise (sensors.seed) and, through
# twin.human.timing_jitter_s / twin.human.speed_jitter, when each human action starts
# and how fast each walk goes. Every run must succeed: its expect block AND the safety
# invariants (every contact within ISO/TS 15066's limits, and none at all outside a
# handover; zero commanded EE speed during a protective stop; joint limits). Prints every seed's outcome and lists the failing seeds.
#   seed_campaign.sh HEED SCENARIO FIRST_SEED LAST_SEED [heed run options...]
# HEED_CAMPAIGN_JITTER_S / HEED_CAMPAIGN_SPEED_JITTER override the amplitudes
# (defaults 0.3 s and 0.1).
set -u
HEED="$1"; SCENARIO="$2"; FIRST="$3"; LAST="$4"; shift 4
JITTER="${HEED_CAMPAIGN_JITTER_S:-0.3}"; SPEED="${HEED_CAMPAIGN_SPEED_JITTER:-0.1}"
failing=()
start=$SECONDS
for seed in $(seq "$FIRST" "$LAST"); do
  log="$(mktemp /tmp/heed-campaign.XXXXXX)"
  t0=$SECONDS
  out="$("$HEED" run "$SCENARIO" --inproc --lockstep --until-done --json --seed "$seed" \
    --set "twin.human.timing_jitter_s=$JITTER" --set "twin.human.speed_jitter=$SPEED" "$@" 2>"$log")"; rc=$?
  line="$(node -e '
const r = JSON.parse(process.argv[1]);
const s = r.safety || {};
const rx = (s.reaction && s.reaction.reactions_s) || [];
console.log((r.success ? "ok  " : "FAIL") + " tasks=" + r.tasks_completed.join(",") + " sim=" + r.duration_s.toFixed(1) +
  "s switches=" + r.task_switches + " contacts=" + r.contacts + " touches_at_rest=" + (r.touches_at_rest ?? 0) + " min_sep=" + (r.min_separation_m ?? "-") +
  " stops=" + (s.stop_demands ?? "-") + " stop_violations=" + (s.stop_violations ?? "-") +
  " limit_violations=" + (s.limit_violations ?? "-") + " reactions=" + JSON.stringify(rx.map(x => +x.toFixed(3))) +
  " contacts_pfl=" + (r.contacts_pfl || []).length + " pfl_max_ratio=" + (r.pfl_max_ratio === null ? "inf" : (r.pfl_max_ratio ?? 0).toFixed(3)) +
  (r.success ? "" : " why=" + r.failure));
// Stricter than the run: the scenario suite allows no touch at all, not even of the
// arm at rest (r.contacts counts both; touches_at_rest the person moving into it).
if (r.success && r.contacts > 0) console.log("FAIL a touch of the arm at rest: " + r.touches_at_rest);
process.exit(r.success && r.contacts === 0 ? 0 : 1);
' "$out" 2>&1)"; ok=$?
  [ $rc -eq 0 ] || ok=1
  echo "seed $seed ($((SECONDS - t0)) s wall, exit $rc): $line"
  if [ $ok -ne 0 ]; then
    failing+=("$seed")
    echo "--- seed $seed: last events"; tail -n 15 "$log"
  fi
  rm -f "$log"
done
echo "$SCENARIO seeds $FIRST..$LAST in $((SECONDS - start)) s wall: $(( LAST - FIRST + 1 - ${#failing[@]} )) passed, ${#failing[@]} failed"
if [ ${#failing[@]} -gt 0 ]; then
  echo "failing seeds: ${failing[*]}"
  echo "reproduce: $HEED run $SCENARIO --inproc --lockstep --until-done --json --seed SEED --set twin.human.timing_jitter_s=$JITTER --set twin.human.speed_jitter=$SPEED $*"
  exit 1
fi
