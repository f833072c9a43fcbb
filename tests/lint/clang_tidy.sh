#!/usr/bin/env bash
# clang-tidy over every translation unit of algo/, hal/, firmware/ and bsp/
# in the given build's compile_commands.json. Fails on any finding.
# Usage: clang_tidy.sh BUILD_DIR [PATH_PREFIX...]   (prefixes relative to the
# source tree, e.g. algo/tracker, to check only part of it)
set -euo pipefail
build_dir=$1
shift
prefixes="${*:-algo hal firmware bsp}"
src_dir=$(cd "$(dirname "$0")/../.." && pwd)
files=$(python3 - "$build_dir/compile_commands.json" "$src_dir" "$prefixes" <<'PY'
import json, sys
db, src, prefixes = sys.argv[1], sys.argv[2], sys.argv[3].split()
seen = set()
for e in json.load(open(db)):
    f = e["file"]
    rel = f[len(src) + 1:] if f.startswith(src + "/") else None
    if rel and any(rel == p or rel.startswith(p.rstrip("/") + "/") for p in prefixes) \
       and "/test/" not in rel and f not in seen:
        seen.add(f)
        print(f)
PY
)
[ -n "$files" ] || { echo "clang-tidy: no sources found"; exit 1; }
n=$(echo "$files" | wc -l)
echo "clang-tidy: $n files"
# -extra-arg: the sanitizer flags in the host build are irrelevant here.
echo "$files" | xargs -P 2 -n 4 clang-tidy -p "$build_dir" --quiet 2>&1 \
  | grep -v '^[0-9]* warnings\? generated' | tee "$build_dir/clang-tidy.log" || true
if grep -qE '(warning|error):' "$build_dir/clang-tidy.log"; then
  echo "clang-tidy: findings above"; exit 1
fi
echo "clang-tidy: clean"
