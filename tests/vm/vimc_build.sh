#!/usr/bin/env bash
# Builds Debian's vimc virtual camera driver (drivers/media/test-drivers/vimc)
# out of tree as an arm64 module for the guest kernel: Debian's arm64 kernel
# is built without CONFIG_VIDEO_VIMC, but ships everything vimc needs
# (videodev, mc, videobuf2, v4l2-tpg). From Debian's archive, unpacked with
# dpkg -x (nothing is installed):
#   linux-source-<series>                 only the vimc folder is kept
#   linux-headers-<kver>:arm64            the arm64 config, Module.symvers
#   linux-headers-<abi>-common            the kernel headers, Kbuild makefiles
#   linux-kbuild-<series>                 fixdep/modpost (host tools, amd64)
# The module is cached by kernel version; a rerun only prints its path.
#   vimc_build.sh CACHE_DIR KVER      prints VIMC_KO=<path>
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=${1:?usage: vimc_build.sh CACHE_DIR KVER}
kver=${2:?usage: vimc_build.sh CACHE_DIR KVER}
# shellcheck disable=SC2034 # used by libcamera_debs.sh
deb_tag=vimc-build
# shellcheck source=libcamera_debs.sh
. "$here/libcamera_debs.sh"
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)
out=$cache/vimc-$kver/vimc.ko
if [ -s "$out" ]; then echo "VIMC_KO=$out"; exit 0; fi
# One build at a time per cache (the source, the build folder and the
# stamps are shared); a waiting run then finds the module.
# shellcheck source=cache_lock.sh
. "$here/cache_lock.sh"
vm_cache_lock "$cache" vimc_build
if [ -s "$out" ]; then echo "VIMC_KO=$out"; exit 0; fi

flavour=${kver##*-}            # arm64
abi=${kver%-"$flavour"}        # 6.1.0-58
series=$(echo "$kver" | cut -d. -f1-2)   # 6.1
[ "$flavour" = arm64 ] || deb_die "kernel $kver is not an arm64 flavour"
command -v aarch64-linux-gnu-gcc >/dev/null || deb_die "aarch64-linux-gnu-gcc not found: install gcc-aarch64-linux-gnu (toolchains/bootstrap-debian12.sh)"
for t in make xz bc; do
  command -v "$t" >/dev/null || [ "$t" = bc ] || deb_die "$t not found (build-essential, xz-utils)"
done

src=$cache/kernel-src
stamps=$cache/debs
# The headers and kbuild must be those of the running kernel's build; the
# source only needs to be the same series (the vimc folder).
kpkg_ver=$(deb_candidate "linux-image-$kver:arm64")
[ -n "$kpkg_ver" ] || deb_die "Debian package linux-image-$kver:arm64 has no candidate version: the kernel moved on (rerun to pick the new one) or the arm64 lists are missing"
hdr_ver=$kpkg_ver
deb_fetch_all "$src" "$stamps" "linux-headers-$kver:arm64=$hdr_ver" \
  "linux-headers-$abi-common=$hdr_ver" "linux-kbuild-$series=$hdr_ver"

vimc_src=$cache/vimc-src-$series
if [ ! -f "$vimc_src/Makefile" ]; then
  tmp=$cache/linux-source.tmp
  rm -rf "$tmp"
  deb_log "linux-source-$series is ~140 MB: downloaded once, only the vimc sources are kept"
  deb_fetch_all "$tmp" "$tmp/stamps" "linux-source-$series=$hdr_ver"
  tarball=$(ls "$tmp"/usr/src/linux-source-"$series".tar.* 2>/dev/null | head -n1)
  [ -n "$tarball" ] || deb_die "linux-source-$series unpacked without usr/src/linux-source-$series.tar.*"
  mkdir -p "$tmp/x"
  member=linux-source-$series/drivers/media/test-drivers/vimc
  # Stream the tarball and stop right after the vimc folder (a subtree is
  # contiguous in a tar archive): ~40 % less xz decompression than tar -x.
  python3 - "$tarball" "$member" "$tmp/x" <<'PY' || true
import sys, tarfile
tarball, prefix, dest = sys.argv[1:4]
with tarfile.open(tarball, "r|*") as t:
    seen = False
    for m in t:
        if m.name == prefix or m.name.startswith(prefix + "/"):
            seen = True
            t.extract(m, dest)
        elif seen:
            break
PY
  if [ ! -f "$tmp/x/$member/Makefile" ]; then
    tar -xf "$tarball" -C "$tmp/x" "$member" \
      || deb_die "linux-source-$series: no drivers/media/test-drivers/vimc in $tarball"
  fi
  rm -rf "$vimc_src"
  mv "$tmp/x/linux-source-$series/drivers/media/test-drivers/vimc" "$vimc_src"
  rm -rf "$tmp"
fi

hdir=$src/usr/src/linux-headers-$kver
[ -f "$hdir/Makefile" ] || deb_die "linux-headers-$kver:arm64 unpacked without usr/src/linux-headers-$kver/Makefile"
# The headers' Makefile includes the common tree by its absolute /usr/src
# path: point it at the unpacked copy.
sed -i "s|^include /usr/src/|include $src/usr/src/|" "$hdir/Makefile"
build=$cache/vimc-build-$kver
rm -rf "$build"
cp -r "$vimc_src" "$build"
deb_log "building vimc.ko for $kver"
make -s -C "$hdir" M="$build" CONFIG_VIDEO_VIMC=m \
  DEB_BUILD_ARCH=amd64 DEB_HOST_ARCH=arm64 DEB_HOST_GNU_TYPE=aarch64-linux-gnu \
  -j"$(nproc)" modules >&2 || deb_die "building vimc.ko against linux-headers-$kver failed"
[ -s "$build/vimc.ko" ] || deb_die "the vimc build made no vimc.ko"
mkdir -p "${out%/*}"
cp "$build/vimc.ko" "$out.tmp" && mv -f "$out.tmp" "$out"   # whole or absent
rm -rf "$build"
echo "VIMC_KO=$out"
