#!/usr/bin/env bash
# Issue 3's quality targets on the real meshes (skipped when K10_DATA / ../shared/data is
# absent, as in a user's fresh clone): the bunny at 256, best level with <= 3,000 primitives at
# IoU >= 0.975 and hausdorff_rel <= 0.01, with <= 1,000 at IoU >= 0.95; the mushroom at 105, the
# level with <= 19 % of level 0's primitives at IoU >= 0.97; every level keeps b0 = 1, b1 = 0.
# Builds are deterministic (bounded by work, not time), so these figures do not depend on load.
source "$(dirname "$0")/lib.bash"
DATA="${K10_DATA:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/data}"
if [ ! -f "$DATA/meshes/bunny00.off" ] || [ ! -f "$DATA/meshes/mushroom.off" ]; then
  echo "real meshes not found under $DATA; skipped"
  exit 77 # ctest's skip code for these scripts (tests/CMakeLists.txt)
fi

# check REPORT EXPR MESSAGE: EXPR (Python, over the report's levels L and level 0's count n0)
# must be true.
check() {
  local ok
  ok=$(python3 -c "
import json, sys
r = json.load(open(sys.argv[1])); L = r['levels']; n0 = L[0]['primitives']
def best(count): return max((l for l in L if l['primitives'] <= count), key=lambda l: l['iou'])
def first(share): return next(l for l in L if l['primitives'] <= share * n0)
print(bool(eval(sys.argv[2])))" "$1" "$2")
  if [ "$ok" = "True" ]; then pass; else fail "$3 ($(python3 -c "
import json, sys; r = json.load(open(sys.argv[1]))
print([(l['primitives'], round(l['iou'], 4), round(l['hausdorff_rel'], 4)) for l in r['levels']])" "$1"))"; fi
}

"$BIN/k10-preprocess" build "$DATA/meshes/mushroom.off" --resolution 105 -o "$WORK/m.k10" \
  --report "$WORK/m.json" --quiet || fail "mushroom build"
check "$WORK/m.json" "first(0.19)['iou'] >= 0.97" "mushroom: level at <= 19 % has IoU >= 0.97"
check "$WORK/m.json" "all(l['b0'] == 1 and l['b1'] == 0 for l in L)" "mushroom: topology kept"

"$BIN/k10-preprocess" build "$DATA/meshes/bunny00.off" --resolution 256 -o "$WORK/b.k10" \
  --report "$WORK/b.json" --quiet || fail "bunny build"
check "$WORK/b.json" "best(3000)['iou'] >= 0.975 and best(3000)['hausdorff_rel'] <= 0.01" \
  "bunny: best level <= 3000 primitives"
check "$WORK/b.json" "best(1000)['iou'] >= 0.95" "bunny: best level <= 1000 primitives"
check "$WORK/b.json" "all(l['b0'] == 1 and l['b1'] == 0 for l in L)" "bunny: topology kept"
finish
