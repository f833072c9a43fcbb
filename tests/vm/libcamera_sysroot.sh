#!/usr/bin/env bash
# The arm64 libcamera sysroot for the aarch64 build and the VM test: Debian
# 12's arm64 libcamera packages and their runtime dependencies, downloaded
# with `apt-get download` and unpacked with `dpkg -x` into a folder of the
# build tree. Nothing is installed: `libcamera-dev:arm64` through multiarch
# would drag the build machine's libc6 and systemd along. libc6, libstdc++6
# and libgcc-s1 come from the cross toolchain (/usr/aarch64-linux-gnu, the
# same Debian versions).
#   libcamera_sysroot.sh SYSROOT       (idempotent; a rerun with everything
#                                       unpacked and the same versions is fast)
# A package the archive does not offer fails with a message that names it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=${1:?usage: libcamera_sysroot.sh SYSROOT}
# shellcheck disable=SC2034 # used by libcamera_debs.sh
deb_tag=libcamera-sysroot
# shellcheck source=libcamera_debs.sh
. "$here/libcamera_debs.sh"
mkdir -p "$root"
root=$(cd "$root" && pwd)
dpkg --print-foreign-architectures | grep -qx arm64 \
  || deb_die "dpkg has no 'arm64' architecture: run toolchains/bootstrap-debian12.sh (dpkg --add-architecture arm64; apt-get update)"

# libcamera0.0.3 is the runtime of Debian 12 (0.0.3-6): name it from the
# -dev package's dependency, so a renamed runtime is still found.
runtime=$(apt-cache depends libcamera-dev:arm64 2>/dev/null \
  | sed -n 's/^ *Depends: \(libcamera0[^:]*\)\(:arm64\)\?$/\1/p' | head -n1)
[ -n "$runtime" ] || runtime=libcamera0.0.3
pkgs="libcamera-dev $runtime libcamera-ipa"
# The runtime dependencies (recursive), minus what the cross toolchain has.
deps=$(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
         --no-breaks --no-replaces --no-enhances "$runtime:arm64" "libcamera-ipa:arm64" 2>/dev/null \
       | sed -n 's/^\([a-z0-9][a-z0-9.+-]*\):arm64$/\1/p' | sort -u || true)
[ -n "$deps" ] || deb_die "apt-cache depends $runtime:arm64 found nothing: no arm64 apt lists? (apt-get update)"
for d in $deps; do
  case $d in
    libc6|libstdc++6|libgcc-s1|gcc-12-base|libcrypt1|debconf|libc-bin) ;;
    *) case " $pkgs " in *" $d "*) ;; *) pkgs="$pkgs $d" ;; esac ;;
  esac
done
specs=()
for p in $pkgs; do specs+=("$p:arm64"); done
deb_fetch_all "$root" "$root/.debs" "${specs[@]}"
lib=$root/usr/lib/aarch64-linux-gnu
[ -f "$root/usr/include/libcamera/libcamera/camera_manager.h" ] || deb_die "libcamera-dev:arm64 unpacked without usr/include/libcamera"
[ -e "$lib/libcamera.so" ] && [ -e "$lib/libcamera-base.so" ] || deb_die "libcamera-dev:arm64 unpacked without libcamera.so/libcamera-base.so"
ls "$lib"/libcamera/ipa_vimc.so >/dev/null 2>&1 || deb_die "libcamera-ipa:arm64 unpacked without libcamera/ipa_vimc.so"
echo "$pkgs" | tr ' ' '\n' >"$root/.packages"
echo "LIBCAMERA_SYSROOT=$root"
