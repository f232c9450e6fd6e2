#!/usr/bin/env bash
# Format and naming checks on what changed since BASE (default: the previous
# commit), run by scripts/test.sh:
#   * clang-format (.clang-format) on the changed lines of C/C++ files
#     (git clang-format: lines nobody touched keep their layout);
#   * clang-tidy's readability-identifier-naming (.clang-tidy: snake_case,
#     members_, kConstants, monogram names such as p_WB and R_WB allowed) on the
#     changed lines of .cpp files, with build/compile_commands.json.
#   bash scripts/lint.sh [BASE]      e.g. BASE=origin/main for a whole branch
# Exits 1 with the findings, 0 when clean; skips (0) what it cannot check.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
base="${1:-HEAD~1}"
if ! git rev-parse --verify -q "$base^{commit}" >/dev/null; then
  echo "[lint] SKIP: no commit '$base' to compare with (shallow clone?)"
  exit 0
fi
status=0
exts="cpp,hpp,h,c"
if command -v git-clang-format >/dev/null 2>&1; then
  out="$(git clang-format --quiet --diff --extensions "$exts" "$base" -- components apps bridge tests examples idl bench 2>&1 || true)"
  if grep -q '^@@' <<<"$out"; then
    echo "[lint] clang-format: changed lines are not formatted (run: git clang-format $base):"
    echo "$out" | head -80
    status=1
  else
    echo "[lint] clang-format: changed lines formatted"
  fi
else
  echo "[lint] SKIP clang-format: git-clang-format not found (Debian clang-format)"
fi
tidy_diff="$(command -v clang-tidy-diff-14.py || command -v clang-tidy-diff || true)"
if [[ -n "$tidy_diff" && -f build/compile_commands.json ]]; then
  out="$(git diff -U0 "$base" -- '*.cpp' | python3 "$tidy_diff" -p1 -path build -quiet \
          -checks='-*,readability-identifier-naming' -j "$(nproc)" 2>&1 || true)"
  if grep -q 'warning:\|error:' <<<"$out"; then
    echo "[lint] clang-tidy naming:"
    grep -A3 'warning:\|error:' <<<"$out" | head -80
    status=1
  else
    echo "[lint] clang-tidy naming: changed lines clean"
  fi
else
  echo "[lint] SKIP clang-tidy: clang-tidy-diff or build/compile_commands.json missing"
fi
exit $status
