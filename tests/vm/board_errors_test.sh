#!/usr/bin/env bash
# The arm64-mc board refuses bad values and missing devices before the loop,
# with exit code 1 and a message naming the cause. Runs on the
# build machine (no AF_CAN, no video devices), so the CAN check is the
# kernel's refusal. Registered as the CTest test arm64_mc_board_errors.
#   board_errors_test.sh AARVIS_FW SOURCE_DIR WORK_DIR
set -uo pipefail
fw=$1 src=$2 work=$3
mkdir -p "$work"
fails=0
# expect NAME EXPECTED_TEXT CONFIG [extra args]: exit 1 and the text on stderr
expect() {
  local name=$1 text=$2 cfg=$3; shift 3
  local out rc=0
  out=$("$fw" --board arm64-mc --config "$cfg" --duration 1 --no-rt "$@" 2>&1 >/dev/null) || rc=$?
  if [ "$rc" -eq 1 ] && grep -qF -- "$text" <<<"$out"; then
    echo "PASS $name: $out"
  else
    echo "FAIL $name: exit $rc, wanted 1 and '$text', got: $out"; fails=$((fails + 1))
  fi
}
base=$src/bsp/arm64-mc/config.toml
# The installed paths do not exist here: the first error is the calibration.
expect missing-calibration "/opt/aarvis/share/calibration.yaml" "$base"
# With real data files, the next checks are reached.
scn=$work/assets
mkdir -p "$scn/templates"
"$src/tests/vm/board_assets.sh" "$scn" 640 480
good=$work/good.toml
sed -e "s#/opt/aarvis/share/calibration.yaml#$scn/calib.yaml#" -e "s#/opt/aarvis/share/mask.pgm#$scn/mask.pgm#" \
    -e "s#/opt/aarvis/share/templates#$scn/templates#" "$base" >"$good"
edit() { sed -e "$1" "$good" >"$work/$2.toml"; echo "$work/$2.toml"; }
expect no-libcamera "camera_backend libcamera: this build has no libcamera support" \
  "$(edit 's/^camera_backend = "v4l2"/camera_backend = "libcamera"/' libcamera)"
expect bad-backend "'board.camera_backend' = \"gst\" is not one of v4l2, libcamera" \
  "$(edit 's/^camera_backend = "v4l2"/camera_backend = "gst"/' backend)"
expect no-command-id "does not hold the COMMAND ID 0x307" "$(edit 's/^can_rx_ids = \[0x307, 0x30C\]/can_rx_ids = [0x301, 0x30C]/' rxids)"
expect bad-buffers "'board.camera_buffers' = 1 is out of range" "$(edit 's/^camera_buffers = 4/camera_buffers = 1/' buffers)"
expect wrong-board "--board host-sim: this aarvis-fw is the arm64-mc board's" "$good" --board host-sim --scenario "$scn"
if [ -e /dev/video0 ] || grep -qw can /proc/net/protocols 2>/dev/null; then
  echo "SKIP no-socketcan: this machine has CAN or video devices"
else
  expect no-socketcan "CAN: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed" "$good"
fi
[ "$fails" -eq 0 ] && echo "board errors: PASS" || { echo "board errors: $fails FAILED"; exit 1; }
