#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole default test suite
# (ctest; the long `stress` label is excluded: run it with
#   ctest --test-dir build -L stress
# ). Extra arguments go to ctest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/setup.sh
status=0
# Format and naming of what the last commit changed (scripts/lint.sh BASE for more).
bash scripts/lint.sh || status=$?
jobs="${SWARMSIGHT_JOBS:-$(nproc)}"
ctest --test-dir build --output-on-failure -j "${jobs}" -LE stress --timeout 600 "$@" || status=$?
# Tests clean up after themselves; remove anything a crashed test left behind.
./build/bin/swarmsight clean-shm >/dev/null 2>&1 || true
exit $status
