#!/usr/bin/env bash
# Runs every scenario given (default scenarios/*.json) in one process, in lock step,
# until it ends: a JUnit report and an MCAP log per scenario in results/. The MCAP of
# a passing run is deleted, so that what CI keeps are the logs of the failed runs.
# Exit 1 if any run failed. Used by the example CI workflows in this directory.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
HEED="${HEED_BIN:-$ROOT/build/bin/heed}"
RESULTS="${HEED_RESULTS:-results}"
mkdir -p "$RESULTS"
if [ $# -eq 0 ]; then set -- "$ROOT"/scenarios/*.json; fi
failed=()
for file in "$@"; do
  name="$(basename "$file" .json)"
  echo "::group::heed run $name"
  if "$HEED" run "$file" --inproc --lockstep --until-done \
      --junit "$RESULTS/$name.xml" --record "$RESULTS/$name.mcap"; then
    rm -f "$RESULTS/$name.mcap"
  else
    failed+=("$name")
  fi
  echo "::endgroup::"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "failed scenarios: ${failed[*]} (their MCAP logs are in $RESULTS/)" >&2
  exit 1
fi
echo "all ${#@} scenarios passed"
