#!/usr/bin/env bash
# clang-tidy over every translation unit of algo/, hal/, firmware/ and bsp/
# in the given build's compile_commands.json. Fails on any finding.
set -euo pipefail
build_dir=$1
src_dir=$(cd "$(dirname "$0")/../.." && pwd)
files=$(python3 - "$build_dir/compile_commands.json" "$src_dir" <<'PY'
import json, sys
db, src = sys.argv[1], sys.argv[2]
seen = set()
for e in json.load(open(db)):
    f = e["file"]
    rel = f[len(src) + 1:] if f.startswith(src + "/") else None
    if rel and rel.split("/")[0] in ("algo", "hal", "firmware", "bsp") \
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
