#!/usr/bin/env bash
# Boots the emulated arm64 mission computer (QEMU virt, Cortex-A72, 512 MiB,
# no network) on a kernel and an initramfs, with a hard timeout, and writes
# the serial console to a log. Decides nothing: QEMU exits 0 whatever the
# guest did, so the caller reads the verdict from markers in the log.
#   boot_vm.sh KERNEL INITRD LOG [TIMEOUT_S [QEMU_ARG...]]
#       exit 0 booted and powered off, 124 timed out, other: QEMU failed.
#       Extra QEMU arguments (disks: -drive ... -device virtio-blk-device,...)
#       go after the timeout. AARVIS_VM_SMP / AARVIS_VM_MEM override -smp 1 / -m 512.
set -euo pipefail
kernel=$1 initrd=$2 log=$3 limit=${4:-240}
shift 4 2>/dev/null || shift $#
command -v qemu-system-aarch64 >/dev/null \
  || { echo "boot_vm: qemu-system-aarch64 not found: install qemu-system-arm (toolchains/bootstrap-debian12.sh)" >&2; exit 2; }
rc=0
timeout --kill-after=10 "$limit" qemu-system-aarch64 -M virt -cpu cortex-a72 -m "${AARVIS_VM_MEM:-512}" \
  -smp "${AARVIS_VM_SMP:-1}" \
  -nographic -no-reboot -nic none -monitor none -serial stdio \
  -kernel "$kernel" -initrd "$initrd" \
  -append "console=ttyAMA0 quiet panic=-1 rdinit=/init" "$@" </dev/null >"$log" 2>&1 || rc=$?
exit "$rc"
