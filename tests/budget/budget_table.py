#!/usr/bin/env python3
"""budget_table.py: pairs budget_count's segment labels with the counter's
figures and prints the tables of docs/results/target-budget.md (markdown).

  budget_table.py [--host DIR] [--aarch64 DIR]

DIR holds `labels` (budget_count's stdout) and either callgrind's dumps
(`cg`, `cg.1`, ...: --dump-before=aarvis_budget_mark, host) or the plugin's
`counts` (aarch64). Segment k is what ran from mark k to mark k + 1.
Time estimates: count / (IPC x clock), IPCs below (the doc says why).
"""
import argparse
import glob
import os
import re
import subprocess
import sys

PERIOD_MS = 1000.0 / 60.0
# (name, clock GHz, IPC) for the estimates; aarch64 counts only.
CORES = [("A53 1.2 GHz", 1.2, 0.7), ("A53 1.8 GHz", 1.8, 0.7),
         ("A72 1.5 GHz", 1.5, 1.3), ("A72 2.0 GHz", 2.0, 1.3)]
A53_PESSIMISTIC = ("A53 1.2 GHz, IPC 0.5", 1.2, 0.5)


mark_of = {}  # segment key -> its mark number (the same in both runs)


def fail(msg):
    sys.exit(f"budget_table.py: {msg}")


def read_labels(path):
    labels, notes = {}, []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if line.startswith("# "):
                notes.append(line[2:])
            elif line.startswith("mark "):
                m = re.fullmatch(r"mark (\d+) ([^|]*)\|([^|]*)\|(-?\d+)\|(-?\d+)\|(-?\d+)", line)
                if not m:
                    fail(f"{path}:{n}: not a mark line: {line!r}")
                labels[int(m[1])] = (m[2], m[3], int(m[4]), int(m[5]), int(m[6]))
    if not labels:
        fail(f"{path}: no mark lines (did budget_count run?)")
    return labels, notes


def host_segments(d, marks):
    """callgrind part p (p >= 2) ran from mark p-1 to mark p; the last part
    (the file without a number) from the last mark to the exit."""
    seg = {}
    for path in glob.glob(os.path.join(d, "cg*")):
        part = summary = None
        with open(path) as f:
            for line in f:
                w = line.split()
                if len(w) == 2 and w[0] == "part:" and w[1].isdigit():
                    part = int(w[1])
                elif len(w) == 2 and w[0] == "summary:" and w[1].isdigit():
                    summary = int(w[1])
                    break
        if part is None or summary is None:
            fail(f"{path}: no part/summary line")
        if part >= 2:
            seg[part - 1] = summary
    if len(seg) != marks:
        fail(f"{d}: {len(seg)} callgrind segments for {marks} marks")
    return seg


def qemu_segments(d, marks):
    snap, total = {}, None
    path = os.path.join(d, "counts")
    with open(path) as f:
        for n, line in enumerate(f, 1):
            w = line.split()
            if len(w) == 3 and w[0] == "mark" and w[1].isdigit() and w[2].isdigit():
                snap[int(w[1])] = int(w[2])
            elif len(w) == 2 and w[0] == "total" and w[1].isdigit():
                total = int(w[1])
            else:
                fail(f"{path}:{n}: unexpected line {line!r}")
    if len(snap) != marks or total is None:
        fail(f"{path}: {len(snap)} marks for {marks} labels, total {total}")
    return {k: (snap[k + 1] if k + 1 in snap else total) - snap[k] for k in snap}


def load(d, kind):
    labels, notes = read_labels(os.path.join(d, "labels"))
    seg = (host_segments if kind == "host" else qemu_segments)(d, len(labels))
    rows = {}
    for k, (g, s, p, fr, x) in labels.items():
        if g == "-":
            continue
        rows[(g, s, p, fr)] = (seg[k], x)
        mark_of[(g, s, p, fr)] = k
    return rows, notes


# Functions whose inclusive count the host table shows (callgrind names).
FUNCS = {
    "detect": ["aarvis::detector::Detector::detect(", "aarvis::detector::Detector::search_template(",
               "aarvis::detector::Detector::verify_area(", "aarvis::detector::RegionTable::label(",
               "aarvis::detector::RegionTable::shape(", "aarvis::detector::Detector::blur_edges(",
               "aarvis::imaging::sobel_magnitude(", "aarvis::tracker::Tracker::init(",
               "aarvis::detector::ScaleFitter::fit("],
    "track": ["aarvis::tracker::Tracker::step(", "aarvis::tracker::Tracker::evaluate(",
              "aarvis::imaging::PyramidF<512, 512, 4>::build(",
              "aarvis::pipeline::DroguePipeline::check_integrity(",
              "aarvis::detector::ScaleFitter::fit(", "aarvis::pipeline::AppearanceMonitor::score(",
              "aarvis::pipeline::DroguePipeline::centre_contour(",
              "aarvis::pipeline::DroguePipeline::maybe_refresh_template("],
}


def inclusive(path, funcs):
    """Inclusive Ir of each function (name prefix) in one callgrind dump."""
    txt = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", "--auto=no",
                          path], capture_output=True, text=True, check=True).stdout
    out = []
    for fn in funcs:
        best = 0
        for line in txt.splitlines():
            m = re.match(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+\S*?:(.*)$", line)
            if m and m[2].startswith(fn):
                best = max(best, int(m[1].replace(",", "")))
        if best:
            out.append((fn.rstrip("(").replace("aarvis::", ""), best))
    return out


def mi(v):
    return "-" if v is None else f"{v / 1e6:.2f}"


def ms(v, ghz, ipc):
    return v / (ipc * ghz * 1e6)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host")
    ap.add_argument("--aarch64")
    a = ap.parse_args()
    runs = {}
    if a.host:
        runs["host"] = load(a.host, "host")
    if a.aarch64:
        runs["aarch64"] = load(a.aarch64, "aarch64")
    if not runs:
        fail("give --host DIR and/or --aarch64 DIR")
    keys = None
    for name, (rows, _) in runs.items():
        k = set(rows)
        if keys is not None and k != keys:
            fail("host and aarch64 runs have different segments (not the same budget_count?)")
        keys = k
    names = list(runs)
    ref = runs[names[0]][0]

    def val(name, key):
        r = runs[name][0].get(key)
        return None if r is None else r[0]

    def cols(key):
        return " | ".join(mi(val(n, key)) for n in names)

    hdr = " | ".join(f"{n} (M instr)" for n in names)
    sep = "|---" * (len(names))
    print("Notes from budget_count:")
    for line in runs[names[0]][1]:
        print(f"- {line}")
    print()

    # 1. Per cycle: every cycle's segments.
    cycles = sorted({(g, p, fr) for (g, s, p, fr) in ref})
    stages = ["acquire", "detect", "track", "track_refresh", "pose", "filter_publish"]
    print("## Cycles (each segment of each cycle; detect/track is the detect-or-track stage)\n")
    print("| case | param | frame | stage | extra | " + hdr + " |")
    print("|---|---|---|---|---" + sep + "|")
    worst = {n: (0, None) for n in names}
    for (g, p, fr) in cycles:
        if g in ("tracker",):
            continue
        for s in stages:
            key = (g, s, p, fr)
            if key not in ref:
                continue
            x = ref[key][1]
            print(f"| {g} | {p} | {fr} | {s} | {'' if x < 0 else x} | {cols(key)} |")
        for n in names:
            tot = sum(val(n, (g, s, p, fr)) or 0 for s in stages)
            if tot > worst[n][0]:
                worst[n] = (tot, (g, p, fr))
        print(f"| {g} | {p} | {fr} | **cycle** | | " +
              " | ".join(mi(sum(val(n, (g, s, p, fr)) or 0 for s in stages)) for n in names) + " |")
    print()

    # 2. Per stage: the largest count over every cycle run.
    print("## Largest count per stage over every case\n")
    print("| stage | " + hdr + " | at (case, param, frame) |")
    print("|---" + sep + "|---|")
    stage_max = {}
    for s in stages:
        for n in names:
            best = max(((v[0], k) for k, v in runs[n][0].items() if k[1] == s and k[0] != "tracker"),
                       default=(0, None))
            stage_max[(n, s)] = best
        at = stage_max[(names[-1], s)][1]
        print(f"| {s} | " + " | ".join(mi(stage_max[(n, s)][0]) for n in names) +
              f" | {'' if at is None else f'{at[0]} {at[2]} f{at[3]}'} |")
    print()

    # 3. The tracker alone: init, step, per-iteration cost per level.
    tk = sorted({(p, fr) for (g, s, p, fr) in ref if g == "tracker"})
    if tk:
        print("## Tracker alone (levels x max_iterations, every level forced to run them)\n")
        print("| side | levels | iterations | segment | " + hdr + " |")
        print("|---|---|---|---" + sep + "|")
        for (p, fr) in tk:
            for s in ("init", "step"):
                print(f"| {p} | {fr // 1000} | {fr % 1000} | {s} | {cols(('tracker', s, p, fr))} |")
        print()
        print("Per iteration, by level (differences of the rows above):\n")
        print("| side | level | " + " | ".join(f"{n} (k instr / iteration)" for n in names) + " |")
        print("|---|---" + "|---" * len(names) + "|")
        sides = sorted({p for p, _ in tk})
        for side in sides:
            frs = sorted(fr for p, fr in tk if p == side)
            levels = sorted({fr // 1000 for fr in frs})
            itmax = max(fr % 1000 for fr in frs)
            per = {}
            for n in names:
                prev = 0.0
                for lv in levels:
                    hi = val(n, ("tracker", "step", side, lv * 1000 + itmax))
                    lo = val(n, ("tracker", "step", side, lv * 1000 + 1))
                    it_cost = (hi - lo) / (itmax - 1)  # one iteration on every level
                    per[(n, lv - 1)] = it_cost - prev
                    prev = it_cost
            for lv in levels:
                print(f"| {side} | {lv - 1} | " +
                      " | ".join(f"{per[(n, lv - 1)] / 1e3:.1f}" for n in names) + " |")
        print()

    # 3b. What the pipeline adds to the tracker's step on a tracked frame
    # (integrity monitors, refresh test, bookkeeping): the pipeline's track
    # stage minus the tracker alone, same side, same forced iterations.
    if tk:
        shown = False
        for side in sorted({p for p, _ in tk}):
            levels = max(fr // 1000 for p, fr in tk if p == side)
            itmax = max(fr % 1000 for p, fr in tk if p == side)
            alone = ("tracker", "step", side, levels * 1000 + itmax)
            piped = ("track-max", "track", side, 1)
            if piped not in ref or alone not in ref:
                continue
            if not shown:
                print("The pipeline's track stage (frame 1, forced iterations) minus the tracker's"
                      " step alone on the same side: the integrity monitors, the refresh test and"
                      " bookkeeping:\n")
                print("| side | " + " | ".join(f"{n} (M instr)" for n in names) + " |")
                print("|---" + "|---" * len(names) + "|")
                shown = True
            print(f"| {side} | " + " | ".join(mi(val(n, piped) - val(n, alone)) for n in names) + " |")
        if shown:
            print()

    # 3c. Host only: callgrind's inclusive counts of the functions inside
    # the largest detect and track segments (exact, from the same dumps).
    if "host" in runs and a.host:
        for s in ("detect", "track"):
            best = stage_max.get(("host", s), (0, None))
            if best[1] is None:
                continue
            part = mark_of[best[1]] + 1
            path = os.path.join(a.host, f"cg.{part}")
            print(f"Host, inside the largest {s} segment ({best[1][0]} {best[1][2]} f{best[1][3]},"
                  f" {mi(best[0])} M): callgrind inclusive counts\n")
            print("| function | host (M instr) | share |")
            print("|---|---|---|")
            for fn, cnt in inclusive(path, FUNCS[s]):
                print(f"| `{fn}` | {mi(cnt)} | {100 * cnt / best[0]:.0f} % |")
            print()

    # 4. Worst cycle and its time on the cores (aarch64 counts), for the
    # board's pose (homography: every case but ellipse-*) and the ellipse pose.
    print("## Worst cycle\n")

    def worst_cycle(n, groups):
        best = (0, None)
        for (g, p, fr) in cycles:
            if g == "tracker" or not groups(g):
                continue
            tot = sum(val(n, (g, s, p, fr)) or 0 for s in stages)
            best = max(best, (tot, (g, p, fr)))
        return best

    def largest(n, s, groups):
        return max((v[0] for k, v in runs[n][0].items() if k[1] == s and k[0] != "tracker"
                    and groups(k[0])), default=0)

    variants = [("homography pose (the board's)", lambda g: not g.startswith("ellipse")),
                ("ellipse pose", lambda g: True)]
    for n in names:
        for vname, groups in variants:
            tot, at = worst_cycle(n, groups)
            print(f"- {n}, {vname}: worst measured cycle {mi(tot)} M instructions"
                  f" ({at[0]} {at[1]} frame {at[2]})")
    if "aarch64" in runs:
        print()
        print("| core (IPC) | pose | worst measured cycle (ms) | composed bound (ms) |"
              " composed / 16.7 ms |")
        print("|---|---|---|---|---|")
        for vname, groups in variants:
            tot = worst_cycle("aarch64", groups)[0]
            composed = sum(largest("aarch64", s, groups) for s in ("acquire", "pose", "filter_publish"))
            composed += max(largest("aarch64", s, groups) for s in ("detect", "track", "track_refresh"))
            print(f"| composed bound: {mi(composed)} M instructions | {vname} | | | |")
            for (name, ghz, ipc) in CORES + [A53_PESSIMISTIC]:
                print(f"| {name} (IPC {ipc}) | {vname} | {ms(tot, ghz, ipc):.2f} |"
                      f" {ms(composed, ghz, ipc):.2f} | {100 * ms(composed, ghz, ipc) / PERIOD_MS:.0f} % |")
        print()
        print("Largest count per stage, as time on an A53 at 1.2 GHz (IPC 0.7) and an A72 at 2 GHz"
              " (IPC 1.3):\n")
        print("| stage | A53 1.2 GHz (ms) | A72 2.0 GHz (ms) |")
        print("|---|---|---|")
        for s in stages:
            v = stage_max[("aarch64", s)][0]
            print(f"| {s} | {ms(v, 1.2, 0.7):.2f} | {ms(v, 2.0, 1.3):.2f} |")

if __name__ == "__main__":
    try:
        main()
    except OSError as e:
        fail(f"{e.filename}: {e.strerror}")
    except subprocess.CalledProcessError as e:
        fail(f"{' '.join(e.cmd)} failed: {e.stderr.strip()}")
