#!/usr/bin/env bash
# Continuous levels (geomorphs) on a synthetic shape, in blend and union mode: the silhouette
# changes little, and less for a smaller step in t (geomorph_masks.py); a level outside [0, L]
# is refused with one line and exit 2.
source "$(dirname "$0")/lib.bash"
HERE="$(dirname "$0")"
"$BIN/k10-preprocess" build synth:torus --resolution 48 -o "$WORK/torus.k10" --report "$WORK/torus.json" --quiet \
  || { echo "FAIL: build synth:torus"; exit 1; }
LEVELS=$(json_get "$WORK/torus.json" "len(d['levels'])")
[ "$LEVELS" -ge 4 ] && pass || fail "synth:torus has only $LEVELS levels"
for mode in blend union; do
  python3 "$HERE/geomorph_masks.py" "$BIN/k10-render" "$WORK/torus.k10" "$LEVELS" $mode 30,40,3 "$WORK" 0.5 \
    && pass || fail "torus $mode geomorph continuity"
done
# The image between two levels differs from both (the morph is not a copy of either level).
R() { "$BIN/k10-render" "$WORK/torus.k10" --size 96x96 --quiet "$@"; }
R --level 2 --out "$WORK/a.png" && R --level 2.5 --out "$WORK/b.png" && R --level 3 --out "$WORK/c.png" \
  || fail "render levels 2, 2.5, 3"
if cmp -s "$WORK/a.png" "$WORK/b.png" || cmp -s "$WORK/b.png" "$WORK/c.png"; then fail "level 2.5 equals a stored level"; else pass; fi
# Same bytes on any thread count between levels too.
R --level 2.5 --threads 1 --out "$WORK/t1.png" && R --level 2.5 --threads 2 --out "$WORK/t2.png" \
  && cmp -s "$WORK/t1.png" "$WORK/t2.png" && cmp -s "$WORK/t1.png" "$WORK/b.png" && pass \
  || fail "level 2.5 differs between thread counts"
expect_error 2 "out of range" R --level "$((LEVELS - 1)).01" --out "$WORK/out.png"
expect_error 2 "out of range" R --level -0.1 --out "$WORK/out.png"
expect_error 2 "out of range" R --level inf --out "$WORK/out.png"
expect_error 2 "level" R --level 1.5x --out "$WORK/out.png"
finish
