#!/usr/bin/env bash
# Geomorph continuity on real objects, the bunny and the mushroom (data-gated: exit 77, a real
# skip, when /work/shared/data is absent), in blend and union mode (geomorph_masks.py).
source "$(dirname "$0")/lib.bash"
HERE="$(dirname "$0")"
DATA="${K10_DATA:-$(cd "$HERE/../../.." && pwd)/shared/data}"
if [ ! -f "$DATA/meshes/bunny00.off" ] || [ ! -f "$DATA/meshes/mushroom.off" ]; then
  echo "SKIP: $DATA/meshes/bunny00.off or mushroom.off absent"; exit 77
fi
for obj in bunny00:96 mushroom:80; do
  name=${obj%%:*} res=${obj##*:}
  "$BIN/k10-preprocess" build "$DATA/meshes/$name.off" --resolution "$res" -o "$WORK/$name.k10" \
    --report "$WORK/$name.json" --quiet || { fail "build $name"; continue; }
  LEVELS=$(json_get "$WORK/$name.json" "len(d['levels'])")
  for mode in blend union; do
    python3 "$HERE/geomorph_masks.py" "$BIN/k10-render" "$WORK/$name.k10" "$LEVELS" $mode 30,20,3 "$WORK" 0.5 \
      && pass || fail "$name $mode geomorph continuity"
  done
done
finish
