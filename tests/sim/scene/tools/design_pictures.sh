#!/usr/bin/env bash
# The pictures of docs/simulator.md, "Drogue designs": for each design,
# aarvis-sim's own template crop at 2.4 m (templates/t09.pgm: the bounding
# square the detector gets), ideal camera, sky background in the design's
# natural tone, converted to PNG with gnuplot (installed for the plots of
# aarvis-replay and make_results.sh; there is no PGM->PNG tool on the
# machine and the PNG writer of firmware/gse/replay does not link without
# the replay core).
#   tests/sim/scene/tools/design_pictures.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:?usage: design_pictures.sh BUILD_DIR OUT_DIR}
out=${2:?usage: design_pictures.sh BUILD_DIR OUT_DIR}
sim=$build/tests/sim/scene/aarvis-sim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
designs=$("$sim" --list | sed -n '/^designs/,$p' | awk '/^  [a-z]/ {print $1}')
for d in $designs; do
  "$sim" x-400 --design "$d" --ideal --background sky --duration 0.05 --out "$work/$d" >/dev/null
  pgm=$work/$d/templates/t09.pgm
  # P5 header: "P5\nW H\n255\n" (aarvis's writer: no comments).
  read -r w h < <(sed -n 2p "$pgm")
  skip=$(head -n 3 "$pgm" | wc -c)
  # gnuplot's png terminal maps the plot onto one pixel less than its size:
  # one more column and row gives the crop's pixels exactly (checked
  # against the PGM), with a 1 px blank edge on the right and at the bottom.
  gnuplot <<GP
set terminal png truecolor size $((w + 1)),$((h + 1))
set output '$out/design-$d.png'
set margins 0,0,0,0
unset border; unset tics; unset key; unset colorbox
set palette grey
set palette gamma 1.0
set cbrange [0:255]
set xrange [-0.5:$w-0.5]
set yrange [$h-0.5:-0.5]
plot '$pgm' binary array=($w,$h) skip=$skip format='%uchar' with image
GP
  echo "$out/design-$d.png  ${w}x${h}"
done
