#!/usr/bin/env bash
# Installs the Debian packages swarmsight needs (only the missing ones), then
# configures and builds into build/. Idempotent: a second run only rebuilds.
#   bash scripts/setup.sh              everything (tests, benchmarks)
#   bash scripts/setup.sh swarmsight   only the executable and the component
#                                      libraries a flight needs (the demo)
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
launcher=()
# A compiler cache makes rebuilds after a pull or a branch switch cheap; used
# when present (Debian's ccache is in deps.txt).
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
echo "[setup] configuring (${build_type})"
log="$(mktemp /tmp/swarmsight-cmake.XXXXXX.log)"
cmake -S . -B build -DCMAKE_BUILD_TYPE="${build_type}" "${launcher[@]}" > "$log" 2>&1 || { cat "$log"; exit 1; }
rm -f "$log"
targets=()
for t in "$@"; do targets+=(--target "$t"); done
echo "[setup] building ${*:-everything} with ${jobs} jobs"
cmake --build build -j "${jobs}" "${targets[@]}"
