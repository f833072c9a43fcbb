#!/usr/bin/env bash
# The flight recorder's cost on the loop (issue 20, "Numbers to report"):
# in one invocation, flies the light scenario on host-sim in real time
# twice, recorder off then on (full mode, then roi mode with --roi), and
# prints the cycle-time p50/p99/max of each side by side, with the records
# written and dropped and the bytes per second on disk. A benchmark that
# prints, not a test. The machine is shared: the figures say how loaded it
# was (loadavg), run it on an idle machine for the acceptance figure.
#
#   bsp/host-sim/recorder_figures.sh [BUILD_DIR] [SECONDS]   (default build/host-release, 20)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/host-release}
duration=${2:-20}
fw=$build/bsp/host-sim/aarvis-fw
sim=$build/tests/sim/scene/aarvis-sim
if [ ! -x "$fw" ] || [ ! -x "$sim" ]; then
  echo "recorder_figures: build $fw and $sim first (cmake --build $build --target aarvis-fw aarvis-sim)" >&2
  exit 2
fi
scen=build/scenarios/light-$((duration + 1))s
if [ ! -f "$scen/frames/000000.pgm" ] || ! grep -q '^frames: ' "$scen/scenario.txt" 2>/dev/null; then
  echo "recorder_figures: rendering $scen (light, 60 Hz, $((duration + 1)) s)"
  rm -rf "$scen"
  "$sim" light --out "$scen" --rate 60 --duration $((duration + 1)) >/dev/null 2>&1 ||
    { echo "recorder_figures: aarvis-sim failed" >&2; exit 1; }
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

one() { # one NAME ENABLED MODE: a real-time run; prints NAME p50 p99 max written dropped bytes cycles
  local name=$1 cfg=$work/$1.toml
  sed -e "s|^enabled = false                 # start/stop.*|enabled = $2|" \
      -e "s|^dir = \"{scenario}/recordings\".*|dir = \"$work/rec-$1\"|" \
      -e "s|^mode = \"full\".*|mode = \"$3\"|" bsp/host-sim/config.toml >"$cfg"
  local out
  out=$("$fw" --scenario "$scen" --config "$cfg" --duration "$duration" --quiet \
        --can-log "$work/$1.log" 2>&1)
  local ct rec cycles bytes=0
  ct=$(echo "$out" | sed -n 's/^cycle time   p50 \([0-9.]*\)  p99 \([0-9.]*\)  max \([0-9.]*\) ms/\1 \2 \3/p')
  cycles=$(echo "$out" | sed -n 's/^cycles \([0-9]*\) .*/\1/p')
  rec=$(echo "$out" | sed -n 's/^recorder: run [0-9]*, cycles [0-9]*, written \([0-9]*\), dropped \([0-9]*\).*/\1 \2/p')
  [ -n "$rec" ] || rec="- -"
  if [ -d "$work/rec-$1" ]; then bytes=$(du -sb "$work/rec-$1" | cut -f1); fi
  echo "$name $ct $rec $bytes $cycles"
}

load=$(cut -d' ' -f1-3 /proc/loadavg)
echo "recorder_figures: light, ${duration} s each, real time, $(nproc) CPUs, loadavg $load, $(git rev-parse --short HEAD)"
printf '%-14s %9s %9s %9s %9s %8s %10s\n' run "p50 ms" "p99 ms" "max ms" written dropped "MB/s"
for spec in "off false full" "on-full true full" "on-roi true roi"; do
  set -- $spec
  read -r name p50 p99 max written dropped bytes cycles < <(one "$1" "$2" "$3")
  mbs=$(awk -v b="$bytes" -v c="$cycles" 'BEGIN { if (c > 0) printf "%.2f", b / c * 60 / 1e6; else print "-" }')
  printf '%-14s %9s %9s %9s %9s %8s %10s\n' "$name" "$p50" "$p99" "$max" "$written" "$dropped" "$mbs"
done
