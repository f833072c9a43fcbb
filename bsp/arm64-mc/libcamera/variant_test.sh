#!/usr/bin/env bash
# aarvis-fw-libcamera on the build machine (no SocketCAN, no camera): with
# board.camera_backend = "libcamera" it gets past the board's "no libcamera
# support" refusal (its factory is registered) and stops at the CAN bus, which
# the board opens before the camera; the static aarvis-fw, same file, is
# refused (the control: the check tells the two apart). CTest test
# firmware_libcamera_variant.
#   variant_test.sh AARVIS_FW_LIBCAMERA AARVIS_FW SOURCE_DIR WORK_DIR
set -uo pipefail
fwlc=$1 fw=$2 src=$3 work=$4
mkdir -p "$work/assets/templates"
fails=0
# run NAME BINARY CONFIG: exit 1; stderr contains WANT and not UNWANTED
run() {
  local name=$1 bin=$2 cfg=$3 want=$4 unwanted=$5 out rc=0
  out=$("$bin" --board arm64-mc --config "$cfg" --duration 1 --no-rt 2>&1 >/dev/null) || rc=$?
  if [ "$rc" -eq 1 ] && grep -qF -- "$want" <<<"$out" && ! grep -qF -- "$unwanted" <<<"$out"; then
    echo "PASS $name: $out"
  else
    echo "FAIL $name: exit $rc, wanted 1, '$want' and no '$unwanted', got: $out"; fails=$((fails + 1))
  fi
}
a=$work/assets
"$src/tests/vm/board_assets.sh" "$a" 636 480
cfg=$work/libcamera.toml
sed -e "s#/opt/aarvis/share/calibration.yaml#$a/calib.yaml#" -e "s#/opt/aarvis/share/mask.pgm#$a/mask.pgm#" \
    -e "s#/opt/aarvis/share/templates#$a/templates#" \
    -e 's/^camera_backend = "v4l2"/camera_backend = "libcamera"/' \
    -e 's/^camera_format = "GREY"/camera_format = "BGR888"/' \
    -e 's/^width = 640/width = 636/' -e 's/^device = "\/dev\/video0"/device = "Sensor B"/' \
    -e 's/^interface = "can0"/interface = "aarvisnocan0"/' "$src/bsp/arm64-mc/config.toml" >"$cfg"
grep -q '^camera_backend = "libcamera"' "$cfg" && grep -q '^camera_format = "BGR888"' "$cfg" \
  || { echo "FAIL: the config edit did not apply (bsp/arm64-mc/config.toml changed?)"; exit 1; }
run variant "$fwlc" "$cfg" "CAN" "no libcamera support"
run control "$fw" "$cfg" "camera_backend libcamera: this build has no libcamera support" "CAN:"
v=$("$fwlc" --version 2>&1)
if grep -qF "aarvis-fw-libcamera: camera backends v4l2 and libcamera" <<<"$v"; then
  echo "PASS version: $v"
else
  echo "FAIL version: $v"; fails=$((fails + 1))
fi
[ "$fails" -eq 0 ] && echo "libcamera variant: PASS" || { echo "libcamera variant: $fails FAILED"; exit 1; }
