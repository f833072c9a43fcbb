#!/usr/bin/env bash
# Fetches, from Debian's archive only, what the emulated arm64 mission computer
# needs, and unpacks it with `dpkg -x` into a cache folder (nothing is
# installed on the build machine, nothing goes into /boot):
#   linux-image-<ver>-arm64:arm64  kernel + modules (version from the
#                                  linux-image-arm64:arm64 metapackage)
#   busybox-static:arm64           the guest's shell and tools
#   can-utils:arm64                candump/cansend for the ground test
# Reruns reuse the cache (a stamp per package). A package Debian does not
# (or no longer) offer fails with a message that names it. Concurrent runs
# on one cache (ctest -L vm -j2) take turns (cache_lock.sh); a download goes
# to a temporary folder and is moved into debs/ only when complete.
# Usage: fetch_debian.sh CACHE_DIR      prints KEY=VALUE lines on stdout:
#   KVER=6.1.0-58-arm64  ROOT=<cache>/root  (kernel at ROOT/boot/vmlinuz-KVER)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=${1:?usage: fetch_debian.sh CACHE_DIR}
mkdir -p "$cache/debs" "$cache/root"
cache=$(cd "$cache" && pwd)
arch=arm64
log() { echo "vm-fetch: $*" >&2; }
die() { echo "vm-fetch: ERROR: $*" >&2; exit 2; }
# shellcheck source=cache_lock.sh
. "$here/cache_lock.sh"
vm_cache_lock "$cache" fetch_debian
dl=
trap '[ -z "$dl" ] || rm -rf "$dl"' EXIT

updated=0
apt_update_once() {
  if [ "$updated" -eq 0 ] && [ "$(id -u)" -eq 0 ]; then
    log "refreshing the apt lists (apt-get update)"
    apt-get update -qq >&2 || true
    updated=1
    return 0
  fi
  return 1
}

dpkg --print-foreign-architectures | grep -qx "$arch" \
  || die "dpkg has no '$arch' architecture: run toolchains/bootstrap-debian12.sh (dpkg --add-architecture arm64; apt-get update)"

# The kernel version: linux-image-arm64:arm64 depends on linux-image-<ver>-arm64.
kernel_pkg() {
  apt-cache depends "linux-image-$arch:$arch" 2>/dev/null \
    | sed -n "s/^ *Depends: \(linux-image-[0-9][^:]*-$arch\)\(:$arch\)\?\$/\1/p" | head -n1
}
kpkg=$(kernel_pkg || true)
if [ -z "$kpkg" ] && apt_update_once; then kpkg=$(kernel_pkg || true); fi
if [ -z "$kpkg" ]; then
  # Offline or no lists: fall back to a kernel already in the cache.
  cached=$(ls "$cache"/root/boot/vmlinuz-*-"$arch" 2>/dev/null | sort -V | tail -n1 || true)
  [ -n "$cached" ] || die "package linux-image-$arch:$arch not found by apt-cache (no arm64 apt lists?) and no kernel cached in $cache"
  kver=${cached##*/vmlinuz-}
  log "apt-cache has no linux-image-$arch:$arch; using the cached kernel $kver"
else
  kver=${kpkg#linux-image-}
fi

# fetch PACKAGE:ARCH -> downloaded and unpacked into $cache/root once.
fetch() {
  local pkg=$1 name=${1%%:*} stamp="$cache/debs/${1%%:*}.unpacked"
  if [ -f "$stamp" ]; then return 0; fi
  local ver
  ver=$(apt-cache policy "$pkg" 2>/dev/null | sed -n 's/^ *Candidate: //p')
  if { [ -z "$ver" ] || [ "$ver" = "(none)" ]; } && apt_update_once; then
    ver=$(apt-cache policy "$pkg" 2>/dev/null | sed -n 's/^ *Candidate: //p')
  fi
  [ -n "$ver" ] && [ "$ver" != "(none)" ] \
    || die "Debian package $pkg has no candidate version (apt-cache policy $pkg): the archive changed or the arm64 lists are missing"
  log "downloading $pkg $ver"
  rm -f "$cache/debs/${name}"_*.deb
  # Downloaded under a temporary folder, moved into debs/ once complete: a
  # half-written .deb (a killed run) is never taken for a whole one.
  dl=$(mktemp -d "$cache/debs/.download.XXXXXX")
  (cd "$dl" && apt-get download -q "$pkg=$ver" >&2) \
    || die "apt-get download $pkg=$ver failed (package or version gone from the archive? network?)"
  local deb
  deb=$(ls "$dl/${name}"_*.deb 2>/dev/null | head -n1)
  [ -n "$deb" ] || die "apt-get download $pkg left no .deb in $dl"
  mv -f "$deb" "$cache/debs/" || die "cannot move $deb into $cache/debs"
  deb=$cache/debs/${deb##*/}
  rm -rf "$dl" && dl=
  dpkg -x "$deb" "$cache/root" || die "dpkg -x $deb failed"
  rm -f "$deb"   # the unpacked tree is the cache; keep the folder small
  vm_write_stamp "$stamp" "$ver"   # written last: the package is unpacked whole
}

fetch "linux-image-$kver:$arch"
fetch "busybox-static:$arch"
fetch "can-utils:$arch"

[ -f "$cache/root/boot/vmlinuz-$kver" ] || die "linux-image-$kver:$arch unpacked without boot/vmlinuz-$kver"
[ -d "$cache/root/lib/modules/$kver" ] || die "linux-image-$kver:$arch unpacked without lib/modules/$kver"
[ -x "$cache/root/bin/busybox" ] || die "busybox-static:$arch unpacked without bin/busybox"
[ -x "$cache/root/usr/bin/candump" ] || die "can-utils:$arch unpacked without usr/bin/candump"

# The package ships no modules.dep: build it once for this root.
if [ ! -s "$cache/root/lib/modules/$kver/modules.dep" ]; then
  command -v depmod >/dev/null || die "depmod not found: install kmod (toolchains/bootstrap-debian12.sh)"
  depmod -b "$cache/root" "$kver"
fi
echo "KVER=$kver"
echo "ROOT=$cache/root"
