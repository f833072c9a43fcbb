#!/usr/bin/env bash
# The whole test suite, as the README's Quick start and CI run it:
#   bootstrap (if packages are missing), then
#   host (Debug + ASan/UBSan): build, every test incl. lint and scenarios,
#   host-release: build, the scenario/end-to-end tests that need speed,
#   aarch64: cross build, unit tests under qemu-aarch64,
#   vm: the hal/linux drivers against Debian's real arm64 kernel drivers
#       (vcan, vivid) in qemu-system-aarch64, and the firmware ground test
#       there (aarvis-fw --board arm64-mc; decoded with the host-release
#       build's aarvis-sim/replay/canmon, so it runs after that stage),
#       and the libcamera backend and aarvis-fw-libcamera against vimc
#       built out of tree from Debian's linux-source (tests/vm, docs/target.md).
# Stops at the first failing stage and exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${AARVIS_JOBS:-$(nproc)}

./toolchains/bootstrap-debian12.sh

stage() { echo; echo "==== $*"; }

stage "host: configure + build (Debug, ASan/UBSan)"
cmake --preset host >/dev/null
cmake --build --preset host -j "$jobs"
stage "host: tests"
ctest --preset host -j "$jobs" --label-exclude "scenario|release-only"

stage "host-release: configure + build"
cmake --preset host-release >/dev/null
cmake --build --preset host-release -j "$jobs"
stage "host-release: scenario and end-to-end tests"
ctest --preset host-release -j "$jobs" --label-regex 'scenario|e2e|release-only' --no-tests=ignore

stage "aarch64: configure + cross build"
cmake --preset aarch64 >/dev/null
cmake --build --preset aarch64 -j "$jobs"
stage "aarch64: unit tests under qemu-aarch64"
ctest --preset aarch64 -j "$jobs"
stage "vm: drivers and the firmware ground test in an emulated aarch64 computer (Debian kernel, vcan, vivid, vimc)"
ctest --test-dir build/aarch64 -L vm --output-on-failure

echo
echo "all test stages passed"
