#!/usr/bin/env bash
# Host test of the VM cache's fetch (issue 19 item 23): two fetch_debian.sh
# runs on one empty cache at once, as `ctest -L vm -j2` starts hal_linux_vm
# and libcamera_vm, with apt-get, apt-cache, dpkg and depmod replaced by
# fakes (no network, no Debian archive). The fake download of the first
# package waits (up to 5 s) for a second download to start beside it, so
# unlocked runs overlap every time. Passes when each package was downloaded
# once, no two downloads overlapped, no partial package was unpacked and
# both runs printed KVER and ROOT.
#   tests/vm/fetch_lock_test.sh WORK_DIR
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${1:?usage: fetch_lock_test.sh WORK_DIR}
rm -rf "$work"
mkdir -p "$work/bin" "$work/state" "$work/cache"
work=$(cd "$work" && pwd)
state=$work/state
kver=6.1.0-99-arm64

cat >"$work/bin/apt-cache" <<FAKE
#!/usr/bin/env bash
case \$1 in
  depends) echo "linux-image-arm64:arm64"; echo "  Depends: linux-image-$kver" ;;
  policy) echo "\$2:"; echo "  Installed: (none)"; echo "  Candidate: 1.0" ;;
esac
FAKE
cat >"$work/bin/apt-get" <<FAKE
#!/usr/bin/env bash
# fake apt-get download PKG=VER: writes NAME_VER_arm64.deb in the current
# folder, line by line, ending with END (a whole package).
[ "\$1" = download ] || exit 0
shift; [ "\$1" = -q ] && shift
spec=\$1; pkg=\${spec%%=*}; name=\${pkg%%:*}; ver=\${spec#*=}
echo "\$name" >>"$state/downloads"
mine=0
if mkdir "$state/busy" 2>/dev/null; then mine=1; else echo "\$name" >>"$state/overlaps"; fi
if mkdir "$state/first" 2>/dev/null; then
  for _ in \$(seq 50); do [ -e "$state/overlaps" ] && break; sleep 0.1; done
fi
deb=\${name}_\${ver}_arm64.deb
case \$name in
  linux-image-*) files="boot/vmlinuz-$kver lib/modules/$kver/kernel/vcan.ko" ;;
  busybox-static) files="bin/busybox" ;;
  can-utils) files="usr/bin/candump" ;;
esac
: >"\$deb"
for f in \$files; do echo "\$f" >>"\$deb"; sleep 0.2; done
echo END >>"\$deb"
[ "\$mine" -eq 1 ] && rmdir "$state/busy"
exit 0
FAKE
cat >"$work/bin/dpkg" <<FAKE
#!/usr/bin/env bash
# fake dpkg: --print-foreign-architectures; -x DEB DIR unpacks a whole fake
# package (refuses one without its END line, as xz does a cut .deb).
case \$1 in
  --print-foreign-architectures) echo arm64 ;;
  -x)
    [ "\$(tail -n1 "\$2" 2>/dev/null)" = END ] \\
      || { echo "dpkg-deb: lzma error: Unexpected EOF in \$2" >&2; echo "\$2" >>"$state/partial"; exit 2; }
    while read -r f; do
      [ "\$f" = END ] && continue
      mkdir -p "\$3/\${f%/*}" && : >"\$3/\$f" && chmod 755 "\$3/\$f"
    done <"\$2" ;;
esac
FAKE
cat >"$work/bin/depmod" <<FAKE
#!/usr/bin/env bash
# fake depmod -b ROOT KVER
echo "kernel/vcan.ko:" >"\$2/lib/modules/\$3/modules.dep"
FAKE
chmod 755 "$work/bin"/*

export PATH=$work/bin:$PATH
"$here/fetch_debian.sh" "$work/cache" >"$work/a.out" 2>"$work/a.err" &
a=$!
"$here/fetch_debian.sh" "$work/cache" >"$work/b.out" 2>"$work/b.err" &
b=$!
wait "$a"; ra=$?
wait "$b"; rb=$?

fail=0
for r in a b; do
  echo "-- run $r:"; cat "$work/$r.err" "$work/$r.out"
done
[ "$ra" -eq 0 ] && [ "$rb" -eq 0 ] || { echo "FAIL: exit codes $ra, $rb"; fail=1; }
for r in a b; do
  grep -qx "KVER=$kver" "$work/$r.out" && grep -qx "ROOT=$work/cache/root" "$work/$r.out" \
    || { echo "FAIL: run $r printed no KVER/ROOT"; fail=1; }
done
if [ -e "$state/overlaps" ]; then echo "FAIL: downloads overlapped: $(tr '\n' ' ' <"$state/overlaps")"; fail=1; fi
if [ -e "$state/partial" ]; then echo "FAIL: a partial package was unpacked"; fail=1; fi
for p in "linux-image-$kver" busybox-static can-utils; do
  n=$(grep -cx "$p" "$state/downloads" 2>/dev/null || true)
  [ "$n" = 1 ] || { echo "FAIL: $p downloaded ${n:-0} times, expected once"; fail=1; }
done
[ -z "$(ls -A "$work/cache/debs" | grep -v '\.unpacked$')" ] \
  || { echo "FAIL: debs/ keeps $(ls -A "$work/cache/debs" | tr '\n' ' ')"; fail=1; }
[ "$fail" -eq 0 ] && echo PASS
exit $fail
