#!/usr/bin/env bash
# Static check of the flight-path sources (algo/, hal/ interfaces and drivers,
# firmware flight code): no heap-allocating types, no dynamic-size Eigen, no
# exceptions or RTTI. Host-only folders (test/, tests/, gse/, tools/, sim/) are
# exempt. Comments are not code: they are stripped before matching. A line
# that must stay (init-only code) carries `// flight-ok: <reason>`.
set -uo pipefail
src_dir=$(cd "$(dirname "$0")/../.." && pwd)
cd "$src_dir"
python3 - <<'PY'
import pathlib, re, sys
pattern = re.compile(
    r"\bnew\b\s+[A-Za-z_:(]|\bmalloc\(|\bcalloc\(|\brealloc\(|"
    r"std::(vector|string|function|map|unordered_map|list|deque|shared_ptr|make_shared|make_unique)\b|"
    r"\bthrow\b|\btry\b\s*\{|dynamic_cast|typeid|Eigen::Dynamic|\bMatrixX[dfi]\b|\bVectorX[dfi]\b|\bArrayXX?[dfi]\b")
exempt = re.compile(r"/(test|tests|gse|tools|sim)/")
strings = re.compile(r'"(\\.|[^"\\])*"')
hits = []
for root in ("algo", "hal", "firmware"):
    for path in sorted(pathlib.Path(root).rglob("*")):
        if path.suffix not in (".hpp", ".h", ".cpp", ".cc") or exempt.search("/" + str(path)):
            continue
        in_block = False
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if "flight-ok:" in line:
                continue
            code = strings.sub('""', line)
            if in_block:
                end = code.find("*/")
                if end < 0:
                    continue
                code, in_block = code[end + 2:], False
            code = re.sub(r"/\*.*?\*/", "", code)
            if "/*" in code:
                code, in_block = code[:code.find("/*")], True
            code = code.split("//", 1)[0]
            if pattern.search(code):
                hits.append(f"{path}:{n}: {line.strip()}")
if hits:
    print("flight-path rule violations:")
    print("\n".join(hits))
    sys.exit(1)
print("flight-path sources: clean")
PY
