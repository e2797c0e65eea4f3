#!/usr/bin/env bash
# Installs every Debian package heed needs to build, test and run.
# Idempotent: on a machine that already has everything it only runs dpkg-query
# and returns in about a second. Runs apt-get only for what is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libbullet-dev
  cyclonedds-dev cyclonedds-tools libcycloneddsidl0
  liburdfdom-dev liburdfdom-headers-dev
  libfcl-dev libccd-dev
  libompl-dev libboost-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev libboost-program-options-dev libode-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev fonts-dejavu-core libmd4c-html0-dev libmd4c-dev
  zlib1g-dev liblz4-dev libzstd-dev zstd
  iproute2 tcpdump nftables
  libxml2-utils
  slurm-wlm munge
  libddsc0debian openssl clang libclang-rt-14-dev
  chromium
)

missing=()
# Node.js: any install that provides node and npm will do (Debian's or NodeSource's).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then missing+=(nodejs npm); fi
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "heed: installing ${#missing[@]} missing package(s): ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  # Packages with daemons (munge, slurmctld, slurmd) must not start them at install:
  # the tests start their own, on a configuration of their own. invoke-rc.d asks
  # policy-rc.d, and exit code 101 means "action forbidden" (a policy-rc.d already
  # there, e.g. Docker's, is kept).
  policy=/usr/sbin/policy-rc.d
  made_policy=0
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null
    $SUDO chmod 755 "$policy"
    made_policy=1
  fi
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" || { ((made_policy)) && $SUDO rm -f "$policy"; exit 1; }
  if ((made_policy)); then $SUDO rm -f "$policy"; fi
else
  echo "heed: all Debian packages present"
fi

# Front-end packages (three.js, uPlot, playwright-core) are installed by npm from
# web/package.json, pinned in its lock file.
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -f "$HERE/web/package.json" ]; then
  if [ ! -d "$HERE/web/node_modules" ] || [ "$HERE/web/package-lock.json" -nt "$HERE/web/node_modules/.package-lock.json" ]; then
    echo "heed: installing npm packages for web/"
    (cd "$HERE/web" && npm ci --no-audit --no-fund --loglevel=error 2>/dev/null || npm install --no-audit --no-fund --loglevel=error)
  fi
fi
