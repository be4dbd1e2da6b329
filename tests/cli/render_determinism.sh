#!/bin/bash
# Same flags -> same bytes, whatever the thread count (images and masks, both modes).
set -euo pipefail
BIN=${1:?usage: render_determinism.sh BIN_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$BIN/k10-make-test-model" --shape random --balls 400 --seed 9 -o "$TMP/blob.k10"
for mode in blend union; do
    for t in 1 2 3; do
        "$BIN/k10-render" "$TMP/blob.k10" --mode $mode --size 150x97 --view 33,21,2 \
            --threads $t --out "$TMP/$mode-$t.png" --mask "$TMP/$mode-$t.pgm" --quiet
    done
    for t in 2 3; do
        cmp "$TMP/$mode-1.png" "$TMP/$mode-$t.png"
        cmp "$TMP/$mode-1.pgm" "$TMP/$mode-$t.pgm"
    done
    echo "$mode: identical bytes for 1, 2 and 3 threads"
done
# The two modes differ (the blend is not the union), so the comparison above is not vacuous.
if cmp -s "$TMP/blend-1.pgm" "$TMP/union-1.pgm"; then
    echo "blend and union masks are identical: suspicious"
    exit 1
fi
