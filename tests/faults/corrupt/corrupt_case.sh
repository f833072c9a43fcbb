#!/usr/bin/env bash
# Corrupt-input catalogue (docs/faults.md): one case alters frames of the
# base scenario with aarvis-corrupt, replays the copy through the flight
# firmware with aarvis-replay and lets aarvis-corrupt --check count the
# hazardously misleading and misleading frames in the replay's frames.csv.
#
#   tests/faults/corrupt/corrupt_case.sh setup BUILD_DIR WORK SIM_ARGS...
#       renders the base scenario (aarvis-sim SIM_ARGS) into WORK/base
#   tests/faults/corrupt/corrupt_case.sh NAME BUILD_DIR WORK KNOWN KIND FRAMES [ARGS...] [-- CHECK_ARGS...]
#       WORK/NAME/scenario: the copy with FRAMES altered by KIND (ARGS: more
#       aarvis-corrupt options; removed at the end unless AARVIS_CORRUPT_KEEP=1);
#       WORK/NAME/corrupt.txt: what was altered; WORK/NAME/replay: its replay;
#       CHECK_ARGS: more --check options; KNOWN = 1: the case is on
#       AARVIS_CORRUPT_KNOWN_FAILING (--known-failing)
set -euo pipefail
name=${1:?usage: corrupt_case.sh setup|NAME BUILD_DIR WORK ...}
build=${2:?}
work=${3:?}
sim=$build/tests/sim/scene/aarvis-sim
replay=$build/firmware/gse/replay/aarvis-replay
corrupt=$build/tests/faults/corrupt/aarvis-corrupt
base=$work/base

if [ "$name" = setup ]; then
  shift 3
  rm -rf "$base"
  mkdir -p "$work"
  exec "$sim" "$@" --out "$base" >/dev/null 2>&1
fi

known=${4:?KNOWN (0 or 1)}
kind=${5:?KIND}
frames=${6:?FRAMES (A-B[,C-D...])}
shift 6
args=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do
  args+=("$1")
  shift
done
[ $# -gt 0 ] && shift  # the --
dir=$work/$name
rm -rf "$dir"
mkdir -p "$dir"
"$corrupt" "$kind" --in "$base" --out "$dir/scenario" --frames "$frames" --seed 1 "${args[@]}"
# The uncorrupted truth, named explicitly: the alteration never touches it.
"$replay" "$dir/scenario" --truth "$base/truth.csv" --out "$dir/replay" --no-pictures --quiet \
  >"$dir/replay.log"
check=("$corrupt" --check "$dir/replay/frames.csv" --frames "$frames" --kind "$name" "$@")
[ "$known" = 1 ] && check+=(--known-failing)
rc=0
"${check[@]}" || rc=$?
# The copy is the whole scenario (37 MB) and the same command makes the same
# bytes again: keep only what it was (corrupt.txt) and the replay, unless
# AARVIS_CORRUPT_KEEP=1.
cp "$dir/scenario/corrupt.txt" "$dir/"
if [ "${AARVIS_CORRUPT_KEEP:-0}" = 1 ]; then
  echo "the altered copy: $dir/scenario"
else
  rm -rf "$dir/scenario"
fi
exit $rc
