#!/usr/bin/env bash
# Same bytes from two builds: tests/bench/compare_builds.sh OLD_BIN NEW_BIN [WORK_DIR]
# Builds models (the synth shapes, and the mushroom, bunny and skull of K10_DATA when present)
# with each build's k10-preprocess, renders every model at three levels and three views in blend
# and union (images and masks) and exports a level, then compares every file with cmp. For
# refactorings that must not change behaviour (issue 12). Prints the differing files and a count.
set -u
old=${1:?usage: compare_builds.sh OLD_BIN NEW_BIN [WORK_DIR]}
new=${2:?usage: compare_builds.sh OLD_BIN NEW_BIN [WORK_DIR]}
work=${3:-$(mktemp -d)}
mkdir -p "$work"
data=${K10_DATA:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/data}
export K10_THREADS=${K10_THREADS:-2}
generate() { # BIN OUT
    local bin=$1 out=$2 m l v levels
    mkdir -p "$out"
    for s in sphere torus genus2 hollow tube-knot; do
        "$bin/k10-preprocess" build "synth:$s" --resolution 48 -o "$out/$s.k10" --quiet
    done
    local models="torus genus2 hollow"
    if [ -f "$data/meshes/bunny00.off" ]; then
        "$bin/k10-preprocess" build "$data/meshes/mushroom.off" --resolution 105 -o "$out/mushroom.k10" --quiet
        "$bin/k10-preprocess" build "$data/meshes/bunny00.off" --resolution 160 -o "$out/bunny.k10" --quiet
        "$bin/k10-preprocess" build "$data/volumes/skull_2.9.inr" --threshold 2.9 -o "$out/skull.k10" --quiet
        models="$models mushroom bunny skull"
    fi
    for m in $models; do
        levels=$("$bin/k10-preprocess" info "$out/$m.k10" --json |
            python3 -c 'import json,sys; n=len(json.load(sys.stdin)["levels"]); print(0, n//2, n-1)')
        for l in $levels; do
            for v in 30,20,3 200,-40,2.2 90,60,0.6; do
                "$bin/k10-render" "$out/$m.k10" --level "$l" --view "$v" --size 200x160 \
                    --out "$out/$m-$l-$v.png" --mask "$out/$m-$l-$v.pgm" --quiet
                "$bin/k10-render" "$out/$m.k10" --level "$l" --view "$v" --mode union \
                    --size 160x120 --out "$out/$m-$l-$v-u.png" --quiet
            done
        done
    done
    "$bin/k10-preprocess" export "$out/torus.k10" --level 2 --format pov -o "$out/torus.pov"
    "$bin/k10-preprocess" export "$out/torus.k10" --level 2 --format ply -o "$out/torus.ply"
}
generate "$old" "$work/old" > "$work/old.log" 2>&1 || { echo "the old build failed: $work/old.log"; exit 1; }
generate "$new" "$work/new" > "$work/new.log" 2>&1 || { echo "the new build failed: $work/new.log"; exit 1; }
n=0 d=0
for f in "$work"/old/*; do
    n=$((n + 1))
    cmp -s "$f" "$work/new/$(basename "$f")" || { d=$((d + 1)); echo "differs: $(basename "$f")"; }
done
echo "$n files compared, $d differ ($work)"
[ "$d" = 0 ]
