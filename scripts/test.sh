#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole default test suite
# (ctest; the long `stress` and `soak` labels are excluded: run them with
#   ctest --test-dir build -L stress   (or -L soak, 30 minutes)
# ), then the sanitizer set meant for CI (docs/reliability.md, "Sanitizers"):
# ASan + UBSan of the pure libraries, their unit tests and the fuzz corpus
# replays (build-asan/), TSan of the pure election / filter / fusion /
# executor tests (build-tsan-pure/) and TSan of the runtime's threaded core
# with DDS (build-tsan-runtime/): `scripts/sanitize.sh ci`, about 20 minutes
# on 2 idle cores. SWARMSIGHT_SANITIZE_CI=0 skips it; the full ASan and TSan
# runs (every multi-process test) are `scripts/sanitize.sh all`.
# Extra arguments go to the first ctest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/setup.sh
status=0
# Format and naming of what the last commit changed (scripts/lint.sh BASE for more).
bash scripts/lint.sh || status=$?
jobs="${SWARMSIGHT_JOBS:-$(nproc)}"
ctest --test-dir build --output-on-failure -j "${jobs}" -LE "stress|soak" --timeout 600 "$@" || status=$?
# Tests clean up after themselves; remove anything a crashed test left behind.
./build/bin/swarmsight clean-shm >/dev/null 2>&1 || true
if [[ "${SWARMSIGHT_SANITIZE_CI:-1}" != 0 ]]; then
  bash scripts/sanitize.sh ci || status=1
fi
exit $status
