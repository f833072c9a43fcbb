#!/usr/bin/env bash
# The Debian packages of one build folder, as an integrator gets them:
#   package_test.sh BUILD_DIR ARCH WORK
# builds every package with cpack (CPackConfig.cmake of BUILD_DIR) into WORK,
# then checks each with dpkg-deb and lintian:
#   aarvis            the binaries, the conffile /etc/aarvis/config.toml (listed
#                     in conffiles, [paths] in /var/lib/aarvis), the asset
#                     folder, aarvis.service (Type=notify, WatchdogSec, the
#                     real-time limits, CPUAffinity = the config's rt_cpu), the
#                     maintainer scripts; on the build machine's own
#                     architecture the packaged aarvis-fw reads the packaged
#                     config and stops at the missing asset in /var/lib/aarvis
#                     without READY=1, and (as root) installs, keeps a
#                     conffile edit over a reinstall and purges in a scratch root
#   aarvis-libcamera  (when built) its binary and unit, Depends on aarvis
#   aarvis-ground     (host builds) the five ground tools, shlibs Depends
#   lintian           no error or warning that is not overridden (the
#                     overrides ship in the packages, each with its reason:
#                     docs/building.md, "Packages")
# Prints "package: PASS|FAIL <check>" lines; exits 1 on any FAIL.
set -uo pipefail
build=$1 arch=$2 work=$3
fails=0
pass() { echo "package: PASS $*"; }
fail() { echo "package: FAIL $*"; fails=$((fails + 1)); }
need() { command -v "$1" >/dev/null 2>&1 || { echo "package: FAIL $1 not installed (toolchains/bootstrap-debian12.sh)"; exit 1; }; }
need cpack; need dpkg-deb; need lintian

rm -rf "$work" && mkdir -p "$work"
if ! cpack --config "$build/CPackConfig.cmake" -B "$work/out" >"$work/cpack.log" 2>&1; then
  cat "$work/cpack.log"
  fail "cpack: see $work/cpack.log"
  exit 1
fi
version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
components=";$(sed -n 's/^set(CPACK_COMPONENTS_ALL "\(.*\)")$/\1/p' "$build/CPackConfig.cmake");"
built() { case $components in *";$1;"*) return 0 ;; esac; return 1; }
deb() { echo "$work/out/$1_${version}_${arch}.deb"; }

# field PKG FIELD -> the control field's value
field() { dpkg-deb -f "$(deb "$1")" "$2"; }
# has PKG PATH -> the package's data holds ./PATH
has() { dpkg-deb -c "$(deb "$1")" | awk '{print $6}' | grep -qx "\.$2"; }
unpack() { rm -rf "$work/$1" && dpkg-deb -R "$(deb "$1")" "$work/$1"; }

check_common() {
  local p=$1
  if [ ! -f "$(deb "$p")" ]; then fail "$p: no $(basename "$(deb "$p")") in $work/out"; return 1; fi
  [ "$(field "$p" Package)" = "$p" ] && [ "$(field "$p" Architecture)" = "$arch" ] &&
    [ "$(field "$p" Version)" = "$version" ] && pass "$p: control $p $version $arch" ||
    fail "$p: control fields: $(dpkg-deb -f "$(deb "$p")" Package Version Architecture | tr '\n' ' ')"
  for f in /usr/share/doc/$p/copyright /usr/share/doc/$p/changelog.gz; do
    has "$p" "$f" || fail "$p: no $f"
  done
  unpack "$p"
}

check_lintian() {
  local p=$1 out rc
  # Every tag, overridden ones as "O:" with their reason ("N:"); the verdict is
  # no E: or W: line that is not overridden (--show-overrides makes lintian
  # exit 2 for overridden tags too, so its exit code only tells a crash).
  out=$(lintian -I --tag-display-limit 0 --show-overrides "$(deb "$p")" 2>&1)
  rc=$?
  echo "$out" | grep -v 'running with root privileges' | sed "s/^/  lintian $p: /"
  if [ $rc -ne 0 ] && [ $rc -ne 2 ]; then
    fail "$p: lintian exit $rc"
  elif echo "$out" | grep -q '^[EW]: '; then
    fail "$p: lintian errors or warnings (above): fix them or override them with the reason"
  else
    pass "$p: lintian ($(echo "$out" | grep -c '^O: ') overridden, $(echo "$out" | grep -c '^[IP]: ') info)"
  fi
}

# dpkg --root into a scratch root with only a shell in it: the maintainer
# scripts run there (chrooted) and must succeed without systemd; an edit of
# the conffile survives a reinstall; a purge removes the conffile and the
# binaries but keeps the box's assets in /var/lib/aarvis.
check_install() {
  local r=$work/root p=aarvis l
  rm -rf "$r" && mkdir -p "$r/bin" "$r/dev" "$r/tmp" "$r/var/lib/dpkg/info" "$r/var/lib/dpkg/updates"
  cp /bin/sh "$r/bin/sh"
  for l in $(ldd /bin/sh | grep -o '/[^ ]*'); do mkdir -p "$r$(dirname "$l")" && cp "$l" "$r$l"; done
  mknod -m 666 "$r/dev/null" c 1 3
  touch "$r/var/lib/dpkg/status" "$r/var/lib/dpkg/available"
  local dp="dpkg --root=$r --force-depends --force-not-root"
  if ! $dp -i "$(deb $p)" >"$work/install.log" 2>&1; then fail "$p: dpkg -i into a scratch root: $(tail -3 "$work/install.log")"; return; fi
  dpkg --root="$r" -s $p | grep -qx 'Status: install ok installed' || { fail "$p: not installed after dpkg -i"; return; }
  sed -i 's/^node_id = .*/node_id = 7/' "$r/etc/aarvis/config.toml"
  echo "box calibration" >"$r/var/lib/aarvis/calibration.yaml"
  $dp -i "$(deb $p)" >>"$work/install.log" 2>&1 || { fail "$p: reinstall: $(tail -3 "$work/install.log")"; return; }
  grep -qx 'node_id = 7' "$r/etc/aarvis/config.toml" || { fail "$p: the conffile edit was lost on reinstall"; return; }
  $dp --purge $p >>"$work/install.log" 2>&1 || { fail "$p: purge: $(tail -3 "$work/install.log")"; return; }
  if [ -e "$r/etc/aarvis/config.toml" ] || [ -e "$r/usr/bin/aarvis-fw" ]; then fail "$p: purge left the package's files"; return; fi
  [ -f "$r/var/lib/aarvis/calibration.yaml" ] || { fail "$p: purge removed the box's assets"; return; }
  pass "$p: dpkg -i / reinstall / purge in a scratch root (scripts ok, conffile edit kept, assets kept)"
}

# --- aarvis: the board's package
p=aarvis
if check_common $p; then
  root=$work/$p
  for f in /usr/bin/aarvis-fw /usr/bin/aarvis-canmon /etc/aarvis/config.toml \
           /usr/share/man/man1/aarvis-fw.1.gz /usr/share/man/man1/aarvis-canmon.1.gz \
           /lib/systemd/system/aarvis.service /var/lib/aarvis/ /usr/share/doc/aarvis/target.md; do
    has $p "$f" || fail "$p: $f missing"
  done
  [ -x "$root/usr/bin/aarvis-fw" ] && [ -x "$root/usr/bin/aarvis-canmon" ] && pass "$p: binaries" ||
    fail "$p: binaries not executable"
  grep -qx /etc/aarvis/config.toml "$root/DEBIAN/conffiles" && pass "$p: conffile /etc/aarvis/config.toml" ||
    fail "$p: /etc/aarvis/config.toml not in DEBIAN/conffiles"
  cfg=$root/etc/aarvis/config.toml
  bad=$(grep -E '^(calibration|probe_mask|templates|drogue_model) = "' "$cfg" |
        grep -v -e '= "/var/lib/aarvis/' -e '^drogue_model = "templates"')
  [ -z "$bad" ] && pass "$p: config [paths] in /var/lib/aarvis" || fail "$p: config paths outside /var/lib/aarvis: $bad"
  unit=$root/lib/systemd/system/aarvis.service
  rt_cpu=$(sed -n 's/^rt_cpu = \(-\{0,1\}[0-9]*\).*/\1/p' "$cfg")
  prio=$(sed -n 's/^rt_fifo_priority = \([0-9]*\).*/\1/p' "$cfg")
  ok=1
  for line in Type=notify NotifyAccess=main WatchdogSec=1s Restart=on-failure LimitMEMLOCK=infinity \
              StartLimitBurst=10 StartLimitIntervalSec=120 "LimitRTPRIO=$prio" \
              "ExecStart=/usr/bin/aarvis-fw --board arm64-mc --config /etc/aarvis/config.toml"; do
    grep -qxF "$line" "$unit" || { fail "$p: aarvis.service has no '$line'"; ok=0; }
  done
  if [ "$rt_cpu" -ge 0 ]; then
    grep -qx "CPUAffinity=$rt_cpu" "$unit" || { fail "$p: CPUAffinity is not the config's rt_cpu $rt_cpu"; ok=0; }
  fi
  [ $ok = 1 ] && pass "$p: aarvis.service (notify, watchdog, restart, RT limits, CPUAffinity=$rt_cpu)"
  if command -v systemd-analyze >/dev/null 2>&1; then
    # Unit syntax; the ExecStart binary is looked up on this machine, not in the package.
    v=$(systemd-analyze verify "$unit" 2>&1 | grep -v 'is not executable: No such file')
    [ -z "$v" ] && pass "$p: systemd-analyze verify" || fail "$p: systemd-analyze verify: $v"
  fi
  for s in postinst prerm postrm; do
    sh -n "$root/DEBIAN/$s" || fail "$p: DEBIAN/$s: shell syntax"
  done
  if [ "$(dpkg --print-architecture)" = "$arch" ]; then
    # The packaged firmware reads the packaged config strictly and looks for
    # the assets where the package says they are.
    # Run as the unit runs it, with a notify socket: a failed init must
    # exit 1 without READY=1 (systemd then counts a failed start).
    msg=$(python3 - "$root/usr/bin/aarvis-fw" "$cfg" <<'PY'
import os, socket, subprocess, sys
name = "\0aarvis-package-test-%d" % os.getpid()
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(name)
env = dict(os.environ, NOTIFY_SOCKET="@" + name[1:], WATCHDOG_USEC="1000000")
r = subprocess.run([sys.argv[1], "--board", "arm64-mc", "--config", sys.argv[2], "--no-rt"],
                   env=env, capture_output=True, text=True, timeout=60)
s.setblocking(False)
got = []
while True:
    try:
        got.append(s.recv(512).decode())
    except BlockingIOError:
        break
print("exit=%d notify=%s" % (r.returncode, "|".join(got) or "none"))
print(r.stdout + r.stderr)
PY
)
    if echo "$msg" | head -1 | grep -qx 'exit=1 notify=none' &&
       echo "$msg" | grep -q '/var/lib/aarvis/calibration.yaml'; then
      pass "$p: aarvis-fw reads the installed config (stops at /var/lib/aarvis/calibration.yaml, no READY=1)"
    else
      fail "$p: aarvis-fw on the installed config: $msg"
    fi
  fi
  if [ "$(dpkg --print-architecture)" = "$arch" ] && [ "$(id -u)" = 0 ]; then
    check_install
  else
    echo "package: SKIP aarvis: install into a scratch root (needs root and the build machine's architecture)"
  fi
  check_lintian $p
fi

# --- aarvis-libcamera, when the variant is built
if built libcamera; then
  p=aarvis-libcamera
  if check_common $p; then
    for f in /usr/bin/aarvis-fw-libcamera /lib/systemd/system/aarvis-libcamera.service \
             /usr/share/man/man1/aarvis-fw-libcamera.1.gz; do
      has $p "$f" || fail "$p: $f missing"
    done
    field $p Depends | grep -q "aarvis (= $version)" && field $p Depends | grep -q libcamera &&
      pass "$p: Depends $(field $p Depends)" || fail "$p: Depends: $(field $p Depends)"
    grep -qx 'Conflicts=aarvis.service' "$work/$p/lib/systemd/system/aarvis-libcamera.service" &&
      pass "$p: unit conflicts with aarvis.service" || fail "$p: unit does not conflict with aarvis.service"
    check_lintian $p
  fi
fi

# --- aarvis-ground, in host builds
if built ground; then
  p=aarvis-ground
  if check_common $p; then
    ok=1
    for t in aarvis-replay aarvis-calib aarvis-template aarvis-sim aarvis-canmon; do
      [ -x "$work/$p/usr/bin/$t" ] || { fail "$p: /usr/bin/$t missing"; ok=0; }
      has $p /usr/share/man/man1/$t.1.gz || { fail "$p: no manual page $t.1.gz"; ok=0; }
    done
    [ $ok = 1 ] && pass "$p: the five ground tools and their manual pages"
    field $p Depends | grep -q 'libc6' && pass "$p: Depends $(field $p Depends)" ||
      fail "$p: no shlibs Depends: $(field $p Depends)"
    check_lintian $p
  fi
fi

if [ $fails -ne 0 ]; then
  echo "package: FAIL ($fails checks)"
  exit 1
fi
echo "package: all checks passed"
