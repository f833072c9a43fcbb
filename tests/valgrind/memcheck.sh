#!/usr/bin/env bash
# valgrind memcheck of a short lock-step firmware run:
# renders a 0.5 s x-400 scenario with aarvis-sim, then runs aarvis-fw on the
# host-sim board in lock step under memcheck. Fails on any memcheck error
# (invalid read/write, uninitialised value used, invalid free) and on any
# leak ("definitely" or "indirectly" lost), and if the firmware fails.
#
#   tests/valgrind/memcheck.sh AARVIS_SIM AARVIS_FW WORK_DIR
set -euo pipefail
sim=${1:?usage: memcheck.sh AARVIS_SIM AARVIS_FW WORK_DIR}
fw=${2:?usage: memcheck.sh AARVIS_SIM AARVIS_FW WORK_DIR}
work=${3:?usage: memcheck.sh AARVIS_SIM AARVIS_FW WORK_DIR}
mkdir -p "$work"
rc=0
rm -rf "$work/scenario"
"$sim" x-400 --out "$work/scenario" --duration 0.5 --rate 60 >/dev/null 2>&1
valgrind --tool=memcheck --error-exitcode=99 --leak-check=full --show-leak-kinds=definite,indirect \
  --errors-for-leak-kinds=definite,indirect --track-origins=yes --log-file="$work/memcheck.log" \
  "$fw" --board host-sim --scenario "$work/scenario" --lockstep --quiet --can-log "$work/can.log" ||
  rc=$?
grep -E 'ERROR SUMMARY|definitely lost|indirectly lost|in use at exit' "$work/memcheck.log"
lines=$(wc -l <"$work/can.log")
echo "CAN log: $lines frames"
[ "$lines" -gt 0 ] || { echo "memcheck.sh: the firmware published no CAN frame"; exit 1; }
exit $rc
