#!/usr/bin/env bash
# Configures (once) and builds heed into build/ with ccache. Extra arguments go to
# CMake's configure step, e.g. deploy/build.sh -DHEED_WERROR=ON.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${HEED_BUILD_DIR:-$ROOT/build}"
JOBS="${HEED_JOBS:-2}"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/heed-ccache}"
# Paths relative to the checkout, and the working directory left out of the hash, so
# a fresh clone elsewhere (CI) reuses what an earlier build compiled.
export CCACHE_BASEDIR="$ROOT"
export CCACHE_NOHASHDIR=1
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-5G}"
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)
if [ ! -f "$BUILD/CMakeCache.txt" ] || [ $# -gt 0 ]; then
  cmake -S "$ROOT" -B "$BUILD" "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
fi
cmake --build "$BUILD" -j "$JOBS"
