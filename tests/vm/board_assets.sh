#!/usr/bin/env bash
# Writes the minimal data files an arm64-mc board config names, for tests that
# start the firmware without a rendered scenario (board refusals, the
# libcamera variant on vimc): DIR/calib.yaml (fx = fy = 1080, principal point
# at the image centre, no distortion), DIR/mask.pgm (W x H, no probe pixel)
# and DIR/templates/t00.pgm (a 64x64 ring: dark centre, bright rim, enough
# contrast for the detector to accept it).
#
#   tests/vm/board_assets.sh DIR WIDTH HEIGHT
set -euo pipefail
dir=${1:?usage: board_assets.sh DIR WIDTH HEIGHT}
w=${2:?usage: board_assets.sh DIR WIDTH HEIGHT}
h=${3:?usage: board_assets.sh DIR WIDTH HEIGHT}
mkdir -p "$dir/templates"
python3 - "$dir" "$w" "$h" <<'PY'
import sys
d, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
with open(d + "/calib.yaml", "w") as f:
    f.write(f"""%YAML:1.0
image_width: {w}
image_height: {h}
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1080., 0., {(w - 1) / 2:.1f}, 0., 1080., {(h - 1) / 2:.1f}, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
""")
with open(d + "/mask.pgm", "wb") as f:
    f.write(b"P5\n%d %d\n255\n" % (w, h) + bytes(w * h))
px = bytearray()
for y in range(64):
    for x in range(64):
        r = ((x - 31.5) ** 2 + (y - 31.5) ** 2) ** 0.5
        px.append(20 if r < 10 else (220 if r < 30 else 90))
with open(d + "/templates/t00.pgm", "wb") as f:
    f.write(b"P5\n64 64\n255\n" + bytes(px))
PY
