#!/bin/bash
# k10-render --mask against POV-Ray's render of the pov-mask export of the same level, kernel,
# threshold and camera: at 256x256 at least 99.5 % of the pixels must agree.
set -euo pipefail
BIN=${1:?usage: render_povray_check.sh BIN_DIR}
HERE=$(cd "$(dirname "$0")" && pwd)
if ! command -v povray >/dev/null; then
    echo "SKIP: povray is not installed (deploy/setup.sh installs it)"
    exit 77 # ctest's skip code
fi
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"

"$BIN/k10-make-test-model" --shape ring --balls 32 -o ring.k10
"$BIN/k10-make-test-model" --shape random --balls 300 --seed 5 -o blob.k10
"$BIN/k10-preprocess" build synth:torus --resolution 48 -o torus.k10 --quiet
"$BIN/k10-preprocess" build synth:genus2 --resolution 48 -o genus2.k10 --quiet

levels() { # level 0 and the coarsest level of a model
    "$BIN/k10-preprocess" info "$1" --json |
        python3 -c 'import json,sys; n=len(json.load(sys.stdin)["levels"]); print(*sorted({0, n-1}))'
}

check() { # model level mode view
    local model=$1 level=$2 mode=$3 view=$4 tag
    tag=$(basename "$model" .k10)_${level}_${mode}_${view//,/_}
    "$BIN/k10-render" "$model" --level "$level" --mode "$mode" --size 256x256 --view "$view" \
        --mask "k_$tag.pgm" --quiet
    "$BIN/k10-preprocess" export "$model" --level "$level" --format pov-mask --size 256x256 \
        --view "$view" -o "$tag.pov"
    povray +I"$tag.pov" +O"p_$tag.ppm" +FP +W256 +H256 -D -A +WT2 -GA >/dev/null 2>&1 ||
        { echo "povray failed on $tag.pov"; exit 1; }
    echo -n "$tag: "
    python3 "$HERE/render_mask_compare.py" "k_$tag.pgm" "p_$tag.ppm" 99.5
}

check ring.k10 0 blend 30,25,2
check ring.k10 0 blend -70,60,1.6
check blob.k10 0 blend 40,25,2
check blob.k10 0 blend 200,-35,1.8
for m in torus genus2; do
    for l in $(levels $m.k10); do
        check $m.k10 "$l" blend 30,25,2
        check $m.k10 "$l" blend 120,-20,2.5
    done
done
echo "all masks agree with POV-Ray"
