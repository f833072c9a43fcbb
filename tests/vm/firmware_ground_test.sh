#!/usr/bin/env bash
# The firmware ground test on an emulated ARM mission computer:
# Debian's arm64 kernel in qemu-system-aarch64 (virt, Cortex-A72) with vcan,
# vivid and aarvis-fw on the arm64-mc board, installed from the project's
# arm64 package (cpack of this build, unpacked with dpkg-deb -x: busybox has
# no dpkg) and run from its installed paths. A slice
# of the simulator's `light` scenario is played into vivid's output node by
# vivid_feeder at the camera rate; the firmware captures it through the real
# V4L2 driver (YUYV, luma taken) and publishes through real SocketCAN on
# vcan0; Debian's candump -l records the bus; aarvis-canmon watches it live
# and sends COMMAND frames; aarvis-rx-fc, a flight controller's receive side
# built on the receiver library alone, syncs aarvis to its own clock with
# TIME_SYNC and logs what the FC would steer on. Faults: vcan0 down for 2 s, the feeder stopped
# for 2 s. On the host: aarvis-canmon decodes the log, aarvis-replay plays
# the same frames through the same pipeline, ground_check.py judges.
# The verdict comes from console markers and the recorded log, never from
# QEMU's exit code.
#
#   firmware_ground_test.sh --deb-build AARCH64_BUILD_DIR --feeder VIVID_FEEDER --rx-fc RX_FC_A64
#       --host-build DIR (host-release build: aarvis-sim, aarvis-replay, aarvis-canmon)
#       --cache DIR (Debian packages) --work DIR [--scenario DIR (pre-rendered)]
# Environment: AARVIS_VM_TIMEOUT (s, default 420), AARVIS_GROUND_RUN_S
# (firmware run, default 24), AARVIS_GROUND_SMP (guest CPUs, default 2).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
deb_build= feeder= rx_fc= host_build= cache= work= scenario=
while [ $# -gt 0 ]; do
  case $1 in
    --deb-build) deb_build=$2; shift 2 ;;
    --feeder) feeder=$2; shift 2 ;;
    --rx-fc) rx_fc=$2; shift 2 ;;
    --host-build) host_build=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    *) echo "ground: unknown argument $1" >&2; exit 2 ;;
  esac
done
fail() { echo "ground: FAIL: $*"; exit 1; }
[ -n "$deb_build" ] && [ -n "$feeder" ] && [ -n "$rx_fc" ] && [ -n "$host_build" ] && [ -n "$cache" ] && [ -n "$work" ] \
  || { echo "usage: see the head of $0" >&2; exit 2; }
mkdir -p "$work"
work=$(cd "$work" && pwd)

# 0. The firmware as an integrator installs it: the arm64 package `aarvis`
# of this build, unpacked into the guest's root.
[ -f "$deb_build/CPackConfig.cmake" ] || fail "$deb_build/CPackConfig.cmake not found (cmake --preset aarch64)"
rm -rf "$work/pkg" "$work/pkgroot"
# (every package of the build, as package_deb makes them; only `aarvis` goes in)
cpack --config "$deb_build/CPackConfig.cmake" -B "$work/pkg" >"$work/cpack.log" 2>&1 || { tail -5 "$work/cpack.log"; fail "cpack of the arm64 package failed ($work/cpack.log)"; }
deb=$(ls "$work/pkg"/aarvis_*_arm64.deb 2>/dev/null | head -n1)
[ -n "$deb" ] || fail "cpack wrote no aarvis_*_arm64.deb into $work/pkg"
pkgroot=$work/pkgroot
dpkg-deb -x "$deb" "$pkgroot" || fail "dpkg-deb -x $deb failed"
fw=$pkgroot/usr/bin/aarvis-fw
canmon=$pkgroot/usr/bin/aarvis-canmon
[ -f "$pkgroot/etc/aarvis/config.toml" ] || fail "$deb has no /etc/aarvis/config.toml"
echo "ground: installed $(basename "$deb") ($(dpkg-deb -c "$deb" | wc -l) entries) into the guest's root"
for b in "$fw" "$feeder" "$canmon" "$rx_fc"; do
  [ -f "$b" ] || fail "$b not built (cmake --build --preset aarch64)"
  file -b "$b" | grep -q "ARM aarch64.*statically linked" \
    || fail "$b is not a static aarch64 executable: $(file -b "$b")"
done
sim=$host_build/tests/sim/scene/aarvis-sim
replay=$host_build/firmware/gse/replay/aarvis-replay
hcanmon=$host_build/firmware/gse/canmon/aarvis-canmon
for b in "$replay" "$hcanmon"; do
  [ -x "$b" ] || fail "$b not found: the VM ground test decodes on the host with the host-release build (cmake --preset host-release && cmake --build --preset host-release), or set -DAARVIS_VM_HOST_BUILD=<build dir>"
done

fps=60
run_s=${AARVIS_GROUND_RUN_S:-38}
# The emulated A72 runs the vision pipeline several times slower than a
# real one (TCG, no KVM, a loaded build machine): the loop achieves ~8-15
# cycles/s instead of 60. The world is slowed down by this factor so that
# each processed cycle sees the next frame or the one after, as the 60 Hz
# loop does on the board (at 60 frames/s of world time the tracker would
# see 4-7 frames of motion per cycle, beyond its jump criterion). The
# camera (vivid) still runs at 60 Hz; only the content changes slower.
slowdown=${AARVIS_GROUND_SLOWDOWN:-5}
# The timeline (seconds after the firmware starts; the feeder runs from ~1.5 s
# before), after the tracker has locked: vcan0 down 2 s, the feed stopped
# 2 s, then standby / track / reset 4 s apart (each confirmed from STATUS_B).
can_down_at=10 can_down_s=2 gap_at=15 gap_s=2 cmd_at=21
[ "$run_s" -ge 38 ] || fail "AARVIS_GROUND_RUN_S=$run_s: the timeline needs >= 38 s"
# The flight controller (aarvis-rx-fc): its clock is the guest's monotonic
# clock + this offset (~34 h), so a SampleTime on aarvis's own clock cannot
# pass for a synced one; the residual of aarvis's offset is known exactly
# because both run on one kernel. Its timeout on the per-cycle messages is
# the ICD's 50 ms scaled like the coast time (the loop runs slowed down).
fc_clock_offset_us=123456789012
fc_timeout_ms=$((50 * slowdown))
# The slice of the light approach played: from 15 s, where the drogue is
# ~5 m out and closing. From its start (7.6 m, holding) the sensor tracks
# but publishes no valid fix (the protection level exceeds the alert limit
# beyond ~6.5 m, docs/integrity.md), so nothing in the VM would see one.
first=900
count=$(( (run_s + 8) * fps / slowdown ))   # the feeder starts ~1.5 s early, init takes ~2-4 s

# 1. The scenario: pre-rendered, or rendered here with the host aarvis-sim.
if [ -z "$scenario" ]; then
  scenario=$work/scenario-light
  if [ ! -f "$scenario/frames/$(printf %06d $((first + count - 1))).pgm" ] || [ "$sim" -nt "$scenario/scenario.txt" ]; then
    [ -x "$sim" ] || fail "$sim not found (host-release build) and no --scenario given"
    render_s=$(( (first + count) / fps + 1 ))
    echo "ground: rendering the first $render_s s of light at $fps Hz with $sim"
    rm -rf "$scenario"
    "$sim" light --out "$scenario" --rate "$fps" --duration "$render_s" >"$work/sim.log" 2>&1 \
      || { tail -5 "$work/sim.log"; fail "aarvis-sim light failed"; }
  fi
fi
for f in calib.yaml probe_mask.pgm templates; do
  [ -e "$scenario/$f" ] || fail "$scenario/$f missing (not an aarvis-sim scenario directory?)"
done

# 2. The frame disk (raw Y8, the same bytes the host replay plays).
frames=$work/frames.y8
stamp="$scenario $first $count $(stat -c %Y "$scenario/scenario.txt" 2>/dev/null || echo 0)"
if [ -f "$frames" ] && [ -f "$frames.stamp" ] && [ "$(head -n1 "$frames.stamp")" = "$stamp" ]; then
  read -r fw_w fw_h < <(tail -n1 "$frames.stamp")   # cached from a previous run
else
  rm -f "$frames.stamp"
  read -r fw_w fw_h < <(python3 "$here/mkframes.py" "$scenario" "$frames" "$first" "$count")
  printf '%s\n%s %s\n' "$stamp" "$fw_w" "$fw_h" >"$frames.stamp"
fi
echo "ground: $count frames ${fw_w}x${fw_h} from $scenario -> $frames ($(( $(stat -c %s "$frames") / 1048576 )) MiB)"

# 3. The board config: the package's conffile /etc/aarvis/config.toml, edited
# for the VM's devices as an integrator edits it, and the assets where its
# [paths] point (/var/lib/aarvis).
cfg=$pkgroot/etc/aarvis/config.toml
cp "$cfg" "$work/config.installed.toml"
sed -e 's/^camera_format = "GREY"/camera_format = "YUYV"/' \
    -e 's/^camera_input = -1/camera_input = 3/' \
    -e 's/^interface = "can0"/interface = "vcan0"/' \
    -e "s/^coast_time_ms = 500\$/coast_time_ms = $((500 * slowdown))/" \
    -e 's/^stale_frame_age_ms = 50$/stale_frame_age_ms = 250/' \
    -e 's/^enabled = false /enabled = true /' \
    "$work/config.installed.toml" >"$cfg"
# and the emulation's time scale: the world runs `slowdown` times slower, so
# the filter's coast time (world time) scales with it; the emulated kernel
# hands a frame to the loop ~50-150 ms after vivid stamped it (scheduling
# in TCG), so the stale-frame age is 250 ms instead of 50. The flight
# recorder is on (`full`, the package's default mode), so the host can play
# the guest's run again from what the firmware itself saw (step 7).
for k in 'camera_format = "YUYV"' 'camera_input = 3' 'interface = "vcan0"' "coast_time_ms = $((500 * slowdown))\$" 'stale_frame_age_ms = 250$' 'enabled = true ' 'mode = "full"$'; do
  grep -q "^$k" "$cfg" || fail "the packaged config.toml changed: could not set '$k' for the VM"
done
assets=$pkgroot/var/lib/aarvis
for k in calibration probe_mask templates; do
  dst=$(sed -n "s|^$k = \"\(/var/lib/aarvis/[^\"]*\)\".*|\1|p" "$cfg")
  [ -n "$dst" ] || fail "the packaged config's [paths] $k is not under /var/lib/aarvis"
  case $k in
    calibration) cp "$scenario/calib.yaml" "$pkgroot$dst" ;;
    probe_mask) cp "$scenario/probe_mask.pgm" "$pkgroot$dst" ;;
    templates) rm -rf "${pkgroot:?}$dst"; cp -r "$scenario/templates" "$pkgroot$dst" ;;
  esac
done
[ -d "$assets" ] || fail "the package has no /var/lib/aarvis"
cat >"$work/ground.env" <<EOF
RUN_S=$run_s
FPS=$fps
SLOWDOWN=$slowdown
FRAME_W=$fw_w
FRAME_H=$fw_h
FRAME_COUNT=$count
CAN_DOWN_AT=$can_down_at
CAN_DOWN_S=$can_down_s
GAP_AT=$gap_at
GAP_S=$gap_s
CMD_AT=$cmd_at
FC_CLOCK_OFFSET_US=$fc_clock_offset_us
FC_TIMEOUT_MS=$fc_timeout_ms
EOF

# 4. Debian's kernel, busybox, can-utils; the initramfs.
# Not eval "$(...)": that hides fetch_debian.sh's exit status (the test went
# on to "ROOT: unbound variable").
fetched=$("$here/fetch_debian.sh" "$cache") || { echo "ground: FAIL: fetch_debian.sh $cache failed (above)"; exit 1; }
eval "$fetched"   # KVER, ROOT
initrd=$work/ground.cpio.gz
"$here/mkinitramfs.sh" --root "$ROOT" --kver "$KVER" --out "$initrd" \
  --modules "vcan can-raw vivid virtio_blk virtio_mmio" --candump \
  --dir "$pkgroot:/" --bin "$feeder:/bin/vivid_feeder" --bin "$rx_fc:/bin/aarvis-rx-fc" \
  --file "$work/ground.env:/etc/aarvis/ground.env" \
  --guest "$here/guest/firmware_ground.sh"

# 5. Boot: the frames as one virtio disk, the results as another.
out=$work/results.img
rm -f "$out"
# (sparse: it holds the flight recording, ~300 KB a cycle in `full` mode)
printf 'AARVIS-OUT' >"$out"
truncate -s 512M "$out"
log=$work/ground_console.log
timeout_s=${AARVIS_VM_TIMEOUT:-420}
echo "ground: booting $KVER (qemu-system-aarch64 virt cortex-a72, ${AARVIS_GROUND_SMP:-2} CPUs), firmware ${run_s} s, console in $log"
t0=$(date +%s)
rc=0
AARVIS_VM_SMP=${AARVIS_GROUND_SMP:-2} AARVIS_VM_MEM=1024 \
"$here/boot_vm.sh" "$ROOT/boot/vmlinuz-$KVER" "$initrd" "$log" "$timeout_s" \
  -drive "file=$frames,format=raw,if=none,id=frames,readonly=on" -device virtio-blk-device,drive=frames \
  -drive "file=$out,format=raw,if=none,id=out" -device virtio-blk-device,drive=out || rc=$?
echo "ground: guest ran $(( $(date +%s) - t0 )) s, qemu exit $rc"
grep -E "AARVIS-GROUND|AARVIS-GUEST|aarvis-fw|aarvis rt|Kernel panic|Oops" "$log" | grep -v "AARVIS-FEED" | head -60 || true
[ "$rc" -ne 124 ] || fail "the guest did not power off within ${timeout_s} s"
[ "$rc" -eq 0 ] || { tail -20 "$log"; fail "qemu failed (exit $rc)"; }
grep -q "AARVIS-GROUND: DONE" "$log" || fail "no AARVIS-GROUND: DONE marker (the guest script stopped early)"
! grep -q "AARVIS-GROUND: FAIL" "$log" || fail "$(grep "AARVIS-GROUND: FAIL" "$log" | head -3)"

# 6. The recorded bus and the live monitor's output, from the results disk.
res=$work/results
rm -rf "$res"; mkdir -p "$res"
tar -xf "$out" -C "$res" || fail "no results archive on the results disk"
[ -s "$res/bus.log" ] || fail "the candump log is empty"
echo "ground: candump log $(wc -l <"$res/bus.log") frames; decoding with $hcanmon"
"$hcanmon" --csv "$work/bus.csv" "$res/bus.log" >"$work/canmon_summary.txt" 2>&1 \
  || { cat "$work/canmon_summary.txt"; fail "aarvis-canmon could not decode the candump log"; }
cat "$work/canmon_summary.txt"

# 7. The same frames through the same pipeline on the host (lock-step).
rm -rf "$work/replay"
"$replay" --raw "$frames" --width "$fw_w" --height "$fw_h" --rate "$fps" \
  --calib "$scenario/calib.yaml" --mask "$scenario/probe_mask.pgm" --templates "$scenario/templates" \
  --config "$src/bsp/host-sim/config.toml" --out "$work/replay" --no-pictures --quiet \
  >"$work/replay.log" 2>&1 || { tail -5 "$work/replay.log"; fail "aarvis-replay failed"; }

# 7b. The guest's flight recording, played on the host through this
# source's host build: the guest's configuration with its [paths] pointed at
# the host's copy of the same assets (so its hash differs, the summary says
# so), the clock, camera and CAN answers as the guest's devices gave them.
# Every CAN frame is compared with the recorded one (ground_check.py reads
# the summary and judges it against the candump log too).
[ -d "$res/recordings" ] && ls "$res/recordings"/*.arec >/dev/null 2>&1 \
  || fail "the guest wrote no flight recording ($res/recordings)"
rec_cfg=$work/config.recording-host.toml
sed -e "s|^calibration = \"/var/lib/aarvis/[^\"]*\"|calibration = \"$scenario/calib.yaml\"|" \
    -e "s|^probe_mask = \"/var/lib/aarvis/[^\"]*\"|probe_mask = \"$scenario/probe_mask.pgm\"|" \
    -e "s|^templates = \"/var/lib/aarvis/[^\"]*\"|templates = \"$scenario/templates\"|" \
    "$cfg" >"$rec_cfg"
! grep -Eq '^(calibration|probe_mask|templates|drogue_model) = "/var/lib/aarvis/' "$rec_cfg" \
  || fail "$rec_cfg: a [paths] key still names /var/lib/aarvis: $(grep -E '^(calibration|probe_mask|templates|drogue_model) = "/var/lib/aarvis/' "$rec_cfg" | head -1)"
rec_rc=0
"$replay" --recording "$res/recordings" --config "$rec_cfg" --quiet \
  --can-log "$work/replay_recording.candump.log" >"$work/replay_recording.txt" 2>&1 || rec_rc=$?
echo "ground: aarvis-replay --recording (exit $rec_rc):"
cat "$work/replay_recording.txt"
echo "$rec_rc" >"$work/replay_recording.rc"
rm -f "$out"   # the results are extracted; the disk image is up to 512 MiB

# 8. The verdict.
python3 "$here/ground_check.py" --console "$log" --bus-csv "$work/bus.csv" \
  --canmon-summary "$work/canmon_summary.txt" --live "$res/canmon_live.txt" \
  --replay "$work/replay/frames.csv" --fw-rc "$res/fw_rc" --fps "$fps" --slowdown "$slowdown" \
  --fc-csv "$res/fc.csv" --fc-summary "$res/fc_summary.txt" --fc-clock-offset-us "$fc_clock_offset_us" \
  --fc-timeout-ms "$fc_timeout_ms" --bus-log "$res/bus.log" \
  --recording-summary "$work/replay_recording.txt" --recording-rc "$work/replay_recording.rc" \
  --recording-can-log "$work/replay_recording.candump.log"
