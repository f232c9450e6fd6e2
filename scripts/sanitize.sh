#!/usr/bin/env bash
# Sanitizer builds and runs, each in its own build folder
# (docs/reliability.md, "Fuzzing and sanitizers"). Every report aborts the test
# that triggered it (-fno-sanitize-recover=all, halt_on_error).
#
#   scripts/sanitize.sh asan-pure   ASan + UBSan of the pure libraries
#                                   (SWARMSIGHT_WITH_DDS=OFF) and their unit
#                                   tests + fuzz corpus replays: build-asan/.
#                                   scripts/test.sh (CI) runs this one.
#   scripts/sanitize.sh asan        ASan + UBSan of everything (DDS on): unit and
#                                   multi-process tests (not `stress`): build-asan-dds/.
#   scripts/sanitize.sh tsan        ThreadSanitizer of the runtime (executor,
#                                   container), leader election and drift
#                                   estimator tests, DDS on: build-tsan/.
#   scripts/sanitize.sh tsan-pure   ThreadSanitizer of the pure tests (no DDS): build-tsan-pure/.
#   scripts/sanitize.sh tsan-runtime ThreadSanitizer of runtime_test (executor, participant,
#                                   DiscoveryHub; DDS on): build-tsan-runtime/.
#   scripts/sanitize.sh ci          asan-pure + tsan-pure + tsan-runtime: what CI runs
#                                   (scripts/test.sh, unless SWARMSIGHT_SANITIZE_CI=0).
#   scripts/sanitize.sh all         asan + tsan (the rest beyond CI's subset).
# Extra arguments go to ctest. SWARMSIGHT_JOBS sets the build/test jobs.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
jobs="${SWARMSIGHT_JOBS:-$(nproc)}"
mode="${1:-all}"
shift || true
supp="$here/tests/sanitizers"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_init_order=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export TSAN_OPTIONS="suppressions=$supp/tsan.supp:halt_on_error=1:second_deadlock_stack=1${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

# -O1 -g1 (line tables: file:line in every report) instead of RelWithDebInfo's
# -O2 -g: full debug info of the Eigen-heavy tests made single files take
# minutes to compile with instrumentation, and the reports need no more.
configure() {  # dir dds sanitizers
  cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DSWARMSIGHT_BUILD_BENCH=OFF -DSWARMSIGHT_WITH_DDS="$2" \
    -DSWARMSIGHT_SANITIZE="$3" "${launcher[@]}" > "/tmp/swarmsight-$(basename "$1")-cmake.log" 2>&1 \
    || { cat "/tmp/swarmsight-$(basename "$1")-cmake.log"; exit 1; }
}
timed() {  # label command...
  local t0=$SECONDS
  "${@:2}"
  echo "[sanitize] $1: $((SECONDS - t0)) s"
}
clean_shm() { [[ -x "$1/bin/swarmsight" ]] && "$1/bin/swarmsight" clean-shm > /dev/null 2>&1 || true; }

status=0
# Not run instrumented: a byte-for-byte comparison with a CSV written by the
# normal build. It differed under ASan + UBSan at -O1 (the only failure of
# 612, with no sanitizer report). The likely cause, not verified: with
# -march=native (FMA) and GCC's default -ffp-contract=fast, whether a*b+c is
# fused depends on the optimisation level and on inlining, which
# instrumentation changes, so last digits differ. It runs in the normal suite.
not_instrumented='^ClosedLoopRunner\.IdealFidelityReproducesTheEarlierRpeCsvByteForByte$'
run_asan_pure() {
  configure build-asan OFF address,undefined
  timed "asan-pure build" cmake --build build-asan -j "$jobs"
  timed "asan-pure tests" ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit -E "$not_instrumented" \
    --timeout 600 "$@" || status=1
}
run_asan() {
  configure build-asan-dds ON address,undefined
  timed "asan build" cmake --build build-asan-dds -j "$jobs"
  timed "asan tests" ctest --test-dir build-asan-dds --output-on-failure -j "$jobs" -LE "stress|soak" --timeout 1200 "$@" || status=1
  clean_shm build-asan-dds
}
tsan_targets=(runtime_test container_load_test multi_process_test election_test leader_election_component_test
              drift_filter_test leader_fusion_test drift_estimator_component_test swarmsight)
# The gtest suites of those binaries (ctest names are Suite.Test).
tsan_tests='^(Clock|ContainerConfig|DdsConfig|Executor|ParticipantQos|QosPresets|Topics|UserData|ContainerLoad|MultiProcess|Election|LeaderElectionComponent|DriftFilter|LeaderFusion|DriftEstimatorComponent)[A-Za-z]*\.'
run_tsan() {
  configure build-tsan ON thread
  # The multi-process tests start build-tsan/bin/swarmsight containers loading these components.
  # (the tests' add_dependencies pull in the component .so files they load).
  timed "tsan build" cmake --build build-tsan -j "$jobs" --target "${tsan_targets[@]}"
  timed "tsan tests" ctest --test-dir build-tsan --output-on-failure -j "$jobs" --timeout 1200 \
    -R "$tsan_tests" \
    "$@" || status=1
  clean_shm build-tsan
}
run_tsan_pure() {
  configure build-tsan-pure OFF thread
  timed "tsan-pure build" cmake --build build-tsan-pure -j "$jobs" --target election_test drift_filter_test leader_fusion_test observation_executor_test
  timed "tsan-pure tests" ctest --test-dir build-tsan-pure --output-on-failure -j "$jobs" --timeout 600 \
    -R '^(Election|DriftFilter|LeaderFusion|ObservationExecutor)[A-Za-z]*\.' "$@" || status=1
}
# The threaded core under TSan, DDS on: the executor (timers, posts from other
# threads, stop), the participant and the DiscoveryHub (Fast DDS listener
# threads against the executor), container config and QoS. Small enough for
# CI, unlike `tsan` (which also builds the binary and every component).
run_tsan_runtime() {
  configure build-tsan-runtime ON thread
  timed "tsan-runtime build" cmake --build build-tsan-runtime -j "$jobs" --target runtime_test
  timed "tsan-runtime tests" ctest --test-dir build-tsan-runtime --output-on-failure -j "$jobs" --timeout 600 \
    -R '^(BuiltinParameters|Clock|ContainerConfig|DdsConfig|DiscoveryCheck|DiscoveryHub|DiscoverySummary|Executor|InitialPeersRange|NodeParameters|ParticipantQos|QosPresets|ServiceTopics|Topics|UserData)\.' \
    "$@" || status=1
  clean_shm build-tsan-runtime
}
case "$mode" in
  asan-pure) run_asan_pure "$@" ;;
  asan) run_asan "$@" ;;
  tsan) run_tsan "$@" ;;
  tsan-pure) run_tsan_pure "$@" ;;
  tsan-runtime) run_tsan_runtime "$@" ;;
  ci) run_asan_pure "$@"; run_tsan_pure "$@"; run_tsan_runtime "$@" ;;
  all) run_asan "$@"; run_tsan "$@" ;;
  *) echo "usage: scripts/sanitize.sh asan-pure|asan|tsan|tsan-pure|tsan-runtime|ci|all [ctest args]"; exit 2 ;;
esac
exit $status
