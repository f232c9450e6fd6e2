#!/usr/bin/env bash
# Installs the Debian packages swarmsight needs (only the missing ones), then
# configures and builds into build/. Idempotent: a second run only rebuilds.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

mapfile -t pkgs < <(grep -v '^\s*#' scripts/deps.txt | grep -v '^\s*$')
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[setup] installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "[setup] all Debian packages present"
fi

jobs="${SWARMSIGHT_JOBS:-$(nproc)}"
build_type="${SWARMSIGHT_BUILD_TYPE:-Release}"
echo "[setup] configuring (${build_type})"
cmake -S . -B build -DCMAKE_BUILD_TYPE="${build_type}" > /tmp/swarmsight-cmake.log 2>&1 || { cat /tmp/swarmsight-cmake.log; exit 1; }
echo "[setup] building with ${jobs} jobs"
cmake --build build -j "${jobs}"
