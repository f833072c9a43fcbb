#!/usr/bin/env bash
# aarvis-fw-libcamera in the emulated ARM computer (qemu-system-aarch64 virt,
# Debian's kernel) against vimc's "Sensor B" (BGR888 636x480) through
# Debian's libcamera, CAN on vcan0: the firmware must start, capture and
# publish, and exit 0 with no camera fault. Reuses the libcamera VM test's
# pieces (fetch_debian.sh, vimc_build.sh, mkinitramfs.sh, the library list).
#   vm_test.sh AARVIS_FW_LIBCAMERA SYSROOT CACHE_DIR WORK_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../../.." && pwd)
vm=$src/tests/vm
fw=${1:?usage: vm_test.sh AARVIS_FW_LIBCAMERA SYSROOT CACHE_DIR WORK_DIR}
sysroot=${2:?} cache=${3:?} work=${4:?}
timeout_s=${AARVIS_VM_TIMEOUT:-300}
seconds=${AARVIS_LIBCAMERA_SECONDS:-6}
cross=/usr/aarch64-linux-gnu/lib
die() { echo "fw-libcamera-vm: FAIL: $*"; exit 1; }
mkdir -p "$work/assets/templates"
file -b "$fw" | grep -q "ARM aarch64.*dynamically linked" || die "$fw: not a dynamic aarch64 program"
cp "$fw" "$work/aarvis-fw-libcamera" && chmod 755 "$work/aarvis-fw-libcamera"
fw=$work/aarvis-fw-libcamera

# Not eval "$(...)": that hides a failed fetch (then "ROOT: unbound variable").
fetched=$("$vm/fetch_debian.sh" "$cache") || die "fetch_debian.sh $cache failed (above)"
eval "$fetched"   # KVER, ROOT
vimc=$("$vm/vimc_build.sh" "$cache" "$KVER") || die "vimc_build.sh failed (above)"
eval "$vimc"   # VIMC_KO

lcdir=$sysroot/usr/lib/aarch64-linux-gnu/libcamera
search="$sysroot/usr/lib/aarch64-linux-gnu $sysroot/lib/aarch64-linux-gnu $cross"
declare -A seen=()
files=()
resolve() {
  local obj=$1 lib path d
  for lib in $(readelf -d "$obj" 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    [ -n "${seen[$lib]:-}" ] && continue
    path=
    for d in $search; do [ -e "$d/$lib" ] && { path=$d/$lib; break; }; done
    [ -n "$path" ] || die "shared library $lib (needed by ${obj##*/}) not found"
    seen[$lib]=1
    files+=("--file" "$path:/usr/lib/aarch64-linux-gnu/$lib")
    resolve "$path"
  done
}
resolve "$fw"
for m in "$lcdir"/*; do
  [ -f "$m" ] || continue
  files+=("--file" "$m:/usr/lib/aarch64-linux-gnu/libcamera/${m##*/}")
  case $m in *.sign) ;; *) resolve "$m" ;; esac
done
while IFS= read -r f; do files+=("--file" "$f:${f#"$sysroot"}"); done \
  < <(find "$sysroot/usr/share/libcamera" -type f)
files+=("--file" "$cross/ld-linux-aarch64.so.1:/lib/ld-linux-aarch64.so.1")
files+=("--file" "$VIMC_KO:/lib/modules/vimc.ko")

# The data the config names: a 636x480 calibration, an empty mask, a ring template.
a=$work/assets
"$src/tests/vm/board_assets.sh" "$a" 636 480
cfg=$work/config.toml
sed -e 's/^camera_backend = "v4l2"/camera_backend = "libcamera"/' \
    -e 's/^camera_format = "GREY"/camera_format = "BGR888"/' \
    -e 's/^width = 640/width = 636/' -e 's/^device = "\/dev\/video0"/device = "Sensor B"/' \
    -e 's/^interface = "can0"/interface = "vcan0"/' \
    -e 's/^stale_frame_age_ms = 50$/stale_frame_age_ms = 250/' \
    "$src/bsp/arm64-mc/config.toml" >"$cfg"
for k in 'camera_backend = "libcamera"' 'camera_format = "BGR888"' 'width = 636' 'device = "Sensor B"' \
         'interface = "vcan0"' 'stale_frame_age_ms = 250'; do
  grep -q "^$k" "$cfg" || die "bsp/arm64-mc/config.toml changed: could not set '$k'"
done

deps=$(modinfo -F depends "$VIMC_KO" | tr ',' ' ')
"$vm/mkinitramfs.sh" --root "$ROOT" --kver "$KVER" --out "$work/fw.cpio.gz" \
  --modules "$deps vcan can-raw" --bin "$fw:/usr/bin/aarvis-fw-libcamera" "${files[@]}" \
  --file "$cfg:/etc/aarvis/config.toml" --file "$a/calib.yaml:/opt/aarvis/share/calibration.yaml" \
  --file "$a/mask.pgm:/opt/aarvis/share/mask.pgm" --dir "$a/templates:/opt/aarvis/share/templates" \
  --guest "$(dirname "$0")/vm_guest.sh"

log=$work/console.log
t0=$(date +%s)
rc=0
timeout --kill-after=10 "$timeout_s" qemu-system-aarch64 -M virt -cpu cortex-a72 -smp 2 -m 1024 \
  -nographic -no-reboot -nic none -monitor none -serial stdio \
  -kernel "$ROOT/boot/vmlinuz-$KVER" -initrd "$work/fw.cpio.gz" \
  -append "console=ttyAMA0 quiet panic=-1 rdinit=/init aarvis.seconds=$seconds" \
  </dev/null >"$log" 2>&1 || rc=$?
echo "fw-libcamera-vm: guest ran $(( $(date +%s) - t0 )) s, qemu exit $rc, console in $log"
grep -E "AARVIS-|aarvis-fw|camera|cycles|CAN frames|Kernel panic|Oops" "$log" | head -40 || true
[ "$rc" -eq 0 ] || die "qemu exit $rc"
grep -q "AARVIS-VM: FW-EXIT 0" "$log" || die "aarvis-fw-libcamera did not exit 0"
! grep -q "ERROR" "$log" || die "libcamera or firmware errors: $(grep ERROR "$log" | head -3)"
# vimc in the emulator (TCG) delivers fewer than 60 frames/s: acquire
# timeouts ("missing" frames, camera faults) are expected; errors are not.
cycles=$(sed -n 's/^cycles \([0-9]*\) .*/\1/p' "$log" | tail -1)
fresh=$(sed -n 's/.*frames fresh \([0-9]*\),.*/\1/p' "$log" | tail -1)
wrong=$(sed -n 's/^camera faults [0-9]* (wrong format \([0-9]*\),.*/\1/p' "$log" | tail -1)
unusable=$(sed -n 's/.*unusable images \([0-9]*\),.*/\1/p' "$log" | tail -1)
# vimc's test pattern is the same image on every frame: the executive's
# frozen-image check refuses all but the first (FrameCondition::Frozen), so
# frames delivered = fresh + frozen.
frozen=$(sed -n 's/.*frozen images \([0-9]*\),.*/\1/p' "$log" | tail -1)
errors=$(sed -n 's/^camera: frames .* errors \([0-9]*\),.*/\1/p' "$log" | tail -1)
sent=$(sed -n 's/^CAN frames sent \([0-9]*\), send failures \([0-9]*\).*/\1 \2/p' "$log" | tail -1)
[ "${cycles:-0}" -gt 0 ] || die "no summary (cycles)"
delivered=$(( ${fresh:-0} + ${frozen:-0} ))
[ "$delivered" -ge $((cycles / 10)) ] && [ "${fresh:-0}" -gt 0 ] \
  || die "frames fresh ${fresh:-?} + frozen ${frozen:-?} of $cycles cycles (< 10 %)"
[ "${wrong:-1}" -eq 0 ] && [ "${unusable:-1}" -eq 0 ] || die "wrong format ${wrong:-?}, unusable ${unusable:-?}"
[ "${errors:-1}" -eq 0 ] || die "camera errors ${errors:-?}"
read -r n_sent n_fail <<<"${sent:-0 1}"
[ "$n_sent" -gt 0 ] && [ "$n_fail" -eq 0 ] || die "CAN frames sent $n_sent, send failures $n_fail"
echo "fw-libcamera-vm: PASS ($cycles cycles, frames fresh $fresh, frozen ${frozen:-0}, camera errors 0, CAN frames sent $n_sent)"
