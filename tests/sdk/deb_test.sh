#!/usr/bin/env bash
# The .deb (issue 13): `cpack -G DEB` in the build folder, then the package
# unpacked into a throw-away root (dpkg -x: nothing is installed on the host)
# and its /usr/bin/swarmsight run from there. Its Depends must name the Debian
# runtime libraries the binaries link, which the host has installed.
# Usage: deb_test.sh BUILD_DIR
set -euo pipefail
build="$1"
command -v dpkg-deb >/dev/null || { echo "SKIP: dpkg-deb not found"; exit 77; }
work="$(mktemp -d /tmp/swarmsight-deb.XXXXXX)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; tail -40 "$work/cpack.log" 2>/dev/null || true; exit 1; }

echo "[deb] cpack -G DEB"
(cd "$build" && cpack -G DEB -B "$work/out" > "$work/cpack.log" 2>&1) || fail "cpack"
deb="$(ls "$work"/out/swarmsight_*.deb 2>/dev/null | head -1)"
[[ -n "$deb" ]] || fail "no swarmsight_*.deb"
dpkg-deb -I "$deb" > "$work/info.txt"
cat "$work/info.txt"
depends="$(sed -n 's/^ Depends: //p' "$work/info.txt")"
for lib in libfastrtps libfastcdr libyaml-cpp libspdlog libopencv-core liboctomap; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib: $depends"
done

root="$work/root"
dpkg -x "$deb" "$root"
exe="$root/usr/bin/swarmsight"
[[ -x "$exe" ]] || fail "no /usr/bin/swarmsight in the package"
[[ -f "$root/usr/lib/systemd/system/swarmsight-container@.service" || -f "$root/lib/systemd/system/swarmsight-container@.service" ]] \
  || fail "no systemd unit in the package"
# RPATH $ORIGIN/../lib: the package's own libraries, the host's Debian ones.
"$exe" --help > "$work/help.txt" || fail "swarmsight --help"
grep -q "container" "$work/help.txt" || fail "--help lists no container subcommand"
# The components load from the unpacked root (found next to the executable).
cfg="$root/usr/share/swarmsight/config/containers/heartbeat.yaml"
[[ -f "$cfg" ]] || fail "no config examples in the package"
"$exe" container --drone-id 1 --config "$cfg" --domain 226 --list-ports --duration 0.5 > "$work/ports.txt" 2>&1 \
  || { cat "$work/ports.txt"; fail "swarmsight container from the package"; }
grep -q "state_publisher -> /swarm/states" "$work/ports.txt" || { cat "$work/ports.txt"; fail "no state_publisher port"; }
ldd "$root/usr/lib/swarmsight/libswarmsight_state_publisher.so" | grep "libswarmsight_runtime.so" | grep -q "$root/usr/lib/" \
  || { ldd "$root/usr/lib/swarmsight/libswarmsight_state_publisher.so"; fail "a component does not resolve the packaged runtime"; }
echo "PASS: $(basename "$deb") unpacks into a throw-away root and runs swarmsight from it"
