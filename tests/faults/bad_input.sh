#!/usr/bin/env bash
# Bad-input catalogue (docs/faults.md): runs a real executable on one
# broken input and requires
#   - a non-zero exit that is not a crash (exit code 1..125, no signal),
#   - no sanitizer report,
#   - the expected message (file and field named: an extended regex),
#   - that no loop started (no summary printed).
#
#   tests/faults/bad_input.sh setup BUILD_DIR SOURCE_DIR WORK
#       renders the base scenario (aarvis-sim x-400, 0.2 s) into WORK/base
#   tests/faults/bad_input.sh CASE BUILD_DIR SOURCE_DIR WORK
#       copies WORK/base to WORK/CASE, breaks one input, runs the tool
set -uo pipefail
case_name=${1:?usage: bad_input.sh CASE|setup BUILD_DIR SOURCE_DIR WORK}
build=${2:?}
src=${3:?}
work=${4:?}
fw=$build/bsp/host-sim/aarvis-fw
sim=$build/tests/sim/scene/aarvis-sim
replay=$build/firmware/gse/replay/aarvis-replay
canmon=$build/firmware/gse/canmon/aarvis-canmon
base=$work/base

if [ "$case_name" = setup ]; then
  rm -rf "$base"
  mkdir -p "$work"
  exec "$sim" x-400 --rate 60 --duration 0.2 --out "$base" >/dev/null
fi

dir=$work/$case_name
rm -rf "$dir"
cp -r "$base" "$dir"
cfg=$dir/config.toml
cp "$src/bsp/host-sim/config.toml" "$cfg"
# The board file names {scenario}/... assets: run with --scenario $dir.
edit() { # edit 'sed expression' on the copied config
  sed -i -e "$1" "$cfg"
}
pgm() { # pgm FILE W H VALUE: a valid 8-bit PGM
  { printf 'P5\n%d %d\n255\n' "$2" "$3"; head -c $(($2 * $3)) /dev/zero | tr '\0' "\\$(printf '%03o' "$4")"; } >"$1"
}
run_fw() { "$fw" --board host-sim --scenario "$dir" --config "$cfg" --lockstep --quiet \
  --can-log "$dir/out.log" "$@"; }

expect=""
case $case_name in
  config_missing_key)
    edit '/^period_ns/d'
    expect="config.toml:[0-9]+: \[loop\] is missing key 'period_ns'"
    cmd=(run_fw) ;;
  config_unknown_key)
    edit 's/^period_ns = 16666667/period_ns = 16666667\nperod_ns = 1/'
    expect="config.toml:[0-9]+: unknown key 'loop.perod_ns'"
    cmd=(run_fw) ;;
  config_wrong_type)
    edit 's/^width = 640/width = "640"/'
    expect="config.toml:[0-9]+: 'camera.width' must be an integer, got a string"
    cmd=(run_fw) ;;
  config_nan)
    edit 's/^thr_a = 50.0/thr_a = nan/'
    expect="config.toml:[0-9]+: 'tracker.thr_a' must be a finite number"
    cmd=(run_fw) ;;
  config_out_of_range)
    edit 's/^thr_c_percent = 15.0/thr_c_percent = 150.0/'
    expect="config.toml:[0-9]+: 'tracker.thr_c_percent' = 150 is out of range \[0, 100\]"
    cmd=(run_fw) ;;
  config_tomlpp_assert)
    # The input that tripped toml++ 3.3's parse_value() assertion.
    printf 'x=0f%%--2---x 5\n' >>"$cfg"
    expect="config.toml:[0-9]+: TOML syntax error: malformed value"
    cmd=(run_fw) ;;
  config_missing_file)
    rm "$cfg"
    expect="config.toml: cannot open the configuration file"
    cmd=(run_fw) ;;
  calib_singular)
    sed -i -e 's/data: \[ 1080, 0\., 319\.5/data: [ 0, 0., 319.5/' "$dir/calib.yaml"
    expect="calib.yaml.*'camera_matrix' is singular"
    cmd=(run_fw) ;;
  mask_wrong_size)
    pgm "$dir/probe_mask.pgm" 64 48 0
    expect="probe_mask.pgm: probe mask is 64x48, the camera is 640x480"
    cmd=(run_fw) ;;
  templates_empty)
    rm -f "$dir"/templates/*
    expect="templates.*no \.pgm template"
    cmd=(run_fw) ;;
  template_too_large)
    pgm "$dir/templates/t99.pgm" 600 600 128
    expect="t99.pgm: 600x600 image exceeds the capacity"
    cmd=(run_fw) ;;
  pgm_truncated)
    head -c 5000 "$base/frames/000000.pgm" >"$dir/frames/000000.pgm"
    expect="frames/000000.pgm: .*(truncated|short|end of file)"
    cmd=(run_fw) ;;
  pgm_garbage)
    head -c 4096 /dev/urandom | tr -d 'P' >"$dir/probe_mask.pgm"
    expect="probe_mask.pgm: .*(not a|PGM|magic)"
    cmd=(run_fw) ;;
  raw_bad_size)
    head -c 1000 /dev/zero >"$dir/stream.raw"
    expect="stream.raw: 1000 bytes is not a multiple of one 640x480 Y8 frame"
    cmd=("$replay" --raw "$dir/stream.raw" --width 640 --height 480 --rate 60
         --calib "$dir/calib.yaml" --mask "$dir/probe_mask.pgm" --templates "$dir/templates"
         --out "$dir/replay" --no-pictures --quiet) ;;
  candump_canmon)
    printf '(0.000000) vcan0 300#F2A5D2040CFEFA00\n(0.016666 vcan0 300#F2A5\n' >"$dir/bad.log"
    expect="bad.log:2:"
    cmd=("$canmon" "$dir/bad.log") ;;
  candump_can_in)
    printf '(0.100000) vcan0 307#6003020000000000\nvcan0 307#60\n' >"$dir/bad.log"
    expect="bad.log:2: malformed candump line"
    cmd=(run_fw --can-in "$dir/bad.log") ;;
  fault_script_bad)
    printf 'camera_timeout 10 5\nbus_off 3 4\n' >"$dir/bad.faults"
    expect="bad.faults:2: unknown fault 'bus_off'"
    cmd=(run_fw --faults "$dir/bad.faults") ;;
  # ---- can-tools (issue 19): CAN log/input, firmware options, config keys, canmon ----
  can_in_directory)
    expect="$dir: the CAN input is a directory, not a regular file or a FIFO"
    cmd=(run_fw --can-in "$dir") ;;
  can_in_other_interface)
    printf '(0.100000) vcan0 307#6003020000000000\n(0.200000) can1 307#6003020000000000\n' >"$dir/cmds.log"
    expect="cmds.log:2: frame on interface 'can1', but this bus is 'vcan0' \(can.interface\)"
    cmd=(run_fw --can-in "$dir/cmds.log") ;;
  can_log_empty_path)
    expect="aarvis-fw: --can-log: empty value"
    cmd=(run_fw --can-log "") ;;
  can_log_fifo_no_reader)
    mkfifo "$dir/log.fifo"
    expect="log.fifo: cannot open the CAN log for writing \(a FIFO with no reader\)"
    cmd=(run_fw --can-log "$dir/log.fifo") ;;
  config_fifo)
    mkfifo "$dir/config.fifo"
    expect="config.fifo: the configuration file is a FIFO, not a regular file"
    cmd=(run_fw --config "$dir/config.fifo") ;;
  faults_fifo)
    mkfifo "$dir/faults.fifo"
    expect="faults.fifo: the fault script is a FIFO, not a regular file"
    cmd=(run_fw --faults "$dir/faults.fifo") ;;
  duration_out_of_range)
    expect="aarvis-fw: --duration: 1e300 s is out of range \(0, 2592000\] s"
    cmd=(run_fw --duration 1e300) ;;
  config_interface_blank)
    edit 's/^interface = "vcan0"/interface = "vcan 0"/'
    expect="config.toml:[0-9]+: 'can.interface' has character 0x20 at position 5"
    cmd=(run_fw) ;;
  config_interface_too_long)
    edit 's/^interface = "vcan0"/interface = "vcan0123456789ab"/'
    expect="config.toml:[0-9]+: 'can.interface' = \"vcan0123456789ab\" is 16 characters, more than Linux's 15"
    cmd=(run_fw) ;;
  config_other_board)
    edit 's/^name = "host-sim"/name = "arm64-mc"/'
    expect="config.toml:[0-9]+: 'board.name' = \"arm64-mc\": this configuration is for board arm64-mc, not host-sim"
    cmd=(run_fw) ;;
  canmon_base_id_octal)
    printf '(0.000000) vcan0 300#F2A5D2040CFEFA00\n' >"$dir/ok.log"
    expect="aarvis-canmon: --base-id '0600': a leading 0 is ambiguous \(octal\?\)"
    cmd=("$canmon" --base-id 0600 --fail-on-e2e "$dir/ok.log") ;;
  canmon_command_with_log)
    printf '(0.000000) vcan0 300#F2A5D2040CFEFA00\n' >"$dir/ok.log"
    expect="aarvis-canmon: --command writes a COMMAND frame and reads no log"
    cmd=("$canmon" --command track "$dir/ok.log") ;;
  # ---- end can-tools ----
  *)
    echo "bad_input.sh: unknown case '$case_name'" >&2
    exit 2 ;;
esac

out=$("${cmd[@]}" 2>&1)
rc=$?
echo "$out"
echo "-- exit code $rc"
fail=0
if [ "$rc" -eq 0 ]; then echo "FAIL: exit code 0"; fail=1; fi
if [ "$rc" -gt 125 ]; then echo "FAIL: killed by a signal / crash (exit $rc)"; fail=1; fi
if echo "$out" | grep -qE 'Sanitizer|runtime error|Assertion'; then echo "FAIL: sanitizer or assertion"; fail=1; fi
if ! echo "$out" | grep -qE "$expect"; then echo "FAIL: expected message /$expect/"; fail=1; fi
if echo "$out" | grep -qE '== aarvis-fw summary|CAN log: |^frames: |summary'; then
  echo "FAIL: a loop started"
  fail=1
fi
[ "$fail" -eq 0 ] && echo PASS
exit $fail
