#!/usr/bin/env bash
# The main job: bootstrap if needed, build host-release, then fly the
# simulated light-turbulence approach with the firmware on the host-sim board
# (docs/firmware.md). The scenario is rendered by aarvis-sim into
# build/scenarios/light on the first run. Extra arguments go to aarvis-fw
# (for example --lockstep, --duration 20, --can-in commands.log).
set -euo pipefail
cd "$(dirname "$0")/../.."
./toolchains/bootstrap-debian12.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$(nproc)"
exec ./build/host-release/bsp/host-sim/aarvis-fw --board host-sim --scenario light \
  --config bsp/host-sim/config.toml --can-log build/host-release/aarvis-fw.candump.log "$@"
