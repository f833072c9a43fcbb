#!/usr/bin/env python3
"""Layering check: layers only point down.

A file or a CMake target may use (include headers of, link libraries of) its
own layer and the layers below it, never a layer above.

  layering.py [--root DIR] [--targets FILE]

--root     the project tree to check (default: this script's ../..).
--targets  the target graph written at configure time by tests/lint/layering.cmake
           (<build>/layering_targets.tsv); without it only the includes are checked.

Include check: every .hpp/.h/.cpp/.cc under SCAN (test code skipped, see
EXEMPT) has its `#include "aarvis/..."` (or <aarvis/...>) lines checked
against HEADERS and ONLY; a relative include with "../" must stay inside its
component; a bare include ("x.hpp") found only in a higher layer's folder is
an upward include too.
Link check: every library and executable whose folder is in a layer (test code
skipped) has its LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES checked: no
dependency of a higher layer, and nothing defined by test code.
Exit status 1 and one line per finding when anything is wrong.
"""
import argparse
import pathlib
import re
import sys

# ---------------------------------------------------------------------------
# THE LAYER TABLE (the only place the rules live; adjust here).
# ---------------------------------------------------------------------------
# Layers, lowest first. Code may use its own layer and the layers before it.
LAYERS = ["algo", "hal", "firmware", "boards", "test"]

# Where each layer's code is (folders relative to the project root; the
# longest matching prefix wins). A folder in no entry is in no layer.
DIRS = {
    "algo/": "algo",          # imaging, detector, tracker, pose
    "hal/": "hal",            # include (interfaces), io, linux, sim (the sim board)
    "firmware/": "firmware",  # icd, calibration, config, executive, pipeline, can_link, topology, app
    "firmware/gse/": "boards",  # ground tools: canmon, replay, calib_tool, template_tool
    "bsp/": "boards",         # host-sim, arm64-mc
    "tests/sim/": "boards",   # the world model (aarvis/sim/) and the fault decorators
    "tests/": "test",         # test support, probes, test-only libraries
}

# Which layer an include prefix belongs to (longest matching prefix wins).
# An `aarvis/` include that matches no entry is a finding: add it here.
HEADERS = {
    "aarvis/imaging/": "algo",
    "aarvis/detector/": "algo",
    "aarvis/tracker/": "algo",
    "aarvis/pose/": "algo",
    "aarvis/hal/": "hal",     # interfaces; aarvis/hal/linux/, aarvis/hal/sim/ too
    "aarvis/io/": "hal",
    "aarvis/icd/": "firmware",
    "aarvis/calibration/": "firmware",
    "aarvis/config/": "firmware",
    "aarvis/integrity/": "firmware",
    "aarvis/executive/": "firmware",
    "aarvis/pipeline/": "firmware",
    "aarvis/can_link/": "firmware",
    "aarvis/recorder/": "firmware",
    "aarvis/topology/": "firmware",
    "aarvis/app/": "firmware",
    "aarvis/version/": "firmware",  # generated (firmware/version)
    "aarvis/sim/": "boards",  # the world model (tests/sim)
    "aarvis/bsp/": "boards",  # a board's own header (bsp/<board>/include)
    "aarvis/png/": "boards",  # the ground tools' PNG writer (firmware/gse/png)
}

# Narrower rules inside a layer: files in the folder (longest matching prefix
# wins) may include only these prefixes, whatever their layer.
ONLY = {
    "hal/": ["aarvis/hal/", "aarvis/io/", "aarvis/imaging/"],
    "hal/include/": ["aarvis/hal/"],
    "hal/io/": ["aarvis/io/", "aarvis/imaging/"],
}

# Prefixes a folder must not use although the layers would allow them
# (longest matching folder prefix wins; includes and links alike): the
# flight application sees the HAL's interfaces, never a board's drivers; a
# board uses no other board and the flight board nothing of the simulator.
FORBID = {
    "firmware/": ["aarvis/hal/linux/", "aarvis/hal/sim/"],
    "firmware/gse/": [],
    "bsp/arm64-mc/": ["aarvis/hal/sim/", "aarvis/sim/", "aarvis/bsp/host_sim"],
    "bsp/host-sim/": ["aarvis/bsp/arm64_mc"],
}
FORBID_LINKS = {
    "firmware/": ["hal/linux/", "hal/sim/"],
    "firmware/gse/": [],
    "bsp/arm64-mc/": ["hal/sim/", "tests/sim/", "bsp/host-sim/"],
    "bsp/host-sim/": ["bsp/arm64-mc/"],
}

# The folders whose sources are read by the include check.
SCAN = ["algo", "hal", "firmware", "bsp", "tests/sim"]

# Test code: a path with one of these folder names below its DIRS prefix.
# Exempt from the include rule; as a target, exempt from the link rule as the
# user, and the top layer ("test") as what is linked.
EXEMPT = {"test", "tests", "bench", "tools"}

# A component is the first folder below its group: algo/pose, hal/linux,
# firmware/app, bsp/host-sim; below these groups one level deeper
# (firmware/gse/replay, tests/sim/...). "../" must not leave a component.
GROUPS = ["algo/", "hal/", "firmware/", "firmware/gse/", "bsp/", "tests/", "tests/sim/"]
# ---------------------------------------------------------------------------

SOURCE_SUFFIXES = (".hpp", ".h", ".cpp", ".cc", ".c")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')


def longest(table, key):
    """The value of the longest key of `table` that `key` starts with."""
    best = None
    for prefix in table:
        if key.startswith(prefix) and (best is None or len(prefix) > len(best)):
            best = prefix
    return best


def layer_of_path(rel):
    p = longest(DIRS, rel if rel.endswith("/") else rel + "/")
    return DIRS[p] if p else None


def is_test_path(rel):
    """A file of test code: in an EXEMPT folder, or in the "test" layer's folders."""
    p = longest(DIRS, rel) or ""
    if p and DIRS[p] == "test":
        return True
    return any(part in EXEMPT for part in rel[len(p):].split("/")[:-1])


def component_of(rel):
    parts = rel.split("/")
    g = longest(GROUPS, rel)
    if not g:
        return parts[0] + "/"
    depth = g.count("/") + 1
    return "/".join(parts[:depth]) + "/"


def own_header(root, rel, comp, inc):
    """True if `inc` is in the include/ folder of a folder between the file and
    its component's root (its own component's, or sub-component's, header)."""
    d = pathlib.PurePosixPath(rel).parent
    while True:
        if (root / d / "include" / inc).is_file():
            return True
        if len(str(d)) <= len(comp.rstrip("/")) or str(d) == ".":
            return False
        d = d.parent


def rank(layer):
    return LAYERS.index(layer)


def check_table():
    bad = [f"layer table: {k} -> unknown layer {v}" for t in (DIRS, HEADERS)
           for k, v in t.items() if v not in LAYERS]
    return bad


def include_findings(root):
    findings = []
    files = []
    for top in SCAN:
        base = root / top
        if base.is_dir():
            files += [p for p in base.rglob("*") if p.suffix in SOURCE_SUFFIXES and p.is_file()]
    # Every header of the tree by its relative path, for bare includes.
    headers = [p.relative_to(root).as_posix() for top in list(SCAN) + ["tests"]
               if (root / top).is_dir() for p in (root / top).rglob("*")
               if p.suffix in (".hpp", ".h") and p.is_file()]
    for path in sorted(files):
        rel = path.relative_to(root).as_posix()
        if is_test_path(rel):
            continue
        layer = layer_of_path(rel)
        if layer is None:
            continue
        only_key = longest(ONLY, rel)
        forbid_key = longest(FORBID, rel)
        comp = component_of(rel)
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            delim, inc = m.groups()
            where = f"{rel}:{n}:"
            if inc.startswith("aarvis/"):
                if own_header(root, rel, comp, inc):
                    continue
                hp = longest(HEADERS, inc)
                if hp is None:
                    findings.append(f"{where} {layer} includes {inc}, a prefix not in the layer table")
                    continue
                hl = HEADERS[hp]
                if rank(hl) > rank(layer):
                    findings.append(f"{where} {layer} includes {inc} of a higher layer ({hl})")
                elif only_key and not any(inc.startswith(a) for a in ONLY[only_key]):
                    findings.append(f"{where} {layer} includes {inc}, not allowed in {only_key}"
                                    f" (only {', '.join(ONLY[only_key])})")
                elif forbid_key and any(inc.startswith(a) for a in FORBID[forbid_key]):
                    findings.append(f"{where} {layer} includes {inc}, forbidden in {forbid_key}")
                continue
            if delim != '"':
                continue
            if "../" in inc:
                target = (path.parent / inc).resolve()
                try:
                    trel = target.relative_to(root.resolve()).as_posix()
                except ValueError:
                    trel = None
                if trel is None or not trel.startswith(comp):
                    findings.append(f"{where} {layer} includes \"{inc}\", a relative path that"
                                    f" escapes its component ({comp})")
                    continue
            if (path.parent / inc).exists():
                continue
            # A bare include found through an include path: where is it?
            matches = [h for h in headers if h == inc or h.endswith("/" + inc)]
            if not matches or any(h.startswith(comp) for h in matches):
                continue
            layers = [layer_of_path(h) if not is_test_path(h) else "test" for h in matches]
            layers = [x for x in layers if x is not None]
            if layers and min(rank(x) for x in layers) > rank(layer):
                low = min(layers, key=rank)
                findings.append(f"{where} {layer} includes \"{inc}\" ({matches[0]})"
                                f" of a higher layer ({low})")
            else:
                # Another component's header by a bare name: which one the
                # include path picks is not visible here, so say it by path.
                findings.append(f"{where} {layer} includes \"{inc}\" ({matches[0]}) of another"
                                f" component by a bare name: use its aarvis/ path")
    return findings


def link_findings(targets_file):
    """targets_file (from layering.cmake), tab-separated lines:
       target <name> <type> <source dir> <sources, ;-separated>
       link   <name> <dependency target> <property>
    Folders and sources are relative to the project root."""
    targets, links = {}, []
    for raw in pathlib.Path(targets_file).read_text().splitlines():
        f = raw.split("\t")
        if f[0] == "target":
            name, ttype, sdir, srcs = f[1], f[2], f[3], f[4] if len(f) > 4 else ""
            srcs = [s for s in srcs.split(";") if s and not s.startswith("../")]
            test = bool(srcs) and all(is_test_path(s) for s in srcs)
            layer = "test" if test else layer_of_path(sdir)
            targets[name] = (sdir, layer, test)
        elif f[0] == "link":
            links.append((f[1], f[2], f[3]))
    props = {}
    for user, dep, prop in links:
        props.setdefault((user, dep), []).append(prop.replace("_LINK_LIBRARIES", "").replace("LINK_LIBRARIES", "LINK"))
    findings = []
    for (user, dep), via in props.items():
        if user not in targets or dep not in targets:
            continue
        usdir, ulayer, utest = targets[user]
        dsdir, dlayer, dtest = targets[dep]
        if utest or ulayer is None or dlayer is None:
            continue
        if rank(dlayer) > rank(ulayer):
            what = "test code" if dtest else "a higher layer"
            findings.append(f"{usdir}: target {user} ({ulayer}) links {dep} ({dsdir}) of {what}"
                            f" ({dlayer}) [{', '.join(via)}]")
            continue
        fk = longest(FORBID_LINKS, usdir.rstrip("/") + "/")
        dk = dsdir.rstrip("/") + "/"
        if fk and any(dk.startswith(a) for a in FORBID_LINKS[fk]):
            findings.append(f"{usdir}: target {user} ({ulayer}) links {dep} ({dsdir}),"
                            f" forbidden in {fk} [{', '.join(via)}]")
    return findings


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=str(pathlib.Path(__file__).resolve().parents[2]))
    ap.add_argument("--targets", help="<build>/layering_targets.tsv from tests/lint/layering.cmake")
    args = ap.parse_args()
    root = pathlib.Path(args.root).resolve()
    findings = check_table()
    if findings:
        print("\n".join(findings))
        return 2
    inc = include_findings(root)
    lnk = []
    if args.targets:
        if not pathlib.Path(args.targets).is_file():
            print(f"layering: no target graph {args.targets} (configure the build first)")
            return 2
        lnk = link_findings(args.targets)
    for line in inc + sorted(lnk):
        print(line)
    checked = "includes and links" if args.targets else "includes"
    if inc or lnk:
        print(f"layering: {len(inc)} upward include(s), {len(lnk)} upward link(s)")
        return 1
    print(f"layering: {checked} clean")
    return 0


if __name__ == "__main__":
    sys.exit(main())
