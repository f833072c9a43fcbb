#!/usr/bin/env bash
# Builds a gzip'd cpio initramfs for the emulated arm64 mission computer from
# a root unpacked by fetch_debian.sh: busybox, the named kernel modules and
# their dependencies (load order from modprobe --show-depends), the
# dynamically linked can-utils with their ld.so/libc, and the caller's
# programs, files and guest script.
#
#   mkinitramfs.sh --root ROOT --kver KVER --out FILE.cpio.gz
#                  --guest SCRIPT            run by /init, as /guest.sh
#                  [--modules "vcan can-raw vivid"]
#                  [--bin PATH[:/dest]]...   a static program (default /bin/<name>)
#                  [--file PATH:/dest]...    any other file (board config, frames)
#                  [--dir PATH:/dest]...     a folder, copied whole (templates)
#                  [--candump]               add Debian's candump/cansend (+ libc)
#
# The generic /init mounts proc/sys/devtmpfs, loads the modules in order,
# runs /guest.sh, prints "AARVIS-GUEST-EXIT: <rc>" and powers off. The ground
# test of aarvis-fw reuses it with its own --bin/--file/--guest.
set -euo pipefail
root= kver= out= guest= modules="vcan can-raw vivid" candump=0
bins=() files=() dirs=()
while [ $# -gt 0 ]; do
  case $1 in
    --root) root=$2; shift 2 ;;
    --kver) kver=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --guest) guest=$2; shift 2 ;;
    --modules) modules=$2; shift 2 ;;
    --bin) bins+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --dir) dirs+=("$2"); shift 2 ;;
    --candump) candump=1; shift ;;
    *) echo "mkinitramfs: unknown argument $1" >&2; exit 2 ;;
  esac
done
die() { echo "mkinitramfs: ERROR: $*" >&2; exit 2; }
[ -n "$root" ] && [ -n "$kver" ] && [ -n "$out" ] && [ -n "$guest" ] || die "need --root --kver --out --guest"
[ -f "$guest" ] || die "guest script $guest not found"
command -v cpio >/dev/null || die "cpio not found: install it (toolchains/bootstrap-debian12.sh)"
command -v modprobe >/dev/null || die "modprobe not found: install kmod (toolchains/bootstrap-debian12.sh)"

stage=$(mktemp -d "${out%/*}/initramfs.XXXXXX")
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,sbin,etc,proc,sys,dev,tmp,run,lib/modules,usr/bin}
cp "$root/bin/busybox" "$stage/bin/busybox"

# Modules: copy in load order (modprobe resolves the dependencies).
: >"$stage/etc/modules.order"
# shellcheck disable=SC2086
deps=$(modprobe -d "$root" -S "$kver" --show-depends -a $modules) \
  || die "modprobe could not resolve '$modules' for $kver in $root"
while read -r verb path _; do
  [ "$verb" = insmod ] || continue
  name=${path##*/}
  case $name in
    *.ko.xz) xz -dc "$path" >"$stage/lib/modules/${name%.xz}"; name=${name%.xz} ;;
    *.ko.zst) zstd -qdc "$path" >"$stage/lib/modules/${name%.zst}"; name=${name%.zst} ;;
    *) cp "$path" "$stage/lib/modules/$name" ;;
  esac
  echo "$name" >>"$stage/etc/modules.order"
done <<<"$deps"

if [ "$candump" -eq 1 ]; then
  for p in candump cansend; do cp "$root/usr/bin/$p" "$stage/usr/bin/$p"; done
  # Their interpreter and libc from the arm64 cross sysroot (Debian's
  # libc6-arm64-cross, the same glibc as libc6:arm64).
  sysroot=/usr/aarch64-linux-gnu/lib
  [ -f "$sysroot/ld-linux-aarch64.so.1" ] || die "no $sysroot/ld-linux-aarch64.so.1 (libc6-arm64-cross)"
  cp -L "$sysroot/ld-linux-aarch64.so.1" "$sysroot/libc.so.6" "$stage/lib/"
fi

for b in "${bins[@]}"; do
  src=${b%%:*}; dst=${b#*:}; [ "$dst" = "$b" ] && dst=/bin/${src##*/}
  [ -f "$src" ] || die "program $src not found (build it with the aarch64 preset)"
  mkdir -p "$stage$(dirname "$dst")"; cp "$src" "$stage$dst"
done
for f in "${files[@]}"; do
  src=${f%%:*}; dst=${f#*:}
  [ -f "$src" ] && [ "$dst" != "$f" ] || die "--file needs an existing SRC:/dest ($f)"
  mkdir -p "$stage$(dirname "$dst")"; cp "$src" "$stage$dst"
done
for f in "${dirs[@]}"; do
  src=${f%%:*}; dst=${f#*:}
  [ -d "$src" ] && [ "$dst" != "$f" ] || die "--dir needs an existing SRC:/dest ($f)"
  mkdir -p "$stage$dst"; cp -r "$src/." "$stage$dst/"
done
cp "$guest" "$stage/guest.sh"

cat >"$stage/init" <<'INIT'
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/bin:/sbin:/usr/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp
while read -r m; do
  insmod "/lib/modules/$m" || echo "AARVIS-GUEST: insmod $m failed"
done </etc/modules.order
echo "AARVIS-GUEST: kernel $(uname -r) $(uname -m), modules loaded"
sh /guest.sh
echo "AARVIS-GUEST-EXIT: $?"
sync
poweroff -f
INIT
chmod +x "$stage/init" "$stage/guest.sh"
(cd "$stage" && find . | cpio -o -H newc --quiet | gzip -1) >"$out.tmp"
mv "$out.tmp" "$out"
