#!/usr/bin/env python3
"""Stack-usage check of the flight code.

Flight targets are built with -fstack-usage (cmake/AarvisRules.cmake), which
writes a .su file next to each object: one line per function,
"file:line:col:function<TAB>bytes<TAB>static|dynamic|dynamic,bounded".

  check_stack.py BUILD_DIR [--bound BYTES] [--top N] [--markdown FILE]

Reads every .su of the flight targets in BUILD_DIR (test probes under
tests/ are skipped), and fails (exit 1) if
  - a function's frame exceeds the bound (default 16 KiB), or
  - a function has an unbounded `dynamic` frame (alloca / VLA);
`dynamic,bounded` frames are listed. It prints the N largest frames.

If the objects were also compiled with -fcallgraph-info=su (GCC writes a .ci
call graph next to each object), it also computes the worst call chain: the
path through the static call graph with the largest sum of frames, and
fails if that sum exceeds --chain-bound (default 64 KiB). Calls through
pointers / virtual functions and calls into libraries not built here have
no known frame and count as 0 (listed as such). Recursion is reported.
"""
import argparse
import collections
import os
import re
import sys

FLIGHT_DIR = re.compile(r"/CMakeFiles/(aarvis[_-][^/]*)\.dir/")


def find(build, ext):
    for root, dirs, files in os.walk(build):
        rel = os.path.relpath(root, build)
        if rel.split(os.sep)[0] == "tests" or "fuzz" in rel.split(os.sep)[0]:
            dirs[:] = []
            continue
        for f in files:
            if f.endswith(ext):
                path = os.path.join(root, f)
                if FLIGHT_DIR.search(path + "/"):
                    yield path


def read_su(paths):
    rows = []
    for path in paths:
        target = FLIGHT_DIR.search(path).group(1)
        with open(path, encoding="utf-8", errors="replace") as f:
            for line in f:
                parts = line.rstrip("\n").split("\t")
                if len(parts) != 3:
                    continue
                where, size, kind = parts
                rows.append((int(size), kind, where, target))
    return rows


NODE = re.compile(r'node:\s*\{\s*title:\s*"((?:[^"\\]|\\.)*)"\s*label:\s*"((?:[^"\\]|\\.)*)"')
EDGE = re.compile(r'edge:\s*\{\s*sourcename:\s*"((?:[^"\\]|\\.)*)"\s*targetname:\s*"((?:[^"\\]|\\.)*)"')
BYTES = re.compile(r"\\n(\d+) bytes \(([^)]*)\)")


def read_ci(paths):
    frames = {}   # title -> (bytes, label)
    names = {}
    calls = collections.defaultdict(set)
    for path in paths:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        for title, label in NODE.findall(text):
            names.setdefault(title, label.split("\\n")[0])
            m = BYTES.search(label)
            if m:
                size = int(m.group(1))
                if size >= frames.get(title, (-1, ""))[0]:
                    frames[title] = (size, label.split("\\n")[0])
        for src, dst in EDGE.findall(text):
            calls[src].add(dst)
    return frames, names, calls


def worst_chain(frames, names, calls):
    memo = {}
    recursive = set()
    on_stack = set()
    sys.setrecursionlimit(100000)

    def visit(fn):
        if fn in memo:
            return memo[fn]
        if fn in on_stack:
            recursive.add(fn)
            return (0, [])
        on_stack.add(fn)
        best = (0, [])
        for callee in calls.get(fn, ()):
            c = visit(callee)
            if c[0] > best[0]:
                best = c
        on_stack.discard(fn)
        own = frames.get(fn, (0, ""))[0]
        memo[fn] = (own + best[0], [fn] + best[1])
        return memo[fn]

    top = (0, [])
    for fn in frames:
        r = visit(fn)
        if r[0] > top[0]:
            top = r
    unknown = sorted({names.get(c, c) for f in frames for c in calls.get(f, ()) if c not in frames})
    return top, recursive, unknown


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--bound", type=int, default=16 * 1024)
    ap.add_argument("--chain-bound", type=int, default=64 * 1024)
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--markdown", help="also write the report as Markdown to this file")
    a = ap.parse_args()

    su = sorted(find(a.build, ".su"))
    if not su:
        print(f"check_stack: no .su files under {a.build} (build the flight targets first)")
        return 1
    rows = read_su(su)
    rows.sort(key=lambda r: -r[0])
    over = [r for r in rows if r[0] > a.bound]
    # An unbounded frame in project code fails; in a third-party header
    # (Eigen's alloca, bounded only by EIGEN_STACK_ALLOCATION_LIMIT) it is
    # flagged and listed.
    dynamic_all = [r for r in rows if r[1] == "dynamic"]
    dynamic = [r for r in dynamic_all if not r[2].startswith("/usr/")]
    third_party = [r for r in dynamic_all if r[2].startswith("/usr/")]
    bounded = [r for r in rows if r[1] == "dynamic,bounded"]
    out = []
    out.append(f"{len(rows)} functions in {len(su)} .su files "
               f"({len({r[3] for r in rows})} flight targets); bound {a.bound} bytes per frame")
    out.append("")
    out.append(f"| bytes | kind | function (file:line) | target |")
    out.append("|---:|---|---|---|")
    for size, kind, where, target in rows[: a.top]:
        out.append(f"| {size} | {kind} | `{where}` | {target} |")
    out.append("")
    out.append(f"frames over the bound: {len(over)}; unbounded dynamic: {len(dynamic)} in project "
               f"code, {len(third_party)} in third-party headers (flagged, not failed); "
               f"dynamic,bounded: {len(bounded)} (largest {min(a.top, len(bounded))} listed)")
    for size, kind, where, target in dynamic + third_party + bounded[: a.top]:
        out.append(f"  {kind}: {size} bytes `{where}` ({target})")

    status = 0 if not over and not dynamic else 1
    # Call graphs of the flight objects only (those that have a .su).
    ci = sorted(p for p in find(a.build, ".ci") if os.path.exists(p[:-3] + ".su"))
    if ci:
        frames, names, calls = read_ci(ci)
        (total, chain), recursive, unknown = worst_chain(frames, names, calls)
        out.append("")
        out.append(f"worst static call chain ({len(ci)} .ci files, {len(frames)} functions): "
                   f"{total} bytes, bound {a.chain_bound}")
        for fn in chain:
            size, name = frames.get(fn, (0, names.get(fn, fn)))
            out.append(f"  {size:7d}  {name}")
        out.append(f"recursive functions: {len(recursive)}"
                   + ("".join(f"\n  {names.get(r, r)}" for r in sorted(recursive))))
        out.append(f"callees without a frame here (library, built-in or indirect; counted as 0): "
                   f"{len(unknown)}")
        if total > a.chain_bound:
            status = 1
    else:
        out.append("")
        out.append("no .ci files (build with -fcallgraph-info=su for the call chain)")
    out.append("")
    out.append("result: " + ("PASS" if status == 0 else "FAIL"))
    text = "\n".join(out)
    print(text)
    if a.markdown:
        with open(a.markdown, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    return status


if __name__ == "__main__":
    sys.exit(main())
