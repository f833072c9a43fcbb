#!/usr/bin/env bash
# cppcheck over algo/, hal/, firmware/ and bsp/ sources. Fails on any finding.
# passedByValue is off: image views and small PODs are passed by value on
# purpose, like std::span (trivially copyable, 24 bytes, no aliasing).
# Other suppressions are justified in place with `// cppcheck-suppress <id> -- why`.
set -euo pipefail
src_dir=$(cd "$(dirname "$0")/../.." && pwd)
build_dir=$1
cd "$src_dir"
mapfile -t files < <(find algo hal firmware bsp -name '*.cpp' -not -path '*/test/*' | sort)
incs=()
for d in $(find algo hal firmware bsp -type d -name include); do incs+=(-I "$d"); done
cppcheck --std=c++17 --language=c++ --enable=warning,style,performance,portability \
  --inline-suppr --error-exitcode=1 --quiet \
  --suppress=missingIncludeSystem --suppress=unusedFunction \
  --suppress=unmatchedSuppression \
  --suppress=passedByValue \
  --cppcheck-build-dir="$build_dir" \
  "${incs[@]}" "${files[@]}"
echo "cppcheck: clean (${#files[@]} files)"
