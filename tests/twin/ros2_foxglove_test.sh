#!/usr/bin/env bash
# heed's ROS 2 bytes against an independent serialiser, over real DDS (loopback):
#  1. heed_ros2_tool publishes a JointState and a TFMessage through heed's bridge
#     (heed::ros2); ros2_probe (plain Cyclone C) captures the serialized bytes as they
#     arrive; Foxglove's @foxglove/rosmsg2-serialization, with the ROS 2 Humble
#     definitions of @foxglove/rosmsg-msgs-common, decodes them field for field.
#  2. Foxglove serialises a JointState (shuffled joints, an extra one, empty
#     velocity); ros2_probe publishes those bytes unchanged on rt/joint_states; heed's
#     reader (heed_ros2_tool read) takes it, and its reading is checked.
#
#   ros2_foxglove_test.sh HEED_ROS2_TOOL ROS2_PROBE
set -u
ROOT="${HEED_ROOT:?}"
TOOL="$1"
PROBE="$2"
source "$ROOT/tests/lib/harness.sh"
harness_init ros2-foxglove
XML="$ROOT/deploy/dds/loopback.xml"
MJS="$ROOT/tests/twin/ros2_cdr.mjs"
DOMAIN=$((1 + ($$ * 19 + 71) % 230))
echo "DDS domain $DOMAIN"
export HEED_WEB_DIR="$ROOT/web"
[ -d "$ROOT/web/node_modules/@foxglove/rosmsg2-serialization" ] || fail "web/node_modules lacks @foxglove/rosmsg2-serialization (npm ci in web/)"

"$TOOL" write "$DOMAIN" 30 "$WORK/expected.json" >"$WORK/write.log" 2>&1 &
writer=$!
PIDS+=($writer)
"$PROBE" capture "$DOMAIN" "$XML" "$WORK" 20 >"$WORK/capture.log" 2>&1 || fail "the probe captured nothing from heed"
# Only the replayed bytes on rt/joint_states from here on.
kill -TERM $writer 2>/dev/null; wait $writer 2>/dev/null
node "$MJS" decode "$WORK" "$WORK/expected.json" || fail "Foxglove's reading of heed's bytes"

node "$MJS" encode "$WORK/expected.json" "$WORK/foxglove.cdr" "$WORK/foxglove.json" $(( $$ % 1000 )) || fail "encode"
"$TOOL" read "$DOMAIN" 15 >"$WORK/read.jsonl" 2>"$WORK/read.log" &
reader=$!
PIDS+=($reader)
"$PROBE" replay "$DOMAIN" "$XML" "$WORK/foxglove.cdr" 50 100 >"$WORK/replay.log" 2>&1 || fail "the probe could not replay Foxglove's bytes"
kill -TERM $reader 2>/dev/null; wait $reader 2>/dev/null
node "$MJS" check "$WORK/read.jsonl" "$WORK/foxglove.json" || fail "heed's reading of Foxglove's bytes"
echo "PASS"
