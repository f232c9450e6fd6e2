#!/usr/bin/env bash
# The main job: installs what is missing, builds, and flies the default
# simulated scenario (line4: 4 drones in a line 2 m apart, 1 m/s, ~100 m of
# forest) three times with the same seed — vio (no correction), passive
# (filter, only detections that happen) and active (the full method) — as
# real processes over Fast DDS on loopback (`swarmsight launch`: a simulator
# container and one container per drone, sim time 4x wall time: the highest
# --speed that gives line4 the same results as 1x on this 2-core machine,
# docs/benchmarks.md "The launcher at speed"), then writes report.json,
# rpe.csv, summary.md and PNG plots to out/line4/.
# Extra arguments go to `swarmsight launch` (e.g. --seed 7, --speed 2).
# The same flights in one process, in seconds: swarmsight simulate (README).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
# Only what the flight needs (the executable and the component libraries); the
# test command builds the rest.
bash scripts/setup.sh swarmsight
# --speed 4 unless the caller gives one (the launcher takes it once).
speed=(--speed 4)
for a in "$@"; do [[ "$a" == --speed || "$a" == --speed=* ]] && speed=(); done
./build/bin/swarmsight launch config/scenarios/line4.yaml --mode all --seed 1 "${speed[@]}" --out out/line4 "$@"
echo
cat out/line4/summary.md 2>/dev/null || true
echo
echo "[demo] report: out/line4/report.json, plots: out/line4/rpe.png out/line4/trajectories.png"
