# The shell harness of the tests that start processes (sourced, not run): a work
# directory, the PIDs the test started, and one exit path that ends exactly those
# processes (SIGTERM, then SIGKILL after 5 s), runs the test's own teardown and
# removes the work directory, on success, failure or interrupt alike.
#
#   source "$ROOT/tests/lib/harness.sh"
#   harness_init NAME            WORK=/tmp/heed-NAME.XXXXXX, PIDS=(), the traps
#   harness_teardown CMD...      also run CMD on exit, before WORK is removed
#   PIDS+=($!)                   after starting a background process
#   fail MESSAGE                 print FAIL, the tail of every WORK/*.log, exit 1
#   harness_need_netns NAME      exit 77 (skip) unless ip netns works (root)
# HARNESS_LOG_LINES (default 25) lines of each log are printed on failure.

harness_init() {
  WORK="$(mktemp -d "/tmp/heed-$1.XXXXXX")"
  PIDS=()
  HARNESS_TEARDOWN=()
  trap harness_exit EXIT
  trap 'exit 130' INT TERM
}

harness_teardown() { HARNESS_TEARDOWN+=("$*"); }

harness_stop_pids() {
  local pid alive
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for _ in $(seq 50); do
    alive=0
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  for pid in "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  wait 2>/dev/null
}

harness_exit() {
  harness_stop_pids
  local cmd
  for cmd in "${HARNESS_TEARDOWN[@]}"; do eval "$cmd"; done
  rm -rf "$WORK"
}

fail() {
  echo "FAIL: $*"
  local f
  for f in "$WORK"/*.log; do
    [ -f "$f" ] && { echo "--- $(basename "$f") (last ${HARNESS_LOG_LINES:-25} lines)"; tail -"${HARNESS_LOG_LINES:-25}" "$f"; }
  done
  exit 1
}

harness_need_netns() {
  if [ "$(id -u)" != 0 ] || ! ip netns add "$1" 2>/dev/null; then
    echo "SKIP: ip netns needs root here"; exit 77
  fi
  ip netns del "$1"
}
