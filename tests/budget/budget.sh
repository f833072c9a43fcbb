#!/bin/sh
# budget.sh: instructions per stage on the host (callgrind) and on aarch64
# (qemu-aarch64 with the counting plugin), the tables of
# docs/results/target-budget.md on stdout.
#
#   tests/budget/budget.sh [--host-only | --aarch64-only] [CONFIG_TOML]
#
# CONFIG_TOML: the board file (default bsp/arm64-mc/config.toml, the
# target's). Builds budget_count in build/host-release and build/aarch64 (and
# the plugin there), runs it once per machine (callgrind ~2 min, qemu ~1 min
# on the 2-core VM) and keeps the raw figures in build/budget/{host,aarch64}.
# (BUDGET_OUT=DIR: elsewhere). Counts are deterministic: the same sources
# give the same figures.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
host=1 arm=1
case "${1:-}" in
  --host-only) arm=0; shift ;;
  --aarch64-only) host=0; shift ;;
esac
config=${1:-$root/bsp/arm64-mc/config.toml}
[ -f "$config" ] || { echo "budget.sh: $config: no such config file" >&2; exit 2; }
out=${BUDGET_OUT:-$root/build/budget}
cd "$root"
args=""
if [ $host = 1 ]; then
  command -v valgrind >/dev/null || { echo "budget.sh: valgrind missing (toolchains/bootstrap-debian12.sh)" >&2; exit 1; }
  cmake --preset host-release >/dev/null
  cmake --build build/host-release --target budget_count >/dev/null
  rm -rf "$out/host" && mkdir -p "$out/host"
  valgrind --tool=callgrind --dump-before=aarvis_budget_mark \
    --callgrind-out-file="$out/host/cg" build/host-release/tests/budget/budget_count "$config" \
    > "$out/host/labels" 2> "$out/host/valgrind.log" ||
    { echo "budget.sh: callgrind run failed, see $out/host/valgrind.log" >&2; exit 1; }
  args="$args --host $out/host"
fi
if [ $arm = 1 ]; then
  cmake --preset aarch64 >/dev/null
  cmake --build build/aarch64 --target budget_count insn_count_plugin >/dev/null
  bin=build/aarch64/tests/budget/budget_count
  addr=$(aarch64-linux-gnu-nm "$bin" | awk '$3 == "aarvis_budget_mark" { print "0x" $1 }')
  [ -n "$addr" ] || { echo "budget.sh: no aarvis_budget_mark in $bin" >&2; exit 1; }
  rm -rf "$out/aarch64" && mkdir -p "$out/aarch64"
  qemu-aarch64 -L /usr/aarch64-linux-gnu \
    -plugin "build/aarch64/tests/budget/libinsn_count.so,mark=$addr,out=$out/aarch64/counts" \
    "$bin" "$config" > "$out/aarch64/labels" ||
    { echo "budget.sh: the qemu run failed" >&2; exit 1; }
  args="$args --aarch64 $out/aarch64"
fi
# shellcheck disable=SC2086  # $args is a list of options
python3 "$root/tests/budget/budget_table.py" $args
