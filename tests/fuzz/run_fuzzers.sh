#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan + libFuzzer) as their
# own small CMake project, then runs each for SECONDS on a copy of its seed
# corpus (tests/fuzz/corpus/<target>/, which also holds the regression
# inputs). Fails if a build fails or any target finds a crash, a sanitizer
# report, a leak or a timeout (> 10 s per input).
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]
#
# Prints one line per target with its exec count (libFuzzer's "Done N runs").
# Crashing inputs are kept in BUILD_DIR/artifacts/; corpora grown by the run
# in BUILD_DIR/work/<target>/ (the seed folders are never written).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]}
seconds=${2:?usage: run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]}
shift 2
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(fuzz_pgm fuzz_config fuzz_calibration fuzz_command fuzz_rx fuzz_candump fuzz_detector fuzz_tracker)
fi
jobs=${AARVIS_JOBS:-2}
# Targets named in AARVIS_FUZZ_REPLAY_ONLY (space-separated) only run their
# corpus, without mutation: the CTest run does this for fuzz_config, whose
# mutations still reach open toml++ 3.3 assertions (docs/results/fuzz.md).
replay_only=" ${AARVIS_FUZZ_REPLAY_ONLY:-} "

mkdir -p "$build"
build=$(cd "$build" && pwd)
if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -G Ninja -S "$here" -B "$build" -DCMAKE_BUILD_TYPE= >/dev/null
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

mkdir -p "$build/artifacts"
status=0
printf '%-18s %8s %12s %10s %s\n' target seconds execs exec/s result
for t in "${targets[@]}"; do
  work="$build/work/$t"
  mkdir -p "$work"
  log="$build/$t.log"
  rc=0
  mode=(-max_total_time="$seconds")
  case $replay_only in *" $t "*) mode=(-runs=0) ;; esac
  "$build/$t" "${mode[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$t-" "$work" "$here/corpus/$t" >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^Done \([0-9]*\) runs in.*/\1/p' "$log" | tail -1)
  runs=${runs:-0}
  if [ "$rc" -eq 0 ]; then result=ok; else result="FAILED (exit $rc, see $log)"; status=1; fi
  printf '%-18s %8s %12s %10s %s\n' "$t" "$seconds" "$runs" "$((runs / (seconds > 0 ? seconds : 1)))" "$result"
  if [ "$rc" -ne 0 ]; then
    grep -m 20 -E 'ERROR|runtime error|SUMMARY|Test unit written|deadly signal' "$log" || tail -20 "$log"
  fi
done
exit $status
