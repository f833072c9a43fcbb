#!/usr/bin/env bash
# The real-time run: flies the light scenario for 60 s at 60 Hz in real
# time on host-release (SCHED_FIFO 50 + mlockall when permitted) and rewrites
# the figures table of docs/results/firmware.md (between the rt-figures
# markers) with wake-up jitter p50/p99/max, cycle time p50/p99/max, overruns,
# the machine, the build, the commit and how loaded the machine was.
#
#   bsp/host-sim/realtime_figures.sh [BUILD_DIR]      (default build/host-release)
#
# The light approach lasts 36.5 s; for a 60 s run it is rendered by aarvis-sim
# with --duration 61 (the approach, then the final relative pose held: the
# firmware keeps tracking the drogue at contact) into build/scenarios/light-61s,
# once. Run it on an idle machine for the acceptance figure; the table says
# what the load was. Builds aarvis-fw and aarvis-sim if they are missing.
#
# Alongside the firmware, for the same 60 s, cyclictest (Debian rt-tests,
# installed by toolchains/bootstrap-debian12.sh) sleeps the same 16.667 ms
# period at the same SCHED_FIFO priority: the platform's own wake-up latency
# in the same minute, so a late wake-up can be told apart from our code.
# CYCLICTEST=0 leaves it out.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/host-release}
duration=60
doc=docs/results/firmware.md
fw=$build/bsp/host-sim/aarvis-fw
sim=$build/tests/sim/scene/aarvis-sim
if [ ! -x "$fw" ] || [ ! -x "$sim" ]; then
  cmake --preset host-release -B "$build" >/dev/null
  cmake --build "$build" --target aarvis-fw aarvis-sim -j "$(nproc)"
fi
scen=build/scenarios/light-$((duration + 1))s
if [ ! -f "$scen/frames/000000.pgm" ] || ! grep -q '^frames: ' "$scen/scenario.txt" 2>/dev/null; then
  echo "realtime_figures: rendering $scen (light, 60 Hz, $((duration + 1)) s)"
  rm -rf "$scen"
  "$sim" light --out "$scen" --rate 60 --duration $((duration + 1)) >/dev/null
fi

out=$(mktemp)
trap 'rm -f "$out"' EXIT
cpu_busy() { awk '/^cpu /{print $2+$3+$4+$7+$8, $2+$3+$4+$5+$6+$7+$8}' /proc/stat; }
read -r busy0 total0 < <(cpu_busy)
load0=$(cut -d' ' -f1 /proc/loadavg)
cyc=$(mktemp)
trap 'rm -f "$out" "$cyc"' EXIT
cyc_pid=
if [ "${CYCLICTEST:-1}" != 0 ] && command -v cyclictest >/dev/null; then
  cyclictest -m -p 50 -t 1 -i 16667 -l $((duration * 60)) -h 30000 -q >"$cyc" 2>&1 &
  cyc_pid=$!
fi
"$fw" --board host-sim --scenario "$scen" --config bsp/host-sim/config.toml \
  --duration "$duration" --quiet --can-log "$build/realtime_figures.candump.log" | tee "$out"
[ -n "$cyc_pid" ] && wait "$cyc_pid"
read -r busy1 total1 < <(cpu_busy)
load1=$(cut -d' ' -f1 /proc/loadavg)

python3 - "$out" "$doc" "$build" "$scen" "$duration" "$load0" "$load1" \
  "$busy0" "$total0" "$busy1" "$total1" "$cyc" <<'PY'
import re, subprocess, sys, datetime, platform, os
out, doc, build, scen, duration, load0, load1, b0, t0, b1, t1, cyc = sys.argv[1:]
text = open(out).read()
def grab(pattern, n=1):
    m = re.search(pattern, text)
    if not m:
        sys.exit("realtime_figures: summary line not found: " + pattern)
    return m.groups() if n > 1 else m.group(1)
cycles, fresh, stale, repeated, missing, skipped_cam = grab(
    r"cycles (\d+)\s+frames fresh (\d+), stale (\d+), repeated (\d+), missing (\d+); camera skipped (\d+)", 6)
meas, det, losses = grab(r"measurements (\d+)\s+detections (\d+)\s+track losses (\d+)", 3)
ct = grab(r"cycle time\s+p50 ([\d.]+)\s+p99 ([\d.]+)\s+max ([\d.]+) ms", 3)
wl = grab(r"wake-up latency p50 ([\d.]+)\s+p99 ([\d.]+)\s+max ([\d.]+) us\s+late wake-ups (\d+)", 4)
ov, sk = grab(r"overruns (\d+)\s+skipped periods (\d+)", 2)
lat = grab(r"exposure-to-send latency p50 ([\d.]+)\s+p99 ([\d.]+)\s+max ([\d.]+) ms", 3)
stages = re.findall(r"^\s+(\S+)\s+max ([\d.]+) ms, budget overruns (\d+)", text, re.M)
rt = re.search(r"(real-time|lock-step) clock, ([^\n]*)", text)
sent = re.search(r"CAN frames sent (\d+), send failures (\d+)", text)
rmse = re.search(r"RMSE filtered[^:]*: x ([\d.]+)\s+y ([\d.]+)\s+z ([\d.]+) cm", text)
busy = 100.0 * (float(b1) - float(b0)) / max(1.0, float(t1) - float(t0))
ncpu = os.cpu_count()
def sh(*a):
    try:
        return subprocess.run(a, capture_output=True, text=True, check=True).stdout.strip()
    except Exception:
        return "?"
commit = sh("git", "rev-parse", "--short", "HEAD")
dirty = sh("git", "status", "--porcelain", "--untracked-files=no")
cpu_model = "?"
for line in open("/proc/cpuinfo"):
    if line.startswith("model name"):
        cpu_model = line.split(":", 1)[1].strip()
        break
cxx = "?"
try:
    for line in open(os.path.join(build, "CMakeCache.txt")):
        if line.startswith("CMAKE_CXX_COMPILER:"):
            cxx = sh(line.split("=", 1)[1].strip(), "-dumpfullversion")
            cxx = "g++ " + cxx
except OSError:
    pass
loaded = busy > 60.0 or float(load0) > 1.5 or float(load1) > 1.5
now = datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC")
os_name = "?"
try:
    for line in open("/etc/os-release"):
        if line.startswith("PRETTY_NAME="):
            os_name = line.split("=", 1)[1].strip().strip('"')
except OSError:
    pass
rows = [
    ("date", now),
    ("machine", f"{ncpu}-core {platform.machine()} ({cpu_model}), {os_name}, {platform.system()} {platform.release()}"),
    ("build", f"`{build}` (host-release: -O3 -g -DNDEBUG), {cxx}, commit {commit}" + (" + uncommitted changes in the tree" if dirty else "")),
    ("machine load during the run", f"{'LOADED' if loaded else 'idle'}: all-CPU busy {busy:.0f} % (this run included), load average {load0} at start, {load1} at end"),
    ("scheduling", rt.group(2) if rt else "?"),
    ("command", f"`bsp/host-sim/realtime_figures.sh` = `aarvis-fw --board host-sim --scenario {scen} --duration {duration} --quiet`"),
    ("cycles / frames fresh / stale / missing / skipped by the camera", f"{cycles} / {fresh} / {stale} / {missing} / {skipped_cam}"),
    ("measurements / detections / track losses", f"{meas} / {det} / {losses}"),
    ("**cycle overruns** / skipped periods", f"**{ov}** / {sk}"),
    ("**wake-up jitter** (wake - deadline) p50 / p99 / max", f"**{wl[0]} / {wl[1]} / {wl[2]} us**; late wake-ups (> 500 us) {wl[3]}"),
    ("**cycle time** (wake to end of publish) p50 / p99 / max", f"{ct[0]} / **{ct[1]}** / {ct[2]} ms"),
    ("stage max: " + " / ".join(s[0] for s in stages), " / ".join(s[1] for s in stages) + " ms; budget overruns " + " / ".join(s[2] for s in stages)),
    ("exposure-to-send latency p50 / p99 / max", f"{lat[0]} / {lat[1]} / {lat[2]} ms"),
]
# cyclictest's histogram: "<us> <count>" lines, then "# Max Latencies: N".
hist = []
cyc_max = None
for line in open(cyc):
    m = re.match(r"^(\d+)\s+(\d+)\s*$", line)
    if m and int(m.group(2)) > 0:
        hist.append((int(m.group(1)), int(m.group(2))))
    m = re.match(r"^# Max Latencies:\s+(\d+)", line)
    if m:
        cyc_max = int(m.group(1))
if cyc_max is not None and hist:
    n = sum(c for _, c in hist)
    def pct(q):
        acc = 0
        for us, c in hist:
            acc += c
            if acc >= q * n:
                return us
        return hist[-1][0]
    late = sum(c for us, c in hist if us > 500)
    over = sum(c for us, c in hist if us >= 10000)
    rows.insert(10, ("platform wake-up latency, same minute (cyclictest, SCHED_FIFO 50, 16.667 ms period, alongside) p50 / p99 / max",
                     f"{pct(0.5)} / {pct(0.99)} / {cyc_max} us over {n} wake-ups; > 500 us {late}, >= 10 ms {over}"))
elif os.path.getsize(cyc) == 0:
    rows.insert(10, ("platform wake-up latency (cyclictest)", "not measured (CYCLICTEST=0 or rt-tests not installed)"))
if sent:
    rows.append(("CAN frames sent / send failures", f"{sent.group(1)} / {sent.group(2)}"))
if rmse:
    rows.append(("RMSE filtered x / y / z", f"{rmse.group(1)} / {rmse.group(2)} / {rmse.group(3)} cm"))
table = "| figure | value |\n|---|---|\n" + "".join(f"| {k} | {v} |\n" for k, v in rows)
begin, end = "<!-- rt-figures:begin (bsp/host-sim/realtime_figures.sh rewrites this block) -->", "<!-- rt-figures:end -->"
body = open(doc).read()
i, j = body.find(begin), body.find(end)
if i < 0 or j < 0:
    sys.exit(f"realtime_figures: markers not found in {doc}")
body = body[: i + len(begin)] + "\n" + table + body[j:]
open(doc, "w").write(body)
print(f"\nrealtime_figures: wrote the table in {doc} (machine {'LOADED' if loaded else 'idle'}, busy {busy:.0f} %)")
PY
