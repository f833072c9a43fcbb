#!/usr/bin/env bash
# Installs, from Debian 12's archive only, everything aarvis needs to build and
# test: host compiler and tools, Eigen, CppUTest (amd64 and arm64), the aarch64
# cross compiler, qemu-user, toml++ (config) and libyaml (calibration), lint tools.
# Idempotent: it installs only what is missing, so a rerun takes seconds.
set -euo pipefail

host_pkgs=(
  build-essential cmake ninja-build pkg-config file
  libeigen3-dev libcpputest-dev
  libtomlplusplus-dev libyaml-dev
  g++-aarch64-linux-gnu qemu-user
  clang-tidy cppcheck clang-format
  qemu-system-arm kmod cpio
  gnuplot-nox
  clang libclang-rt-14-dev valgrind python3
  libcamera-dev
  lintian  # checks the .deb packages (cmake/AarvisPackaging.cmake, tests: label package)
  rt-tests  # cyclictest: the platform wake-up latency beside the real-time run (bsp/host-sim/realtime_figures.sh)
  libopencv-dev  # benchmarks only (bench_tracker_vs_opencv, bench_detector_vs_opencv); never linked into algo/firmware
)
arm64_pkgs=(libcpputest-dev:arm64 libyaml-dev:arm64)
# node + npm run the third-party DBC check (tests/dbc). Debian's nodejs/npm
# only if no node is installed yet (a NodeSource nodejs bundles npm and
# conflicts with Debian's npm package).
if ! command -v npm >/dev/null 2>&1; then
  host_pkgs+=(nodejs npm)
fi

if [ "$(id -u)" -ne 0 ]; then sudo_cmd=sudo; else sudo_cmd=; fi

missing=()
for p in "${host_pkgs[@]}" "${arm64_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "bootstrap: all packages present"
  exit 0
fi

echo "bootstrap: installing ${missing[*]}"
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $sudo_cmd dpkg --add-architecture arm64
fi
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update -qq
$sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "bootstrap: done"
