#!/usr/bin/env bash
# Installs the DBC check's node dependencies (candied, pinned by the committed
# package-lock.json) into DEST/node_modules with `npm ci`. Skips the install
# when DEST already holds the packages of this very lock file, so a re-run
# takes milliseconds; a fresh clone needs access to the npm registry.
# Usage: npm_setup.sh DEST_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dest=$1
command -v npm >/dev/null || { echo "npm_setup: npm not found (run toolchains/bootstrap-debian12.sh)" >&2; exit 1; }
mkdir -p "$dest"
want=$(sha256sum "$here/package-lock.json" "$here/package.json" | sha256sum | cut -d' ' -f1)
if [ -f "$dest/.installed" ] && [ "$(cat "$dest/.installed")" = "$want" ] \
   && [ -f "$dest/node_modules/candied/package.json" ]; then
  echo "npm_setup: candied already installed in $dest"
  exit 0
fi
cp "$here/package.json" "$here/package-lock.json" "$dest/"
rm -f "$dest/.installed"
(cd "$dest" && npm ci --no-audit --no-fund --loglevel=error)
echo "$want" > "$dest/.installed"
echo "npm_setup: installed $(node -p "require('$dest/node_modules/candied/package.json').version" 2>/dev/null || echo '?') candied into $dest"
