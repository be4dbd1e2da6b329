#!/usr/bin/env bash
# Issue 15 item 7: the default camera frames the object. The femur (a long mesh) rendered with
# the default view touches no border of the picture, where the old default 30,20,3 cropped it;
# meshes record y as their up axis (info), synth shapes z; --up and a roll change the picture;
# the POV-Ray export takes the same camera; bad --up / --view are one line, exit 2.
source "$(dirname "$0")/lib.bash"
DATA="${K10_DATA:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/data}"
if [ ! -f "$DATA/meshes/femur.off" ]; then
  echo "real meshes not found under $DATA; skipped"
  exit 77
fi
"$BIN/k10-preprocess" build "$DATA/meshes/femur.off" --resolution 40 -o "$WORK/femur.k10" --quiet \
  || { echo "FAIL: femur build"; exit 1; }
"$BIN/k10-preprocess" build synth:torus --resolution 24 -o "$WORK/torus.k10" --quiet \
  || { echo "FAIL: torus build"; exit 1; }
expect_eq "$("$BIN/k10-preprocess" info "$WORK/femur.k10" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["up"])')" y "a mesh's up axis"
expect_eq "$("$BIN/k10-preprocess" info "$WORK/torus.k10" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["up"])')" z "a synth shape's up axis"

# border_pixels MASK.pgm: object pixels on the picture's outer rows and columns.
border_pixels() {
  python3 - "$1" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
parts = data.split(maxsplit=4)
w, h = int(parts[1]), int(parts[2])
px = data[len(data) - w * h:]
edge = sum(1 for x in range(w) for y in (0, h - 1) if px[y * w + x]) + \
       sum(1 for y in range(h) for x in (0, w - 1) if px[y * w + x])
print(edge)
PY
}
"$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --mask "$WORK/fit.pgm" --quiet
"$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --view 30,20,3 --up z --mask "$WORK/old.pgm" --quiet
fit=$(border_pixels "$WORK/fit.pgm")
old=$(border_pixels "$WORK/old.pgm")
echo "femur: object pixels on the border: default view $fit, old 30,20,3 z-up $old"
expect_eq "$fit" 0 "the default view crops the femur"
[ "$old" -gt 0 ] && pass || fail "the old default should have cropped the femur (test no longer discriminates)"

# The default is the model's convention: --up y on the femur is the same picture, --up z not.
"$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --up y --mask "$WORK/y.pgm" --quiet
"$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --up z --mask "$WORK/z.pgm" --quiet
"$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --view 30,20,fit,0,0,90 --mask "$WORK/roll.pgm" --quiet
cmp -s "$WORK/fit.pgm" "$WORK/y.pgm" && pass || fail "--up y differs from the femur's default"
cmp -s "$WORK/fit.pgm" "$WORK/z.pgm" && fail "--up z should turn the femur" || pass
cmp -s "$WORK/fit.pgm" "$WORK/roll.pgm" && fail "a roll of 90 should turn the picture" || pass
# --json reports the resolved camera.
view=$("$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --json | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["up"], len(j["view"]), j["view"][2] > 3)')
expect_eq "$view" "y 6 True" "k10-render --json view"
# The POV-Ray export writes the same framed camera (same location vector as k10-render uses).
"$BIN/k10-preprocess" export "$WORK/femur.k10" --level 0 --format pov-mask --size 200x200 -o "$WORK/a.pov"
"$BIN/k10-preprocess" export "$WORK/femur.k10" --level 0 --format pov-mask --size 200x200 --up y \
  --view "$(python3 -c 'import json,sys; print(",".join(map(repr,json.load(open(sys.argv[1]))["view"])))' <("$BIN/k10-render" "$WORK/femur.k10" --size 200x200 --json))" -o "$WORK/b.pov"
cmp -s "$WORK/a.pov" "$WORK/b.pov" && pass || fail "the export's default camera differs from k10-render's"

expect_error 2 "--up w" "$BIN/k10-render" "$WORK/femur.k10" --up w --out "$WORK/out.png"
expect_error 2 "--view 1,2,fit,3" "$BIN/k10-render" "$WORK/femur.k10" --view 1,2,fit,3 --out "$WORK/out.png"
expect_error 2 "--view" "$BIN/k10-render" "$WORK/femur.k10" --view 1,2,3,0,0,nan --out "$WORK/out.png"
finish
