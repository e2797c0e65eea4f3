#!/usr/bin/env bash
# The first README command: installs what is missing, builds, starts every heed
# process with the default scenario (pick-and-give) and the dashboard at
# http://127.0.0.1:8080. Ctrl-C stops them all. Extra arguments go to `heed run`.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/deploy/install-deps.sh"
"$ROOT/deploy/build.sh"
exec "${HEED_BUILD_DIR:-$ROOT/build}/bin/heed" run "$@"
