#!/usr/bin/env bash
# The second README command: installs what is missing, builds everything with
# warnings as errors, and runs the whole test suite (unit, property, integration,
# multi-process and browser tests, and the short form of the campaigns).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh" -DHEED_WERROR=ON -DHEED_BUILD_TESTS=ON -DHEED_BUILD_BENCHMARKS=ON
BUILD="${HEED_BUILD_DIR:-$ROOT/build}"
cd "$BUILD"
# Tests that start processes or servers use ports and DDS domains chosen per test,
# so two may run at once on this 2-core machine.
ctest --output-on-failure -j2 --timeout 600 "$@"

# Fuzzing (fuzz/README.md): a second, clang + ASan + UBSan build of only the fuzzed
# sources (heed::core and the four parsers: a few minutes cold, about one warm), then
# each libFuzzer target for HEED_FUZZ_SECONDS (default 10; 0 turns it off) with a
# fixed seed. A crash fails the run. The saved crashes and the seed corpora are
# replayed by the fuzz_regression_* tests above in every run.
HEED_FUZZ_SECONDS="${HEED_FUZZ_SECONDS-10}"
if [ -n "${HEED_FUZZ_SECONDS}" ] && [ "${HEED_FUZZ_SECONDS}" != 0 ]; then
  "$ROOT/fuzz/run.sh" --time "$HEED_FUZZ_SECONDS" --seed 1
fi
