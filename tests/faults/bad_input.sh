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
  # --- sim-tools (issue 19: aarvis-sim output folder and options, truth.csv, templates) ---
  sim_out_not_ours)
    # A folder aarvis-sim did not write: refused, nothing in it touched.
    mkdir -p "$dir/notes" && echo keep >"$dir/notes/log.txt"
    expect="notes: the folder is not empty and not an aarvis-sim output"
    cmd=("$sim" x-400 --duration 0.1 --out "$dir/notes") ;;
  sim_out_foreign_frame)
    # The base is aarvis-sim's 12-frame output; frame 99 is not its own.
    cp "$dir/frames/000000.pgm" "$dir/frames/000099.pgm"
    expect="frames/000099.pgm: not written by aarvis-sim"
    cmd=("$sim" x-400 --duration 0.1 --out "$dir") ;;
  sim_seed_range)
    expect="aarvis-sim: --seed: '99999999999999999999999' is out of range 0 \.\. 18446744073709551615"
    cmd=("$sim" x-400 --seed 99999999999999999999999 --out "$dir/s") ;;
  sim_duration_range)
    expect="aarvis-sim: --duration: '1e300' is out of range \(0, 3600\] s"
    cmd=("$sim" x-400 --duration 1e300 --out "$dir/s") ;;
  sim_duration_nan)
    expect="aarvis-sim: --duration: not a decimal number: 'nan'"
    cmd=("$sim" x-400 --duration nan --out "$dir/s") ;;
  truth_duplicate_frame)
    # Frame 1's row twice (the second used to replace the first's truth).
    sed -e '3p' "$dir/truth.csv" >"$dir/dup.csv"
    expect="dup.csv:4: frame 1 repeats \(first on line 3\)"
    cmd=("$replay" "$dir" --truth "$dir/dup.csv" --out "$dir.replay" --no-pictures --quiet) ;;
  template_check_bad_size)
    expect="frame size '0' x '-5': FRAME_W FRAME_H must be even integers, 2\.\.1280 x 2\.\.1024"
    cmd=("$build/firmware/gse/template_tool/aarvis-template" check "$dir/templates" 0 -5) ;;
  template_crop_tiny)
    expect="ROI 1x1 is smaller than 12 px a side \(2 x coarse_min_side 6"
    cmd=("$build/firmware/gse/template_tool/aarvis-template" crop "$dir/frames/000000.pgm"
         10 10 1 1 "$dir/tiny.pgm") ;;
  template_refused_reason)
    # 380 px is within the 512 px limit; a flat one is refused, saying why.
    pgm "$dir/templates/t99.pgm" 380 380 128
    expect="t99.pgm +380x380 .*REFUSED: flat"
    cmd=("$build/firmware/gse/template_tool/aarvis-template" check "$dir/templates") ;;
  # --- end sim-tools ---
  # --- Calibration: sanity at load, input bounds, aarvis-calib's command
  # line (calib-sanity; issue 18 item 3, issue 19 items 12, 13, 16, 20).
  # calib_X breaks calib.yaml for aarvis-fw; calib_tool_X breaks it the same
  # way for `aarvis-calib check`, which must refuse it with the same message.
  # Under `timeout`: a FIFO used to block forever, deep nesting for 20 s.
  calib_principal_point | calib_tool_principal_point | calib_field_of_view | \
  calib_k1_1000 | calib_tool_k1_1000 | calib_folds | calib_duplicate_key | \
  calib_tool_duplicate_key | calib_deep_nesting | calib_tool_deep_nesting | calib_too_large | \
  calib_directory | calib_tool_directory | calib_fifo | calib_tool_fifo)
    c=$dir/calib.yaml
    what=${case_name#calib_}
    case ${what#tool_} in
      principal_point)
        sed -i -e 's/319\.5, 0\., 1080, 239\.5/1e5, 0., 1080, -1e5/' "$c"
        expect="calib\.yaml: camera_matrix: principal point \(100000, -100000\) is outside the 640x480 image" ;;
      field_of_view) # the lens's 8 mm written for pixels
        sed -i -e 's/data: \[ 1080, 0\., 319\.5, 0\., 1080,/data: [ 8, 0., 319.5, 0., 8,/' "$c"
        expect="calib\.yaml: camera_matrix: fx = 8 gives a horizontal field of view of 177 deg, outside the plausible 5 to 150 deg" ;;
      k1_1000)
        sed -i -e 's/data: \[ -0\.05,/data: [ 1000,/' "$c"
        expect="calib\.yaml: distortion_coefficients: radial scale r_d/r spans 1 to 5\.51 inside the image, outside the plausible 0\.5 to 1\.5" ;;
      folds)
        sed -i -e 's/data: \[ -0\.05,/data: [ -2,/' "$c"
        expect="calib\.yaml: distortion_coefficients: radial distortion folds over at r = 0\.408 .*inside the image" ;;
      duplicate_key)
        printf 'camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 900, 0., 320, 0., 900, 240, 0., 0., 1. ]\n' >>"$c"
        expect="calib\.yaml:15: duplicate key 'camera_matrix' \(first at line 5\)" ;;
      deep_nesting)
        head -c 100000 /dev/zero | tr '\0' '[' >"$c"
        expect="calib\.yaml:1: nested deeper than 32 levels" ;;
      too_large)
        head -c 2000000 /dev/zero | tr '\0' ' ' >"$c"
        expect="calib\.yaml: 2000000 bytes, over the 1048576-byte limit of a calibration file" ;;
      directory)
        rm "$c" && mkdir "$c"
        expect="calib\.yaml: is a directory, not a file" ;;
      fifo)
        rm "$c" && mkfifo "$c"
        expect="calib\.yaml: is not a regular file \(a FIFO, socket or device\)" ;;
    esac
    if [ "$what" != "${what#tool_}" ]; then
      cmd=(timeout 60 "$build/firmware/gse/calib_tool/aarvis-calib" check "$c")
    else
      cmd=(timeout 60 "$fw" --board host-sim --scenario "$dir" --config "$cfg" --lockstep --quiet
           --can-log "$dir/out.log")
    fi ;;
  calib_tool_unknown_option)
    expect="aarvis-calib: unknown option '--strcit' for check"
    cmd=("$build/firmware/gse/calib_tool/aarvis-calib" check "$dir/calib.yaml" --strcit) ;;
  calib_tool_extra_argument)
    expect="aarvis-calib: check takes one FILE; extra argument '.*b\.yaml'"
    cmd=("$build/firmware/gse/calib_tool/aarvis-calib" check "$dir/calib.yaml" "$dir/b.yaml") ;;
  # --- end of the calibration block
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
  # ---- replay-safety: aarvis-replay's output folder, frame folders, the one
  # PGM reader, raw streams, messages (issue 19 items 1, 3, 5-9, 12, 14, 20).
  # Cases that must also prove nothing was lost run the tool through a
  # function that fails the exit-code check (returns 0) when it was. The
  # output folder is $dir.out: inside the input it would be refused.
  replay_out_foreign)
    mkdir -p "$dir/h/scenario/notes"
    echo x >"$dir/h/scenario/notes/log.txt"
    for k in 000000 000001; do tail -c 307200 "$dir/frames/$k.pgm"; done >"$dir/rec.y8"
    keeps_notes() {
      "$replay" --raw "$dir/rec.y8" --width 640 --height 480 --rate 60 --calib "$dir/calib.yaml" \
        --mask "$dir/probe_mask.pgm" --templates "$dir/templates" --out "$dir/h" --no-pictures --quiet
      local rc=$?
      [ "$(cat "$dir/h/scenario/notes/log.txt" 2>/dev/null)" = x ] || { echo "LOST notes/log.txt"; return 0; }
      return $rc
    }
    expect="h: the output folder holds 1 entry aarvis-replay did not write \(scenario/\)"
    cmd=(keeps_notes) ;;
  replay_out_overlaps_input)
    mkdir -p "$dir/p" && cp -r "$base" "$dir/p/scenario"
    keeps_input() {
      "$replay" "$dir/p/scenario" --out "$dir/p" --no-pictures --quiet
      local rc=$?
      [ -f "$dir/p/scenario/frames/000011.pgm" ] || { echo "LOST the input"; return 0; }
      return $rc
    }
    expect="p: the output folder overlaps the input .*p/scenario"
    cmd=(keeps_input) ;;
  replay_rerun_failed)
    rm -rf "$dir.out"
    leaves_no_result() {
      "$replay" "$dir" --out "$dir.out" --no-pictures --quiet >/dev/null 2>&1 || { echo "first run failed"; return 0; }
      "$replay" "$dir" --templates "$dir/no_such" --out "$dir.out" --no-pictures --quiet
      local rc=$?
      [ ! -e "$dir.out/frames.csv" ] || { echo "STALE frames.csv"; return 0; }
      return $rc
    }
    expect="no_such: template directory not found"
    cmd=(leaves_no_result) ;;
  fw_frame_gap)
    rm "$dir/frames/000005.pgm"
    expect="frames/000005.pgm is missing, but 6 frame\(s\) numbered after it exist"
    cmd=(run_fw) ;;
  replay_frame_gap)
    rm -rf "$dir.out"
    rm "$dir/frames/000005.pgm"
    expect="frames/000005.pgm is missing"
    cmd=("$replay" "$dir" --out "$dir.out" --no-pictures --quiet) ;;
  replay_frames_from_1)
    rm -rf "$dir.out"
    rm "$dir/frames/000000.pgm"
    expect="frames/000000.pgm is missing"
    cmd=("$replay" "$dir" --out "$dir.out" --no-pictures --quiet) ;;
  fw_frame_loop)
    rm "$dir/frames/000003.pgm" && ln -s 000003.pgm "$dir/frames/000003.pgm"
    expect="frames/000003.pgm: cannot open the PGM file \(Too many levels of symbolic links\)"
    cmd=(run_fw) ;;
  fw_frame_fifo)
    rm "$dir/frames/000002.pgm" && mkfifo "$dir/frames/000002.pgm"
    expect="frames/000002.pgm: the PGM file is a FIFO, not a regular file"
    cmd=(run_fw) ;;
  fw_template_fifo)
    mkfifo "$dir/templates/t99.pgm"
    expect="t99.pgm: the PGM file is a FIFO, not a regular file"
    cmd=(run_fw) ;;
  replay_plain_fifo)
    # A plain folder of PGMs (no frames/) with a FIFO among them: refused, not skipped.
    rm -rf "$dir.out"
    mkdir "$dir/pgms" && cp "$dir"/frames/00000[0-4].pgm "$dir/pgms/" && mkfifo "$dir/pgms/000002b.pgm"
    expect="pgms/000002b.pgm: the PGM file is a FIFO, not a regular file"
    cmd=("$replay" "$dir/pgms" --calib "$dir/calib.yaml" --mask "$dir/probe_mask.pgm"
         --templates "$dir/templates" --out "$dir.out" --no-pictures --quiet) ;;
  replay_mask_fifo)
    rm -rf "$dir.out"
    mkfifo "$dir/fifo_mask.pgm"
    expect="$dir/fifo_mask.pgm: the PGM file is a FIFO, not a regular file"
    cmd=("$replay" "$dir" --mask "$dir/fifo_mask.pgm" --out "$dir.out" --no-pictures --quiet) ;;
  pgm_plus_width)
    { printf 'P5\n+640 480\n255\n'; tail -c 307200 "$base/frames/000003.pgm"; } >"$dir/frames/000003.pgm"
    expect="frames/000003.pgm: header field width starts with '\+'"
    cmd=(run_fw) ;;
  pgm_crlf)
    rm -rf "$dir.out"
    { printf 'P5\r\n640 480\r\n255\r\n'; tail -c 307200 "$base/frames/000003.pgm"; } >"$dir/frames/000003.pgm"
    expect="frames/000003.pgm: header ends in CR"
    cmd=("$replay" "$dir" --out "$dir.out" --no-pictures --quiet) ;;
  pgm_maxval_1)
    { printf 'P5\n640 480\n1\n'; head -c 307200 /dev/zero; } >"$dir/frames/000003.pgm"
    expect="frames/000003.pgm: header field maxval is 1"
    cmd=(run_fw) ;;
  raw_yuyv)
    rm -rf "$dir.out"
    # Three frames as YUYV (Y from the scenario, neutral chroma): six GREY-sized frames.
    for k in 000000 000001 000002; do tail -c 307200 "$dir/frames/$k.pgm"; done |
      python3 -c 'import sys; y = sys.stdin.buffer.read(); o = bytearray(2 * len(y)); o[0::2] = y; o[1::2] = b"\x80" * len(y); sys.stdout.buffer.write(o)' >"$dir/yuyv.raw"
    expect="yuyv.raw: looks like YUYV, not GREY/Y8"
    cmd=("$replay" --raw "$dir/yuyv.raw" --width 640 --height 480 --rate 60
         --calib "$dir/calib.yaml" --mask "$dir/probe_mask.pgm" --templates "$dir/templates"
         --out "$dir.out" --no-pictures --quiet) ;;
  replay_no_width)
    rm -rf "$dir.out"
    head -c 307200 /dev/zero >"$dir/rec.y8"
    expect="rec.y8: --width is missing \(.* says camera 640x480\)"
    cmd=("$replay" --raw "$dir/rec.y8" --height 480 --rate 60 --calib "$dir/calib.yaml"
         --mask "$dir/probe_mask.pgm" --templates "$dir/templates" --out "$dir.out" --quiet) ;;
  replay_width_huge)
    expect="aarvis-replay: --width: '3000000000' is not an integer in 1..1000000"
    cmd=("$replay" --raw "$dir/rec.y8" --width 3000000000 --height 1 --rate 60) ;;
  replay_max_overlays)
    expect="aarvis-replay: --max-overlays: '99999999' is not an integer in 0..1000000"
    cmd=("$replay" "$dir" --max-overlays 99999999) ;;
  replay_mask_named)
    rm -rf "$dir.out"
    pgm "$dir/small_mask.pgm" 64 48 0
    expect="$dir/small_mask.pgm: probe mask is 64x48"
    cmd=("$replay" "$dir" --mask "$dir/small_mask.pgm" --out "$dir.out" --no-pictures --quiet) ;;
  replay_sigint)
    rm -rf "$dir.out"
    # Not a bad input: a run stopped by SIGINT exits 130 and says so in the
    # summary, report.md and frames.csv. Sent once the progress line shows
    # the run is under way (1200 frames: far longer than the wait).
    mkdir -p "$dir/long"
    python3 -c 'import os, sys; d = os.path.abspath(sys.argv[1])
for i in range(1200): os.symlink(f"{d}/frames/{i % 12:06d}.pgm", f"{d}/long/{i:06d}.pgm")' "$dir"
    "$replay" "$dir/long" --calib "$dir/calib.yaml" --mask "$dir/probe_mask.pgm" \
      --templates "$dir/templates" --out "$dir.out" --overlay-every 0 >"$dir/stdout" 2>"$dir/stderr" &
    pid=$!
    for _ in $(seq 600); do
      grep -q 'frame [0-9]*/1200' "$dir/stderr" && break
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.2
    done
    kill -INT "$pid"
    wait "$pid"
    rc=$?
    cat "$dir/stdout" "$dir/stderr"
    echo "-- exit code $rc"
    fail=0
    [ "$rc" -eq 130 ] || { echo "FAIL: exit code $rc, not 130"; fail=1; }
    grep -q 'INTERRUPTED' "$dir/stdout" || { echo "FAIL: summary not marked interrupted"; fail=1; }
    grep -q 'INTERRUPTED' "$dir.out/report.md" || { echo "FAIL: report.md not marked interrupted"; fail=1; }
    grep -q '^1199,interrupted,' "$dir.out/frames.csv" || { echo "FAIL: frames.csv has no interrupted rows"; fail=1; }
    [ "$(wc -l <"$dir.out/frames.csv")" -eq 1201 ] || { echo "FAIL: frames.csv is not one row per frame"; fail=1; }
    if grep -qE 'Sanitizer|runtime error' "$dir/stderr"; then echo "FAIL: sanitizer"; fail=1; fi
    [ "$fail" -eq 0 ] && echo PASS
    exit $fail ;;
  # ---- end replay-safety
  # ---- drogue-model (issue 17): paths.drogue_model and aarvis-template model
  model_missing)
    edit 's|^drogue_model = "templates"|drogue_model = "{scenario}/no_such_model.toml"|'
    expect="drogue model \(paths.drogue_model in .*config.toml\): .*no_such_model.toml"
    cmd=(run_fw) ;;
  model_other_drogue)
    printf '[drogue_model]\nouter_diameter_m = 0.66\ncentre_diameter_m = 0.104\nedge_radius_m = [0.3]\nedge_polarity = ["brighter-outward"]\nsource = "x"\n' >"$dir/m.toml"
    edit 's|^drogue_model = "templates"|drogue_model = "{scenario}/m.toml"|'
    expect="m.toml: outer/centre diameter 0.6600/0.1040 m, but pose.drogue_diameter_m/centre_diameter_m in .*config.toml say 0.6100/0.2000 m: a model of another drogue"
    cmd=(run_fw) ;;
  model_bad_polarity)
    printf '[drogue_model]\nouter_diameter_m = 0.61\ncentre_diameter_m = 0.2\nedge_radius_m = [0.27, 0.1]\nedge_polarity = ["brighter-outward", "up"]\nsource = "x"\n' >"$dir/m.toml"
    edit 's|^drogue_model = "templates"|drogue_model = "{scenario}/m.toml"|'
    expect="m.toml:[0-9]+: 'drogue_model.edge_polarity' element 1 must be \"brighter-outward\" or \"darker-outward\""
    cmd=(run_fw) ;;
  model_edge_at_rim)
    printf '[drogue_model]\nouter_diameter_m = 0.61\ncentre_diameter_m = 0.2\nedge_radius_m = [0.30]\nedge_polarity = ["brighter-outward"]\nsource = "x"\n' >"$dir/m.toml"
    edit 's|^drogue_model = "templates"|drogue_model = "{scenario}/m.toml"|'
    expect="m.toml: drogue_model.edge_radius_m element 0: edge radius outside 6 % .. 97 % of the outer radius"
    cmd=(run_fw) ;;
  template_model_bad_diameter)
    expect="aarvis-template: model: DIAMETER_M '0.61m' must be a number in \[0.1, 5\] m"
    cmd=("$build/firmware/gse/template_tool/aarvis-template" model "$dir/templates" 0.61m 0.2) ;;
  template_model_not_written)
    mkdir -p "$dir/ro.toml"
    expect="aarvis-template: .*ro.toml: cannot write"
    cmd=("$build/firmware/gse/template_tool/aarvis-template" model "$dir/templates" 0.61 0.2 "$dir/ro.toml") ;;
  # ---- end drogue-model
  # ---- sim-designs (issue 17 item 3): aarvis-sim --design, --sky, --k1
  sim_design_unknown)
    expect="aarvis-sim: --design: unknown design 'drouge' \(standard, banded, plain, dark-band\)"
    cmd=("$sim" x-400 --design drouge --out "$dir/s") ;;
  sim_sky_unknown)
    expect="aarvis-sim: --sky: unknown sky 'grey' \(normal, bright, dark\)"
    cmd=("$sim" x-400 --sky grey --out "$dir/s") ;;
  sim_k1_range)
    expect="aarvis-sim: --k1: '-0.5' is out of range \[-0.4, 0.1\]"
    cmd=("$sim" x-400 --k1 -0.5 --out "$dir/s") ;;
  sim_k1_folds)
    # In range, but this lens folds inside a 1280x1024 image: the firmware
    # would refuse the calib.yaml, so nothing is rendered.
    expect="aarvis-sim: camera \(k1 = -0.4, 1280x1024\): distortion_coefficients: radial distortion folds over at r = 0.913"
    cmd=("$sim" x-400 --k1 -0.4 --size 1280x1024 --out "$dir/s") ;;
  # ---- end sim-designs
  # ---- recorder (issue 20 item 3): [recorder], aarvis-replay --recording
  recorder_dir_is_file)
    : >"$dir/rec"
    edit 's|^enabled = false .*|enabled = true|; s|^dir = "{scenario}/recordings"|dir = "{scenario}/rec"|'
    expect="recorder.dir .*/rec: not a writable directory"
    cmd=(run_fw) ;;
  recorder_total_below_segment)
    edit 's/^total_mb = 1024/total_mb = 16/'
    expect="config.toml:[0-9]+: 'recorder.total_mb' = 16 is less than segment_mb = 64"
    cmd=(run_fw) ;;
  recording_empty)
    mkdir -p "$dir/rec"
    expect="rec: no recording segments \(run-\*-seg-\*.arec\)"
    cmd=("$replay" --recording "$dir/rec" --quiet) ;;
  recording_not_a_recording)
    mkdir -p "$dir/rec"
    head -c 4096 /dev/zero | tr '\0' x >"$dir/rec/run-000001-seg-000001.arec"
    expect="run-000001-seg-000001.arec: record 0 at byte 0: (no record marker|length)"
    cmd=("$replay" --recording "$dir/rec" --quiet) ;;
  recording_truncated|recording_crc)
    # A real recording of the base scenario, then cut (a power loss) or one
    # byte flipped in the middle of it.
    edit 's|^enabled = false .*|enabled = true|; s|^dir = "{scenario}/recordings"|dir = "{scenario}/rec"|'
    run_fw >/dev/null 2>&1
    seg=$dir/rec/run-000001-seg-000001.arec
    size=$(stat -c %s "$seg")
    if [ "$case_name" = recording_truncated ]; then
      truncate -s $((size - 100000)) "$seg"
      expect="run-000001-seg-000001.arec: truncated at record [0-9]+, byte [0-9]+ .*the [0-9]+ cycles before it were played"
    else
      printf '\377' | dd of="$seg" bs=1 seek=$((size / 2)) conv=notrunc status=none
      expect="run-000001-seg-000001.arec: record [0-9]+ at byte [0-9]+: CRC error"
    fi
    cmd=("$replay" --recording "$dir/rec" --quiet) ;;
  # ---- end recorder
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
# Here-strings, not `echo | grep -q`: under pipefail, grep -q exiting at its
# first match while echo still writes a long output (a usage text) kills echo
# with SIGPIPE and the pipeline "fails" (seen once in CI: sim_k1_range).
if grep -qE 'Sanitizer|runtime error|Assertion' <<<"$out"; then echo "FAIL: sanitizer or assertion"; fail=1; fi
if ! grep -qE "$expect" <<<"$out"; then echo "FAIL: expected message /$expect/"; fail=1; fi
if grep -qE '== aarvis-fw summary|CAN log: |^frames: |summary' <<<"$out"; then
  echo "FAIL: a loop started"
  fail=1
fi
[ "$fail" -eq 0 ] && echo PASS
exit $fail
