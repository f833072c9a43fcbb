#!/bin/sh
# budget_plugin_selftest: the instruction counter counts a loop of known
# length. budget_count --selftest runs 1e6 passes of a 2-instruction loop
# between two marks; the counted segment must be 2,000,000 plus the few
# instructions around the loop (at most 100).
#   selftest.sh qemu QEMU PLUGIN BUDGET_COUNT NM   (aarch64, the TCG plugin)
#   selftest.sh callgrind VALGRIND BUDGET_COUNT    (host, callgrind)
set -eu
mode=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
case "$mode" in
  qemu)
    qemu=$2 plugin=$3 bin=$4 nm=$5
    addr=$("$nm" "$bin" | awk '$3 == "aarvis_budget_mark" { print "0x" $1 }')
    [ -n "$addr" ] || { echo "selftest: no aarvis_budget_mark in $bin" >&2; exit 1; }
    "$qemu" -L /usr/aarch64-linux-gnu -plugin "$plugin,mark=$addr,out=$out/counts" \
      "$bin" --selftest > "$out/labels"
    # marks 1 and 2 bracket the loop
    seg=$(awk '$1 == "mark" && $2 == 1 { a = $3 } $1 == "mark" && $2 == 2 { b = $3 }
               END { if (a == "" || b == "") print "none"; else print b - a }' "$out/counts")
    ;;
  callgrind)
    valgrind=$2 bin=$3
    "$valgrind" --tool=callgrind --dump-before=aarvis_budget_mark \
      --callgrind-out-file="$out/cg" "$bin" --selftest > "$out/labels" 2> "$out/log"
    # part 2 is what ran from mark 1 to mark 2
    seg=$(awk '/^summary:/ { print $2 }' "$out/cg.2" 2>/dev/null || echo none)
    ;;
  *) echo "usage: selftest.sh qemu|callgrind ..." >&2; exit 2 ;;
esac
grep -q '^mark 1 selftest|loop|' "$out/labels" || { echo "selftest: labels missing" >&2; exit 1; }
echo "selftest ($mode): loop segment $seg instructions (expected 2000000..2000100)"
[ "$seg" != none ] && [ "$seg" -ge 2000000 ] && [ "$seg" -le 2000100 ]
