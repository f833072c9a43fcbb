#!/usr/bin/env bash
# The main job: bootstrap if needed, build host-release, then fly the
# simulated light-turbulence approach with the firmware on the host-sim board.
# Extra arguments go to aarvis-fw.
set -euo pipefail
cd "$(dirname "$0")/../.."
./toolchains/bootstrap-debian12.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$(nproc)"
exec ./build/host-release/firmware/aarvis-fw --board host-sim --scenario light "$@"
