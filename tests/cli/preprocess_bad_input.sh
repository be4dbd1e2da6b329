#!/usr/bin/env bash
# Bad input: one clear line naming the input, exit code 2, no output file left behind.
source "$(dirname "$0")/lib.bash"
P="$BIN/k10-preprocess"
OUT="$WORK/out.k10"
printf 'hello' > "$WORK/file.xyz"
expect_error 2 "file.xyz" "$P" build "$WORK/file.xyz" -o "$OUT"
expect_error 2 "missing.nrrd" "$P" build "$WORK/missing.nrrd" -o "$OUT"
# Truncated NRRD: the header promises 1000 bytes, 10 are there.
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n\n0123456789' > "$WORK/trunc.nrrd"
expect_error 2 "trunc.nrrd" "$P" build "$WORK/trunc.nrrd" -o "$OUT"
# Unsupported type.
printf 'NRRD0004\ntype: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n00000000' > "$WORK/type.nrrd"
expect_error 2 "type.nrrd" "$P" build "$WORK/type.nrrd" -o "$OUT"
# Empty object and an object that fills the grid.
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n' > "$WORK/empty.nrrd"
head -c 8 /dev/zero >> "$WORK/empty.nrrd"
expect_error 2 "empty" "$P" build "$WORK/empty.nrrd" -o "$OUT"
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n\001\001\001\001\001\001\001\001' > "$WORK/full.nrrd"
expect_error 2 "fills every voxel" "$P" build "$WORK/full.nrrd" -o "$OUT"
# Raw without dims, raw of the wrong size.
head -c 64 /dev/zero > "$WORK/v.raw"
expect_error 2 "v.raw" "$P" build "$WORK/v.raw" -o "$OUT"
expect_error 2 "v.raw" "$P" build "$WORK/v.raw" --dims 8,8,8 --type uint8 -o "$OUT"
# Meshes: no faces, NaN coordinates, truncated.
printf 'OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n' > "$WORK/nofaces.off"
expect_error 2 "nofaces.off" "$P" build "$WORK/nofaces.off" -o "$OUT"
printf 'OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n' > "$WORK/nan.off"
expect_error 2 "nan.off" "$P" build "$WORK/nan.off" -o "$OUT"
printf 'OFF\n4 4 0\n0 0 0\n1 0 0\n' > "$WORK/short.off"
expect_error 2 "short.off" "$P" build "$WORK/short.off" -o "$OUT"
# Resolution 0 and absurd, unknown synth shape.
expect_error 2 "resolution" "$P" build synth:sphere --resolution 0 -o "$OUT"
expect_error 2 "resolution" "$P" build synth:sphere --resolution 100000 -o "$OUT"
expect_error 2 "synth:cube" "$P" build synth:cube -o "$OUT"
# Bad model files for info/export.
printf 'not a model at all' > "$WORK/bad.k10"
expect_error 2 "bad.k10" "$P" info "$WORK/bad.k10"
"$P" build synth:sphere --resolution 24 -o "$WORK/good.k10" --quiet || fail "build sphere"
head -c 200 "$WORK/good.k10" > "$WORK/cut.k10"
expect_error 2 "cut.k10" "$P" info "$WORK/cut.k10"
expect_error 2 "level" "$P" export "$WORK/good.k10" --level 7 --format nrrd -o "$WORK/out.nrrd"
expect_error 2 "format" "$P" export "$WORK/good.k10" --level 0 --format xyz -o "$WORK/out.nrrd"
finish
