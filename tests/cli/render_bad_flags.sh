#!/bin/bash
# k10-render rejects bad input with one line on stderr and exit code 2; a good run exits 0 and
# prints the JSON report.
set -uo pipefail
BIN=${1:?usage: render_bad_flags.sh BIN_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$BIN/k10-make-test-model" --shape ring --balls 16 -o "$TMP/ring.k10" || exit 1
fail=0
expect2() { # description, then the arguments
    local what=$1
    shift
    "$BIN/k10-render" "$@" >"$TMP/out" 2>"$TMP/err"
    local rc=$? lines
    lines=$(wc -l <"$TMP/err")
    if [ $rc -ne 2 ] || [ "$lines" -ne 1 ]; then
        echo "FAIL $what: exit $rc, $lines stderr lines:"
        cat "$TMP/err"
        fail=1
    else
        echo "ok   $what: $(cat "$TMP/err")"
    fi
}
M="$TMP/ring.k10"
expect2 "level out of range" "$M" --level 3
expect2 "negative level" "$M" --level -1
expect2 "size 0" "$M" --size 0x64
expect2 "size without x" "$M" --size 64
expect2 "view with two numbers" "$M" --view 10,20
expect2 "view at the pole" "$M" --view 10,90,3
expect2 "view distance 0" "$M" --view 10,20,0
expect2 "view not numbers" "$M" --view a,b,c
expect2 "unknown mode" "$M" --mode smooth
expect2 "missing model" "$TMP/none.k10"
expect2 "not a model" "$TMP/err"
expect2 "unknown flag" "$M" --bogus
expect2 "no model argument" --size 64x64
expect2 "unwritable output" "$M" --size 8x8 --out /nonexistent/dir/x.png
expect2 "samples 0" "$M" --size 8x8 --out "$TMP/x.png" --samples 0
expect2 "samples above the limit" "$M" --size 8x8 --out "$TMP/x.png" --samples 257
expect2 "samples not a number" "$M" --size 8x8 --out "$TMP/x.png" --samples many
expect2 "unknown colour" "$M" --size 8x8 --out "$TMP/x.png" --colour mauve-ish
expect2 "bad hex colour" "$M" --size 8x8 --out "$TMP/x.png" --colour '#12345'
expect2 "unknown background" "$M" --size 8x8 --out "$TMP/x.png" --background white:nothing
expect2 "unknown light" "$M" --size 8x8 --out "$TMP/x.png" --light sun
expect2 "light below the pole" "$M" --size 8x8 --out "$TMP/x.png" --light 10,-95
expect2 "unknown colour-by" "$M" --size 8x8 --out "$TMP/x.png" --colour-by depth
expect2 "level-error without a reference" "$M" --size 8x8 --out "$TMP/x.png" --colour-by level-error
[ -e "$TMP/x.png" ] && { echo "FAIL: a rejected run wrote its image"; fail=1; }
# The default look is the same bytes as naming it; --samples 1 is the plain image; the options
# change it.
"$BIN/k10-render" "$M" --size 64x48 --out "$TMP/plain.png" 2>/dev/null || fail=1
"$BIN/k10-render" "$M" --size 64x48 --out "$TMP/named.png" --samples 1 --colour clay \
    --background slate --light camera 2>/dev/null || fail=1
cmp -s "$TMP/plain.png" "$TMP/named.png" || { echo "FAIL: the default look changed"; fail=1; }
for opts in "--samples 4" "--colour #3060c0" "--background white:black" "--light headlight" \
    "--light 200,40"; do
    # shellcheck disable=SC2086
    "$BIN/k10-render" "$M" --size 64x48 --out "$TMP/opt.png" $opts 2>/dev/null ||
        { echo "FAIL: $opts did not run"; fail=1; }
    cmp -s "$TMP/plain.png" "$TMP/opt.png" && { echo "FAIL: $opts changed nothing"; fail=1; }
    echo "ok   $opts"
done
"$BIN/k10-render" "$M" --size 64x48 --out "$TMP/ok.png" --mask "$TMP/ok.pgm" --json >"$TMP/json" ||
    { echo "FAIL good run"; fail=1; }
python3 - "$TMP/json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
for key in ("trace_ms", "rays", "mrays_per_s", "primitives", "level", "size"):
    assert key in j, key
assert j["rays"] == 2 * 64 * 48 and j["primitives"] == 16 and j["size"] == [64, 48], j
print("ok   json", j)
PY
[ "$(head -c 8 "$TMP/ok.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a ] ||
    { echo "FAIL: not a PNG"; fail=1; }
[ "$(head -c 2 "$TMP/ok.pgm")" = P5 ] || { echo "FAIL: not a PGM"; fail=1; }
exit $fail
