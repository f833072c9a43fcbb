# Guest script of the firmware ground test (run by the initramfs /init).
# The emulated mission computer does what a ground-test engineer does on the
# real one: bus up, camera stimulus on, record the bus with candump -l,
# watch it live with aarvis-canmon, run aarvis-fw on the arm64-mc board,
# inject the faults, command the tracker, power off. The timeline comes from
# /etc/aarvis/ground.env (written by tests/vm/firmware_ground_test.sh); the
# host decides the verdict from the markers and the recorded log.
. /etc/aarvis/ground.env
say() { echo "AARVIS-GROUND: $*"; }
mark() { echo "AARVIS-GROUND-EVENT: $1 real=$(/bin/vivid_feeder --now)"; }

ip link add dev vcan0 type vcan && ip link set vcan0 up || { say "FAIL vcan0 set-up"; exit 1; }

# Disks: the result disk starts with AARVIS-OUT; the other holds the frames.
frames= out=
for d in /dev/vda /dev/vdb; do
  [ -b "$d" ] || continue
  if [ "$(head -c 10 "$d")" = AARVIS-OUT ]; then out=$d; else frames=$d; fi
done
[ -n "$frames" ] && [ -n "$out" ] || { say "FAIL disks: frames='$frames' out='$out' ($(ls /dev/vd* 2>&1))"; exit 1; }
say "frames on $frames, results to $out; video nodes: $(ls /dev/video* | tr '\n' ' ')"

mkdir -p /tmp/out /tmp/can
# Camera stimulus first (vivid loopback, frames chosen by time).
/bin/vivid_feeder /dev/video0 /dev/video1 "$frames" "$FRAME_W" "$FRAME_H" "$FRAME_COUNT" "$FPS" \
  --slowdown "$SLOWDOWN" &
feeder=$!
sleep 1

# The bus recording, as on the real board: candump -l (file
# candump-<date>.log), -D: keep recording when vcan0 goes down.
(cd /tmp/can && exec candump -l -D vcan0) &
candump_pid=$!
# The live monitor (line mode for the record; --view is for a terminal).
/usr/bin/aarvis-canmon --live vcan0 --lines >/tmp/out/canmon_live.txt 2>/tmp/out/canmon_live.err &
canmon_pid=$!
# The flight controller: TIME_SYNC at 10 Hz from its own clock, every frame
# through the receiver library, what it would steer on to fc.csv.
/bin/aarvis-rx-fc vcan0 --sync-hz 10 --clock-offset-us "$FC_CLOCK_OFFSET_US" \
  --timeout-ms "$FC_TIMEOUT_MS" --tick-ms 20 --csv /tmp/out/fc.csv >/tmp/out/fc_summary.txt 2>&1 &
fc_pid=$!
sleep 0.5

mark fw_start
/usr/bin/aarvis-fw --board arm64-mc --config /etc/aarvis/config.toml --duration "$RUN_S" &
fw=$!

# The timeline, in seconds after the firmware's start (uptime clock).
t_start=$(cut -d. -f1 /proc/uptime)
at() {  # at SECONDS: wait until then
  while [ $(( $(cut -d. -f1 /proc/uptime) - t_start )) -lt "$1" ]; do sleep 0.2; done
}
# (the marks bracket the outage: after "down" has taken effect, before "up")
at "$CAN_DOWN_AT"; ip link set vcan0 down; mark can_down
at $((CAN_DOWN_AT + CAN_DOWN_S)); mark can_up; ip link set vcan0 up
at "$GAP_AT"; kill -USR1 "$feeder"; mark feed_stop
at $((GAP_AT + GAP_S)); kill -USR1 "$feeder"; mark feed_resume
# Commanding from the ground station: aarvis-canmon sends the COMMAND and
# confirms it from the firmware's STATUS_B (exit 0 accepted).
for c in standby:$CMD_AT track:$((CMD_AT + 4)) reset:$((CMD_AT + 8)); do
  at "${c#*:}"; mark "cmd_${c%%:*}"
  /usr/bin/aarvis-canmon --live vcan0 --command "${c%%:*}"
  say "command ${c%%:*}: aarvis-canmon exit $?"
done
wait "$fw"
fw_rc=$?
mark fw_end
say "aarvis-fw exit $fw_rc"
sleep 0.3
kill -INT "$candump_pid" "$canmon_pid" "$fc_pid" 2>/dev/null
kill -TERM "$feeder" 2>/dev/null
wait "$candump_pid" "$canmon_pid" "$fc_pid" "$feeder" 2>/dev/null
cp /tmp/can/candump-*.log /tmp/out/bus.log 2>/dev/null || say "FAIL no candump log"
# The flight recorder's run (the installed config's [recorder] dir), moved
# a segment at a time (another file system: one segment's copy at a time in RAM).
mkdir -p /tmp/out/recordings
for f in /var/lib/aarvis/recordings/*.arec; do
  [ -f "$f" ] && mv "$f" /tmp/out/recordings/
done
say "recording: $(ls /tmp/out/recordings | wc -l) segments, $(du -k /tmp/out/recordings | tail -n1 | cut -f1) KiB"
echo "$fw_rc" >/tmp/out/fw_rc
say "candump log: $(wc -l </tmp/out/bus.log) lines; canmon live: $(wc -l </tmp/out/canmon_live.txt) lines"
echo "AARVIS-GROUND-CANMON-BEGIN"
cat /tmp/out/canmon_live.err
tail -n 25 /tmp/out/canmon_live.txt
echo "AARVIS-GROUND-CANMON-END"
echo "AARVIS-GROUND-FC-BEGIN"
cat /tmp/out/fc_summary.txt
echo "AARVIS-GROUND-FC-END"
# The results go to the second disk as a tar archive (read on the host).
(cd /tmp/out && tar -cf "$out" .) && sync && say "results written ($(du -k /tmp/out | tail -n1 | cut -f1) KiB)"
say "DONE"
