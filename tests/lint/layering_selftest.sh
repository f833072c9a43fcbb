#!/usr/bin/env bash
# Proof that tests/lint/layering.py (with layering.cmake) fires: configures the
# fixture project fixtures/layering (final layout, clean) and checks that it
# passes; then adds one violation of each kind (upward include, include not
# allowed in hal/io, "../" out of the component, bare include of a higher
# layer, bare include of another component's header, unknown aarvis/
# prefix, a driver header the firmware may not see; upward PRIVATE link
# through an ALIAS, upward INTERFACE link, link of a test library) and checks that the
# report is exactly those, so the component test's use of the world model
# (exempt) and the components' own headers are not reported.
# usage: layering_selftest.sh [work dir]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${1:-$(mktemp -d)}
rm -rf "$work"
mkdir -p "$work"
src=$work/src
cp -r "$here/fixtures/layering" "$src"

check() {  # configure the fixture and run the check; output in $work/out, status in $rc
  if ! cmake -S "$src" -B "$work/build" -DLAYERING_CMAKE="$here/layering.cmake" >"$work/cmake.log" 2>&1; then
    cat "$work/cmake.log"
    echo "FAIL: the fixture does not configure"
    exit 1
  fi
  rc=0
  "$here/layering.py" --root "$src" --targets "$work/build/layering_targets.tsv" >"$work/out" 2>&1 || rc=$?
}

check
if [[ $rc -ne 0 ]]; then
  cat "$work/out"
  echo "FAIL: the clean fixture is reported (status $rc)"
  exit 1
fi
echo "clean fixture: passes"

echo '#include "aarvis/icd/messages.h"' >>"$src/algo/imaging/src/image.c"
echo '#include "aarvis/tracker/tracker.h"' >>"$src/hal/io/src/pgm.c"
echo '#include "../../icd/src/private.h"' >>"$src/firmware/app/src/app.c"
echo '#include "world.h"' >>"$src/firmware/app/src/app.c"
echo '#include "pgm.h"' >>"$src/firmware/app/src/app.c"
echo '#include "aarvis/bogus/thing.h"' >>"$src/firmware/icd/src/messages.c"
echo '#include "aarvis/hal/linux/driver.h"' >>"$src/firmware/icd/src/messages.c"
echo 'target_link_libraries(fx_app PRIVATE fx::sim_scene)' >>"$src/firmware/app/CMakeLists.txt"
echo 'target_link_libraries(fx_io INTERFACE fx_icd)' >>"$src/hal/io/CMakeLists.txt"
echo 'target_link_libraries(fx_imaging PRIVATE fx_imaging_testlib)' >>"$src/algo/imaging/CMakeLists.txt"

check
cat >"$work/expected" <<'OUT'
algo/imaging/src/image.c:3: algo includes aarvis/icd/messages.h of a higher layer (firmware)
firmware/app/src/app.c:5: firmware includes "../../icd/src/private.h", a relative path that escapes its component (firmware/app/)
firmware/app/src/app.c:6: firmware includes "world.h" (tests/sim/include/aarvis/sim/world.h) of a higher layer (boards)
firmware/app/src/app.c:7: firmware includes "pgm.h" (hal/io/include/aarvis/io/pgm.h) of another component by a bare name: use its aarvis/ path
firmware/icd/src/messages.c:3: firmware includes aarvis/bogus/thing.h, a prefix not in the layer table
firmware/icd/src/messages.c:4: firmware includes aarvis/hal/linux/driver.h, forbidden in firmware/
hal/io/src/pgm.c:3: hal includes aarvis/tracker/tracker.h, not allowed in hal/io/ (only aarvis/io/, aarvis/imaging/)
algo/imaging: target fx_imaging (algo) links fx_imaging_testlib (algo/imaging) of test code (test) [LINK, INTERFACE]
firmware/app: target fx_app (firmware) links fx_sim_scene (tests/sim) of a higher layer (boards) [LINK, INTERFACE]
hal/io: target fx_io (hal) links fx_icd (firmware/icd) of a higher layer (firmware) [INTERFACE]
layering: 7 upward include(s), 3 upward link(s)
OUT
if [[ $rc -ne 1 ]] || ! diff -u "$work/expected" "$work/out"; then
  echo "FAIL: the violations are not reported as expected (status $rc; - expected, + reported)"
  exit 1
fi
echo "fixture with violations: each reported, nothing else"
