#!/usr/bin/env bash
# Runs a libFuzzer campaign on one harness of tests/fuzz (or on every harness
# in turn), then merges what it found into the committed, minimised corpus
# tests/fuzz/corpus/<harness>/ (commit it; ctest replays it as
# fuzz_corpus_<harness>). Docs: docs/reliability.md, "Fuzzing and sanitizers".
#
#   scripts/fuzz.sh                       list the harnesses
#   scripts/fuzz.sh <harness> [seconds]   one campaign (default 600 s)
#   scripts/fuzz.sh all [seconds]         every harness, one after the other
#
# Needs clang and libFuzzer (Debian: clang-14, libclang-rt-14-dev). Builds
# into build-fuzz/ (SWARMSIGHT_FUZZ=ON: ASan + UBSan + coverage). A crash
# stops the campaign and leaves its input in build-fuzz/fuzz/artifacts/<harness>/;
# reproduce with build-fuzz/fuzz/fuzz_<harness> <file>, and once fixed copy the
# file into tests/fuzz/corpus/<harness>/ so the replay keeps it fixed.
# Environment: FUZZ_JOBS (build jobs, default 2), FUZZ_ARGS (extra libFuzzer flags),
# FUZZ_CORPUS_KIB (size cap of the committed corpus, default 512).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
harnesses=(replay_trace scenario_yaml container_yaml cloud_decode image_view bag_reader
           leader_fusion filter_snapshot observation_task yaw_command)
if (($# == 0)); then
  echo "usage: scripts/fuzz.sh <harness>|all [seconds]"
  printf '  %s\n' "${harnesses[@]}"
  exit 0
fi
target="$1"
seconds="${2:-600}"
build=build-fuzz
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DSWARMSIGHT_FUZZ=ON -DSWARMSIGHT_BUILD_TESTS=OFF -DSWARMSIGHT_BUILD_BENCH=OFF > /tmp/swarmsight-fuzz-cmake.log 2>&1 \
    || { cat /tmp/swarmsight-fuzz-cmake.log; exit 1; }
fi

run_one() {
  local h="$1"
  local exe="$build/fuzz/fuzz_$h"
  cmake --build "$build" -j "${FUZZ_JOBS:-2}" --target "fuzz_$h" > "/tmp/swarmsight-fuzz-build-$h.log" 2>&1 \
    || { tail -30 "/tmp/swarmsight-fuzz-build-$h.log"; return 1; }
  local corpus="tests/fuzz/corpus/$h" seeds="tests/fuzz/seeds/$h"
  local work="$build/fuzz/work/$h" art="$build/fuzz/artifacts/$h"
  mkdir -p "$corpus" "$work" "$art"
  local dirs=("$work" "$corpus")
  [[ -d "$seeds" ]] && dirs+=("$seeds")
  echo "[fuzz] $h for ${seconds} s (log $build/fuzz/$h.log)"
  local rc=0
  # ASan's leak check stays on: a leak on bad input is a finding too.
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
    -artifact_prefix="$art/" ${FUZZ_ARGS:-} "${dirs[@]}" > "$build/fuzz/$h.log" 2>&1 || rc=$?
  grep -E "^(#[0-9]+ *DONE|stat::number_of_executed_units|stat::peak_rss_mb)" "$build/fuzz/$h.log" || true
  if ((rc != 0)); then
    echo "[fuzz] $h FOUND A CRASH (exit $rc): see $build/fuzz/$h.log and $art/"
    grep -m3 -E "ERROR|SUMMARY|Test unit written" "$build/fuzz/$h.log" || true
    return $rc
  fi
  # Minimise into the committed corpus: the smallest set with the same coverage.
  local merged="$build/fuzz/merged/$h"
  rm -rf "$merged"
  mkdir -p "$merged"
  "$exe" -merge=1 -timeout=10 -rss_limit_mb=2048 "$merged" "$corpus" "$work" > "$build/fuzz/$h.merge.log" 2>&1
  # Keep the committed corpus small (FUZZ_CORPUS_KIB, default 512): the
  # smallest inputs first, up to the cap; the campaign's full corpus stays in
  # $work for the next run.
  local cap=$(( ${FUZZ_CORPUS_KIB:-512} * 1024 )) total=0
  rm -rf "$corpus"
  mkdir -p "$corpus"
  while read -r sz f; do
    (( total + sz > cap )) && break
    total=$((total + sz))
    cp "$f" "$corpus/"
  done < <(find "$merged" -type f -printf '%s %p\n' | sort -n)
  echo "[fuzz] $h: corpus $(ls "$corpus" | wc -l) files, $(du -sk --apparent-size "$corpus" | cut -f1) KiB"
}

if [[ "$target" == all ]]; then
  status=0
  for h in "${harnesses[@]}"; do run_one "$h" || status=1; done
  exit $status
fi
printf '%s\n' "${harnesses[@]}" | grep -qx "$target" || { echo "unknown harness '$target'"; exit 2; }
run_one "$target"
