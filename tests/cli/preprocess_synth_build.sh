#!/usr/bin/env bash
# Every synth: shape builds a model whose balls reconstruct the object exactly, with the right
# topology in the report; info and export read the model back.
source "$(dirname "$0")/lib.bash"
P="$BIN/k10-preprocess"
check_shape() {
  local shape="$1" res="$2" b0="$3" b1="$4" b2="$5"
  if ! "$P" build "synth:$shape" --resolution "$res" -o "$WORK/$shape.k10" --report "$WORK/$shape.json" --quiet; then
    fail "build synth:$shape failed"; return
  fi
  expect_eq "$(json_get "$WORK/$shape.json" "d['skeleton']['reconstruction_mismatch_voxels']")" 0 "$shape mismatch"
  expect_eq "$(json_get "$WORK/$shape.json" "d['topology']['b0'], d['topology']['b1'], d['topology']['b2']")" "($b0, $b1, $b2)" "$shape topology"
  expect_eq "$(json_get "$WORK/$shape.json" "d['skeleton']['minimal'] <= d['skeleton']['cmb'] and d['skeleton']['minimal'] > 0")" True "$shape minimal <= cmb"
  # The spanning graph carries one independent cycle per tunnel; every level keeps b0 and b1.
  expect_eq "$(json_get "$WORK/$shape.json" "d['graph']['cycle_rank']")" "$b1" "$shape graph cycle rank"
  expect_eq "$(json_get "$WORK/$shape.json" "d['graph']['nodes'] == d['skeleton']['minimal']")" True "$shape graph nodes"
  expect_eq "$(json_get "$WORK/$shape.json" "all((l['b0'], l['b1']) == ($b0, $b1) for l in d['levels'])")" True "$shape topology of every level"
  # The NRRD export is the union of balls on the input grid: it must hold exactly voxels_inside ones.
  "$P" export "$WORK/$shape.k10" --level 0 --format nrrd -o "$WORK/$shape.nrrd" || fail "export nrrd $shape"
  local ones
  ones=$(python3 -c "
import sys
data = open(sys.argv[1], 'rb').read()
body = data[data.index(b'\n\n') + 2:]
print(sum(1 for b in body if b))" "$WORK/$shape.nrrd")
  expect_eq "$ones" "$(json_get "$WORK/$shape.json" "d['input']['voxels_inside']")" "$shape nrrd export voxel count"
}
check_shape sphere 40 1 0 0
check_shape torus 48 1 1 0
check_shape genus2 56 1 2 0
check_shape hollow 40 1 0 1
check_shape tube-knot 64 1 1 0
# Reproducible: the same input and flags give the same model file, whatever the thread count
# (the relaxation is bounded by work, not by time).
"$P" build synth:genus2 --resolution 56 --threads 1 -o "$WORK/genus2-t1.k10" --quiet || fail "build --threads 1"
cmp -s "$WORK/genus2.k10" "$WORK/genus2-t1.k10" && pass || fail "genus2 built twice differs"

"$P" info "$WORK/torus.k10" --json > "$WORK/info.json" || fail "info --json"
expect_eq "$(json_get "$WORK/info.json" "d['balls'] == d['levels'][0]['primitives']")" True "info balls"
"$P" export "$WORK/torus.k10" --level 0 --format balls-csv -o "$WORK/torus.csv" || fail "export csv"
expect_eq "$(($(wc -l < "$WORK/torus.csv") - 1))" "$(json_get "$WORK/info.json" "d['balls']")" "csv rows"
"$P" export "$WORK/torus.k10" --level 0 --format ply -o "$WORK/torus.ply" || fail "export ply"
grep -q "element vertex $(json_get "$WORK/info.json" "d['balls']")" "$WORK/torus.ply" && pass || fail "ply header"
# Level selection and the error plot.
lvl=$("$P" select "$WORK/torus.k10" --min-iou 0.5 --json 2>/dev/null |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["level"])')
sel=$("$P" select "$WORK/torus.k10" --min-iou 0.5 2>/dev/null)
[[ "$sel" == "level $lvl of "*"primitives, iou "* ]] || fail "select's text names the level and its figures: $sel"
expect_eq "$(json_get "$WORK/torus.json" "any(l['level'] == int('$lvl') and l['iou'] >= 0.5 for l in d['levels'])")" True "select --min-iou"
expect_eq "$(json_get "$WORK/torus.json" "all(l['iou'] < 0.5 for l in d['levels'] if l['level'] > int('$lvl'))")" True "select picks the coarsest"
"$P" select "$WORK/torus.k10" --min-iou 1.5 >/dev/null 2>&1; expect_eq $? 2 "select out-of-range bound"
"$P" plot "$WORK/torus.k10" -o "$WORK/errors.png" 2>/dev/null && [ -s "$WORK/errors.png" ] && pass || fail "plot errors.png"
finish
