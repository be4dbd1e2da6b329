#!/bin/bash
# The tracer's packed loops and the plain ones they replaced (K10_SWEEP_SCALAR=1, kept for
# side-by-side benchmarks) give the same bytes: images and masks, 1 and 2 threads, 4 samples.
set -euo pipefail
BIN=${1:?usage: render_sweep_paths.sh BIN_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# A random blob (about 2 kernels active at a hit: the scalar loops) and a ring (about 19: the
# packed ones).
"$BIN/k10-make-test-model" --shape random --balls 600 --seed 5 -o "$TMP/blob.k10"
"$BIN/k10-make-test-model" --shape ring --balls 300 -o "$TMP/ring.k10"
for model in ring blob; do
    for t in 1 2; do
        for path in 0 1; do
            K10_SWEEP_SCALAR=$path "$BIN/k10-render" "$TMP/$model.k10" --size 160x120 \
                --view 40,25,2 --samples 4 --threads $t --out "$TMP/$path-$t.png" \
                --mask "$TMP/$path-$t.pgm" --quiet
        done
        cmp "$TMP/0-$t.png" "$TMP/1-$t.png"
        cmp "$TMP/0-$t.pgm" "$TMP/1-$t.pgm"
    done
done
# The object (the blob, rendered last) is in the picture, so the comparison is not between two empty masks.
lit=$(tail -c +16 "$TMP/0-1.pgm" | tr -d '\000' | wc -c)
if [ "$lit" -lt 1000 ]; then
    echo "the mask is empty: the comparison proves nothing"
    exit 1
fi
echo "packed and plain sweep loops: identical bytes ($lit object pixels)"
