#!/usr/bin/env bash
# Regenerates docs/results.md from a fresh run: the evaluation
# suite's scenario tests (tests 1-3, the two approaches) side by side with the
# paper's figures, the robustness sweep, the tracker / detector / pose /
# simulator benchmarks, the firmware's lock-step and real-time runs, and the
# replay pictures of the light and moderate approaches. No number in the page
# is typed by hand: every figure comes from this run's output.
#
#   tests/eval/make_results.sh [build-dir]       (default build/eval-rel, host-release)
#
# Environment:
#   SWEEP_LOG=FILE   use this bench_eval_sweep output instead of running the
#                    sweep (it takes ~30 min on the 2-core VM); the page says so
#   SWEEP_ARGS="..." arguments for bench_eval_sweep (default: 20 seeds per approach)
#   NICE=10          niceness of the runs
#   PAGE_ONLY=1      only rewrite the page from the logs of the last run (e.g. once a
#                    long sweep given with SWEEP_LOG has finished)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
src="$(cd "$here/../.." && pwd)"
build="${1:-$src/build/eval-rel}"
case "$build" in /*) ;; *) build="$src/$build" ;; esac
nice_n="${NICE:-10}"
out="$build/tests/eval/results"
img="$src/docs/results/img"
page="$src/docs/results.md"
mkdir -p "$out" "$img"
run() { nice -n "$nice_n" "$@"; }

declare -A rc secs
if [ -z "${PAGE_ONLY:-}" ]; then
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake --preset host-release -B "$build" >"$out/configure.log"
fi
echo "make_results: building in $build" >&2
run cmake --build "$build" -j2 --target eval_tracker_tests eval_approach_tests eval_limits_tests \
  bench_eval_sweep bench_tracker bench_detector bench_pose bench_sim aarvis-sim aarvis-replay \
  aarvis-fw >"$out/build.log"

# ------------------------------------------------------------ scenario tests --
# Fresh run: the scenario directories are re-rendered by the tests.
rm -rf "$build/tests/eval/scratch"
for t in eval_tracker_tests eval_approach_tests eval_limits_tests; do
  echo "make_results: $t" >&2
  t0=$(date +%s)
  set +e
  (cd "$build/tests/eval" && run "./$t" -v >"$out/$t.log" 2>&1)
  rc[$t]=$?
  set -e
  secs[$t]=$(( $(date +%s) - t0 ))
  echo "${rc[$t]} ${secs[$t]}" >"$out/$t.status"
done

# ------------------------------------------------------------------ sweep ----
if [ -n "${SWEEP_LOG:-}" ]; then
  # shellcheck disable=SC2086
  cat $SWEEP_LOG >"$out/sweep.log"
  sweep_note="from the log(s) given with SWEEP_LOG ($(for f in $SWEEP_LOG; do basename "$f"; done | tr '\n' ' '| sed 's/ $//'), run by \`bench_eval_sweep\` of this build just before, not by this invocation)"
else
  echo "make_results: bench_eval_sweep ${SWEEP_ARGS:-}" >&2
  # shellcheck disable=SC2086
  run "$build/tests/eval/bench_eval_sweep" ${SWEEP_ARGS:-} >"$out/sweep.log"
  sweep_note="run by this invocation: \`bench_eval_sweep ${SWEEP_ARGS:-}\`"
fi

# ------------------------------------------------------------- benchmarks ----
echo "make_results: benchmarks" >&2
run "$build/algo/tracker/bench_tracker" >"$out/bench_tracker.log" 2>&1 || true
run "$build/algo/detector/bench_detector" >"$out/bench_detector.log" 2>&1 || true
run "$build/algo/pose/bench_pose" >"$out/bench_pose.log" 2>&1 || true
run "$build/tests/sim/scene/bench_sim" >"$out/bench_sim.log" 2>&1 || true

# ------------------------------------------- replay pictures, firmware runs --
scen="$build/tests/eval/scenarios"
mkdir -p "$scen"
for s in light moderate; do
  if [ ! -f "$scen/$s/frames/000000.pgm" ]; then
    echo "make_results: aarvis-sim $s" >&2
    run "$build/tests/sim/scene/aarvis-sim" "$s" --out "$scen/$s" --rate 60 --seed 1 >"$out/sim_$s.log"
  fi
  echo "make_results: aarvis-replay $s" >&2
  # This script's own output folder: aarvis-replay refuses one it holds no
  # manifest for (one written before the manifest existed).
  rm -rf "$out/replay-$s"
  run "$build/firmware/gse/replay/aarvis-replay" "$scen/$s" --out "$out/replay-$s" \
    >"$out/replay_$s.log" 2>/dev/null
  rm -f "$img/eval-$s-"*.png
  for p in "$out/replay-$s"/criteria.png "$out/replay-$s"/position.png "$out/replay-$s"/stanford.png \
           "$out/replay-$s"/stanford_output.png; do
    if [ -f "$p" ]; then cp "$p" "$img/eval-$s-$(basename "$p")"; fi
  done
  # Two overlays like the paper's figs. 15 / 18: the first frame and the first re-detection.
  first=$(find "$out/replay-$s/overlays" -name '*.png' | sort | head -1)
  redetect=$(find "$out/replay-$s/overlays" -name '*_detect_*.png' | sort | sed -n 2p)
  for p in $first $redetect; do cp "$p" "$img/eval-$s-overlay-$(basename "$p")"; done
done
echo "make_results: aarvis-fw lock-step and real time (light)" >&2
(cd "$src" && run "$build/bsp/host-sim/aarvis-fw" --board host-sim --scenario "$scen/light" \
  --lockstep --quiet --can-log "$out/fw_lockstep.candump.log" >"$out/fw_lockstep.log" 2>&1) || true
(cd "$src" && run "$build/bsp/host-sim/aarvis-fw" --board host-sim --scenario "$scen/light" \
  --duration 30 --quiet --can-log "$out/fw_realtime.candump.log" >"$out/fw_realtime.log" 2>&1) || true

fi  # PAGE_ONLY
if [ -n "${PAGE_ONLY:-}" ]; then
  for t in eval_tracker_tests eval_approach_tests eval_limits_tests; do
    read -r rc[$t] secs[$t] <"$out/$t.status"
  done
  if [ -n "${SWEEP_LOG:-}" ]; then
    # shellcheck disable=SC2086
    cat $SWEEP_LOG >"$out/sweep.log"
    sweep_note="from the log(s) given with SWEEP_LOG ($(for f in $SWEEP_LOG; do basename "$f"; done | tr '\n' ' '| sed 's/ $//'), run by \`bench_eval_sweep\` of this build, not by this invocation)"
  else
    sweep_note="from the last run's log"
  fi
fi

# ------------------------------------------------------------------- page ----
echo "make_results: writing $page" >&2
python3 "$here/results_page.py" --out-dir "$out" --page "$page" --src "$src" --build "$build" \
  --sweep-note "$sweep_note" \
  --test-rc "eval_tracker_tests=${rc[eval_tracker_tests]},eval_approach_tests=${rc[eval_approach_tests]},eval_limits_tests=${rc[eval_limits_tests]}" \
  --test-secs "eval_tracker_tests=${secs[eval_tracker_tests]},eval_approach_tests=${secs[eval_approach_tests]},eval_limits_tests=${secs[eval_limits_tests]}"
echo "make_results: done ($page)" >&2
