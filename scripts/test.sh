#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole default test suite
# (ctest; the long `stress` and `soak` labels are excluded: run them with
#   ctest --test-dir build -L stress   (or -L soak, 30 minutes)
# ). SWARMSIGHT_SANITIZE_CI=1 adds the sanitizer subset meant for CI
# (docs/reliability.md, "Fuzzing and sanitizers"): ASan + UBSan of the pure
# libraries, their unit tests and the fuzz corpus replays, in build-asan/
# (scripts/sanitize.sh asan-pure). The one failure seen there was a stale
# object, not a sanitizer finding (docs/reliability.md); the stage stays
# opt-in until its time on CI's 2 cores is measured. The full ASan and TSan
# runs are `scripts/sanitize.sh all`.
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
if [[ "${SWARMSIGHT_SANITIZE_CI:-0}" != 0 ]]; then
  bash scripts/sanitize.sh asan-pure || status=1
fi
exit $status
