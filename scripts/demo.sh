#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the default
# simulated scenario. Extra arguments go to the run.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/setup.sh
echo "[demo] 4-drone swarm on loopback: one container process per drone exchanging states"
exec ./build/bin/swarmsight swarm --config config/containers/heartbeat.yaml --drones 4 --duration 5 "$@"
