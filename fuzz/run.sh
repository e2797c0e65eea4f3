#!/usr/bin/env bash
# Builds heed's libFuzzer targets with clang, ASan and UBSan (build dir build-fuzz)
# and runs each for a bounded time, starting from the seed corpus fuzz/corpus/<t>.
#
#   fuzz/run.sh [--time S] [--seed N] [--targets scenario,config,command,mcap] [--build DIR] [--jobs N]
# --time: seconds per target (default 20). --seed: libFuzzer's seed (default 0 =
# random; CI passes 1 so that a run explores the same inputs for the same code). New inputs go to DIR/corpus/<t> (kept
# between runs, never into the source tree); a crash, leak or timeout input goes to
# DIR/crashes/<t>/ and makes the script fail. To keep a crash as a regression test,
# copy it to fuzz/regressions/<t>/ (fuzz_regression_<t> replays it in every build).
# Prints, per target, the executions, the corpus size and the crashes found.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
time_s=20
targets="scenario,config,command,mcap"
build="$ROOT/build-fuzz"
jobs=2
seed=0
while [ $# -gt 0 ]; do
  case "$1" in
    --time) time_s="$2"; shift 2 ;;
    --targets) targets="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "fuzz/run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
command -v clang++ >/dev/null || { echo "fuzz/run.sh: clang++ is missing (deploy/install-deps.sh installs clang)" >&2; exit 1; }
mkdir -p "$build"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S "$ROOT" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$san -fsanitize=fuzzer-no-link" -DCMAKE_CXX_FLAGS="$san -fsanitize=fuzzer-no-link" \
  -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DHEED_FUZZ=ON -DHEED_BUILD_TESTS=OFF -DHEED_BUILD_BENCHMARKS=OFF -DHEED_WERROR=OFF > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
IFS=, read -r -a list <<< "$targets"
ninja -C "$build" -j"$jobs" $(printf 'fuzz_%s ' "${list[@]}")

export HEED_ROOT="$ROOT"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=0
summary=()
for t in "${list[@]}"; do
  corpus="$build/corpus/$t"; crashes="$build/crashes/$t"
  mkdir -p "$corpus" "$crashes"
  log="$build/fuzz-$t.log"
  set +e
  "$build/bin/fuzz_$t" -max_total_time="$time_s" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -dict="$ROOT/fuzz/json.dict" -print_final_stats=1 -seed="$seed" -artifact_prefix="$crashes/" \
    "$corpus" "$ROOT/fuzz/corpus/$t" > "$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)

  n_corpus=$(find "$corpus" -type f | wc -l)
  line="$t: ${execs:-?} execs (${speed:-?}/s) in ${time_s} s, corpus $n_corpus inputs, exit $rc"
  if [ $rc -ne 0 ]; then
    failed=1
    line="$line: FOUND $(ls "$crashes" | tr '\n' ' ')"
    echo "--- $t: the end of $log"; grep -E "ERROR|SUMMARY|==[0-9]+==|#[0-9]+ 0x" "$log" | head -40
  fi
  summary+=("$line")
done
echo "=== fuzz/run.sh: ${time_s} s per target"
printf '%s\n' "${summary[@]}"
exit $failed
