#!/usr/bin/env bash
# The libcamera VM test: boots Debian's arm64 kernel in qemu-system-aarch64
# (virt, Cortex-A72, 1 GiB: libcamera needs it) with an initramfs holding
# busybox, the media/V4L2 modules, vimc.ko built out of tree from Debian's
# linux-source (vimc_build.sh), Debian's arm64 libcamera with its IPA
# modules and shared libraries (libcamera_sysroot.sh), and
# libcamera_vm_check (dynamic aarch64), which captures from vimc through the
# aarvis libcamera backend. Verdict from the console markers, never from
# QEMU's exit code. Everything downloaded or built is cached in CACHE_DIR.
#   libcamera_vm_test.sh CHECK_BINARY SYSROOT CACHE_DIR WORK_DIR
# (the CTest test libcamera_vm, label vm, in the aarch64 build)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
check=${1:?usage: libcamera_vm_test.sh CHECK_BINARY SYSROOT CACHE_DIR WORK_DIR}
sysroot=${2:?}
cache=${3:?}
work=${4:?}
timeout_s=${AARVIS_VM_TIMEOUT:-300}
seconds=${AARVIS_LIBCAMERA_SECONDS:-5}
cross=/usr/aarch64-linux-gnu/lib
die() { echo "libcamera-vm: FAIL: $*"; exit 1; }
mkdir -p "$work"
[ -f "$check" ] || die "$check not built (cmake --build --preset aarch64 --target libcamera_vm_check)"
file -b "$check" | grep -q "ARM aarch64.*dynamically linked" \
  || die "$check is not a dynamically linked aarch64 executable: $(file -b "$check")"
[ -f "$sysroot/usr/lib/aarch64-linux-gnu/libcamera.so" ] \
  || die "no libcamera in $sysroot (tests/vm/libcamera_sysroot.sh $sysroot)"
command -v qemu-system-aarch64 >/dev/null || die "qemu-system-aarch64 not found: install qemu-system-arm (toolchains/bootstrap-debian12.sh)"
t_prep=$(date +%s)
# A snapshot of the program (a rebuild during the run must not be copied half-written).
cp "$check" "$work/libcamera_vm_check" && chmod 755 "$work/libcamera_vm_check"
check=$work/libcamera_vm_check

# Not eval "$(...)": that hides fetch_debian.sh's exit status (the test went
# on to "ROOT: unbound variable").
fetched=$("$here/fetch_debian.sh" "$cache") || { echo "libcamera-vm: FAIL: fetch_debian.sh $cache failed (above)"; exit 1; }
eval "$fetched"   # KVER, ROOT
vimc=$("$here/vimc_build.sh" "$cache" "$KVER") || { echo "libcamera-vm: FAIL: vimc_build.sh failed (above)"; exit 1; }
eval "$vimc"   # VIMC_KO
kernel=$ROOT/boot/vmlinuz-$KVER

# The shared libraries: NEEDED entries, recursively, from the program, the
# IPA modules and the IPA proxy workers; found in the libcamera sysroot or
# the cross toolchain's glibc/libstdc++.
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
    [ -n "$path" ] || die "shared library $lib (needed by ${obj##*/}) is in neither $sysroot nor $cross: a Debian package is missing from libcamera_sysroot.sh"
    seen[$lib]=1
    files+=("--file" "$path:/usr/lib/aarch64-linux-gnu/$lib")
    resolve "$path"
  done
}
resolve "$check"
for m in "$lcdir"/*; do
  [ -f "$m" ] || continue
  files+=("--file" "$m:/usr/lib/aarch64-linux-gnu/libcamera/${m##*/}")
  case $m in *.sign) ;; *) resolve "$m" ;; esac
done
while IFS= read -r f; do
  files+=("--file" "$f:${f#"$sysroot"}")
done < <(find "$sysroot/usr/share/libcamera" -type f)
files+=("--file" "$cross/ld-linux-aarch64.so.1:/lib/ld-linux-aarch64.so.1")
files+=("--file" "$VIMC_KO:/lib/modules/vimc.ko")

# vimc's module dependencies come from Debian's kernel (modprobe resolves them).
deps=$(modinfo -F depends "$VIMC_KO" | tr ',' ' ')
[ -n "$deps" ] || die "modinfo found no dependencies in $VIMC_KO"
"$here/mkinitramfs.sh" --root "$ROOT" --kver "$KVER" --out "$work/libcamera.cpio.gz" \
  --modules "$deps" --bin "$check:/usr/bin/libcamera_vm_check" "${files[@]}" \
  --guest "$here/libcamera_guest.sh"
echo "libcamera-vm: prepared in $(( $(date +%s) - t_prep )) s ($(du -k "$work/libcamera.cpio.gz" | cut -f1) KiB initramfs, ${#seen[@]} shared libraries)"

log=$work/libcamera_console.log
echo "libcamera-vm: booting $KVER (qemu-system-aarch64 virt cortex-a72 x2, 1 GiB), console in $log"
t0=$(date +%s)
rc=0
timeout --kill-after=10 "$timeout_s" qemu-system-aarch64 -M virt -cpu cortex-a72 -smp 2 -m 1024 \
  -nographic -no-reboot -nic none -monitor none -serial stdio \
  -kernel "$kernel" -initrd "$work/libcamera.cpio.gz" \
  -append "console=ttyAMA0 quiet panic=-1 rdinit=/init aarvis.seconds=$seconds" \
  </dev/null >"$log" 2>&1 || rc=$?
echo "libcamera-vm: guest ran $(( $(date +%s) - t0 )) s, qemu exit $rc"
grep -E "AARVIS-|Kernel panic|Oops|ERROR" "$log" || true
[ "$rc" -ne 124 ] || die "the guest did not power off within ${timeout_s} s"
[ "$rc" -eq 0 ] || { tail -20 "$log"; die "qemu failed (exit $rc)"; }
fails=$(grep -c "AARVIS-VM: FAIL" "$log" || true)
passes=$(grep -c "AARVIS-VM: PASS" "$log" || true)
expected="vimc_load libcamera_start libcamera_capture libcamera_sequence libcamera_timing
  libcamera_loop_bounded libcamera_errors libcamera_no_alloc libcamera_drain_latest
  libcamera_stop libcamera_restart libcamera_device_lost"
missing=
for c in $expected; do
  grep -q "AARVIS-VM: PASS $c:" "$log" || missing="$missing $c"
done
if [ "$fails" -ne 0 ] || [ -n "$missing" ] || ! grep -q "AARVIS-VM-RESULT: PASS" "$log" \
   || ! grep -q "AARVIS-GUEST-EXIT: 0" "$log"; then
  die "$fails failed, missing:${missing:- none}"
fi
echo "libcamera-vm: PASS ($passes checks)"
