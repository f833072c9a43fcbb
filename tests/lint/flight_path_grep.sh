#!/usr/bin/env bash
# Static check of the flight-path sources (algo/, hal/ interfaces and drivers,
# firmware flight code): no heap-allocating types, no dynamic-size Eigen, no
# exceptions or RTTI. Host-only folders (test/, gse/, sim/, tools/) are exempt.
# A line that must stay (init-only code) carries `// flight-ok: <reason>`.
set -uo pipefail
src_dir=$(cd "$(dirname "$0")/../.." && pwd)
cd "$src_dir"
pattern='\bnew\b[[:space:]]+[A-Za-z_:]|\bmalloc\(|\bcalloc\(|\brealloc\(|std::(vector|string|function|map|unordered_map|list|deque|shared_ptr|make_shared|make_unique)\b|\bthrow\b|\btry\b[[:space:]]*\{|dynamic_cast|typeid|Eigen::Dynamic|Matrix[X][dfi]|Vector[X][dfi]|Array[X]{1,2}[dfi]'
hits=$(grep -rnE "$pattern" --include='*.hpp' --include='*.h' --include='*.cpp' algo hal firmware \
       | grep -vE '/(test|tests|gse|tools|sim)/' | grep -v 'flight-ok:')
if [ -n "$hits" ]; then
  echo "flight-path rule violations:"; echo "$hits"; exit 1
fi
echo "flight-path sources: clean"
