#!/usr/bin/env bash
# The hal/linux VM test: boots Debian's arm64 kernel in qemu-system-aarch64
# with an initramfs holding busybox, vcan/can/can-raw/vivid and their
# dependencies, Debian's candump, and hal_linux_vm_check (static aarch64),
# which exercises the aarvis V4L2 and SocketCAN drivers against the real
# kernel drivers. Verdict from the console markers.
#   hal_linux_vm_test.sh CHECK_BINARY CACHE_DIR WORK_DIR
# (registered as the CTest test hal_linux_vm, label vm, in the aarch64 build)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
check=${1:?usage: hal_linux_vm_test.sh CHECK_BINARY CACHE_DIR WORK_DIR}
cache=${2:?}
work=${3:?}
timeout_s=${AARVIS_VM_TIMEOUT:-300}
mkdir -p "$work"
[ -f "$check" ] || { echo "vm: $check not built (cmake --build --preset aarch64)"; exit 1; }
file -b "$check" | grep -q "ARM aarch64.*statically linked" \
  || { echo "vm: $check is not a static aarch64 executable: $(file -b "$check")"; exit 1; }

# Not eval "$(...)": that hides fetch_debian.sh's exit status (the test went
# on to "ROOT: unbound variable").
fetched=$("$here/fetch_debian.sh" "$cache") || { echo "vm: FAIL: fetch_debian.sh $cache failed (above)"; exit 1; }
eval "$fetched"   # KVER, ROOT
kernel=$ROOT/boot/vmlinuz-$KVER
"$here/mkinitramfs.sh" --root "$ROOT" --kver "$KVER" --out "$work/hal_linux.cpio.gz" \
  --modules "vcan can-raw vivid" --candump \
  --bin "$check:/bin/hal_linux_vm_check" --guest "$here/guest/hal_linux_check.sh"

log=$work/hal_linux_console.log
echo "vm: booting $KVER (qemu-system-aarch64 virt cortex-a72), console in $log"
t0=$(date +%s)
rc=0
"$here/boot_vm.sh" "$kernel" "$work/hal_linux.cpio.gz" "$log" "$timeout_s" || rc=$?
echo "vm: guest ran $(( $(date +%s) - t0 )) s, qemu exit $rc"
grep -E "AARVIS-|Kernel panic|Oops" "$log" || true
if [ "$rc" -eq 124 ]; then
  echo "vm: FAIL: the guest did not power off within ${timeout_s} s"; exit 1
fi
[ "$rc" -eq 0 ] || { echo "vm: FAIL: qemu failed (exit $rc)"; tail -20 "$log"; exit 1; }
fails=$(grep -c "AARVIS-VM: FAIL" "$log" || true)
passes=$(grep -c "AARVIS-VM: PASS" "$log" || true)
# Every check must have reported, so a check that silently vanished fails.
expected="candump realtime can_open can_tx can_rx_filter can_rx_timestamps can_error_frames
  can_tx_burst can_link_down v4l2_grey v4l2_start v4l2_capture v4l2_timestamps v4l2_sequence
  v4l2_drain_latest v4l2_timeout v4l2_feed_gap v4l2_device_lost"
missing=
for c in $expected; do
  grep -q "AARVIS-VM: PASS $c\b" "$log" || missing="$missing $c"
done
if [ "$fails" -ne 0 ] || [ -n "$missing" ] || ! grep -q "AARVIS-VM-RESULT: PASS" "$log"; then
  echo "vm: FAIL: $fails failed, missing:${missing:- none}"; exit 1
fi
echo "vm: PASS ($passes checks)"
