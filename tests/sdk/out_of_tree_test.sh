#!/usr/bin/env bash
# The SDK end to end (issue 13): install the build tree into a fresh prefix,
# build examples/out_of_tree_component against that prefix only (not the
# build tree), then run the INSTALLED swarmsight with two real containers:
#   A (drone 7): swarmsight's state_publisher + swarm_monitor (expects drone 42)
#   B (drone 8): the example's beacon (announces drone 42) + swarm_monitor
# and check that samples went both ways: A hears the beacon, the beacon hears A.
# Usage: out_of_tree_test.sh SOURCE_DIR BUILD_DIR DOMAIN
set -euo pipefail
src="$1"; build="$2"; domain="$3"
work="$(mktemp -d /tmp/swarmsight-sdk.XXXXXX)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$work"/*.log; do echo "--- $f"; tail -30 "$f"; done; exit 1; }

echo "[sdk] installing into $work/prefix"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" 2>&1 || fail "cmake --install"
for f in bin/swarmsight lib/libswarmsight_runtime.so lib/libswarmsight_msgs.so lib/swarmsight/libswarmsight_state_publisher.so \
         include/swarmsight/component.hpp include/swarmsight/gen/swarmsight/msgs.hpp lib/cmake/swarmsight/swarmsightConfig.cmake \
         share/swarmsight/idl/swarmsight_msgs/msg/DroneState.idl lib/systemd/system/swarmsight-container@.service; do
  [[ -e "$work/prefix/$f" ]] || fail "not installed: $f"
done

echo "[sdk] building the example against the prefix"
cmake -S "$src/examples/out_of_tree_component" -B "$work/example" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/example-cmake.log" 2>&1 || fail "configure the example"
# The example must not see the build tree: its compile lines name only the prefix.
if grep -q -- "$build" "$work/example/CMakeCache.txt"; then fail "the example's cache refers to the build tree"; fi
cmake --build "$work/example" > "$work/example-build.log" 2>&1 || fail "build the example"
[[ -f "$work/example/libswarmsight_beacon.so" ]] || fail "no libswarmsight_beacon.so"

cat > "$work/a.yaml" <<YAML
container: {log_level: info, leader: "off", status_period_s: 0}
dds: {domain_id: 0, transport: udp, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - component: state_publisher
    params: {source: hover, rate_hz: 20}
  - component: swarm_monitor
    params: {expected_drones: [42]}
YAML
cat > "$work/b.yaml" <<YAML
container: {log_level: info, leader: "off", status_period_s: 0}
dds: {domain_id: 0, transport: udp, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}
components:
  - component: beacon
    params: {rate_hz: 10, as_drone: 42}
  - component: swarm_monitor
    params: {expected_drones: [7]}
YAML
exe="$work/prefix/bin/swarmsight"
# Only the installed tree: no build-tree component folder on the search path.
unset SWARMSIGHT_COMPONENT_PATH
"$exe" container --drone-id 7 --config "$work/a.yaml" --domain "$domain" > "$work/a.log" 2>&1 &
pids+=($!)
SWARMSIGHT_COMPONENT_PATH="$work/example" "$exe" container --drone-id 8 --config "$work/b.yaml" --domain "$domain" \
  > "$work/b.log" 2>&1 &
pids+=($!)

# Wait (with a deadline) for both directions of the exchange.
deadline=$((SECONDS + 40))
until grep -q "hearing drone_42" "$work/a.log" && grep -q "beacon hears drone_7" "$work/b.log"; do
  ((SECONDS < deadline)) || fail "no exchange within 40 s"
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || fail "a container exited early"; done
  sleep 0.2  # polling interval of the condition above
done
for p in "${pids[@]}"; do kill -TERM "$p"; done
for p in "${pids[@]}"; do wait "$p" || fail "container exit code $?"; done
pids=()
grep -q "summary drone_7 swarm_monitor: .*drone_42 [1-9][0-9]* msgs" "$work/a.log" || fail "A's summary lacks drone_42"
grep -q "summary drone_8 beacon: sent [1-9][0-9]* beacons as drone_42; heard drone_7 [1-9]" "$work/b.log" \
  || fail "the beacon's summary lacks drone_7"
grep "summary" "$work/a.log" "$work/b.log"
echo "PASS: the out-of-tree component built against the installed prefix exchanged samples with swarmsight's components"
