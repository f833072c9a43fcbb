#!/usr/bin/env bash
# Records a CAN log of the firmware for the DBC check on real traffic
# (dbc_candied_log): 1.5 s of the simulator's x-400 approach rendered with
# aarvis-sim, flown by the host-sim aarvis-fw in lock-step, its bus written
# with --can-log (candump -l format, as on the target). Every aarvis message
# is on it: the per-cycle frames 90 times, the status group every 12 cycles.
#   record_log.sh AARVIS_SIM AARVIS_FW SOURCE_DIR WORK_DIR
set -euo pipefail
sim=${1:?usage: record_log.sh AARVIS_SIM AARVIS_FW SOURCE_DIR WORK_DIR}
fw=${2:?} src=${3:?} work=${4:?}
rm -rf "$work/scenario" "$work/bus.log"
mkdir -p "$work"
"$sim" x-400 --rate 60 --duration 1.5 --out "$work/scenario" >"$work/sim.log" 2>&1 \
  || { tail -5 "$work/sim.log"; echo "record_log: aarvis-sim failed" >&2; exit 1; }
"$fw" --board host-sim --scenario "$work/scenario" --config "$src/bsp/host-sim/config.toml" \
  --lockstep --quiet --can-log "$work/bus.log" >"$work/fw.log" 2>&1 \
  || { tail -5 "$work/fw.log"; echo "record_log: aarvis-fw failed" >&2; exit 1; }
echo "record_log: $(wc -l <"$work/bus.log") frames -> $work/bus.log"
