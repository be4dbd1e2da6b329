#!/usr/bin/env bash
# Crafted inputs that crashed or ran away (issue 13): each must now end at once with exit 2 and
# one line naming the input, leaving no output behind, within bounded time and memory.
source "$(dirname "$0")/lib.bash"
P="$BIN/k10-preprocess"
OUT="$WORK/out.k10"
# bounded SECONDS MB CMD...: runs CMD under a time and an address-space bound.
bounded() {
  local s=$1 mb=$2
  shift 2
  ( ulimit -v $((mb * 1024)); exec timeout "$s" "$@" )
}
nrrd() { # nrrd FILE SIZES SPACINGS DATA-BYTES: uint8 raw NRRD, voxels of value 1 then 0.
  printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: %s\nspacings: %s\nencoding: raw\n\n' "$2" "$3" > "$1"
  python3 -c "import sys; n=int(sys.argv[1]); sys.stdout.buffer.write(bytes((i * 7919) % 3 == 0 for i in range(n)))" "$4" >> "$1"
}

# 32765x2x2 with huge spacings: overflowed the overlap graph's cell count, then wrote past a
# heap buffer (SIGSEGV).
nrrd "$WORK/long.nrrd" "32765 2 2" "1 1e30 1e30" 131060
expect_error 2 "long.nrrd" bounded 60 4000 "$P" build "$WORK/long.nrrd" -o "$OUT" --quiet
# Spacing 1e308: overflowed the ball rasterizer, exited 1 and left the model behind.
nrrd "$WORK/huge.nrrd" "8 8 8" "1e308 1 1" 512
expect_error 2 "huge.nrrd" bounded 60 4000 "$P" build "$WORK/huge.nrrd" -o "$OUT" --quiet
# `spacings: 1 1 1e7`: finite but absurd anisotropy took 1.1 GB (the overlap graph's cells);
# it is a valid volume, so it must build, in bounded time and memory.
nrrd "$WORK/aniso.nrrd" "16 16 16" "1 1 1e7" 4096
bounded 30 1500 "$P" build "$WORK/aniso.nrrd" -o "$WORK/aniso.k10" --quiet > "$WORK/aniso.log" 2>&1
expect_eq "$?" 0 "spacings 1 1 1e7 build ($(tail -n 1 "$WORK/aniso.log"))"
# One STL vertex at z = 4.1e27: a 32-voxel build took 21 s and 2.7 GB.
python3 - "$WORK/far.stl" <<'PY'
import struct, sys
tris = [((0,0,0),(1,0,0),(0,1,0)), ((0,0,0),(0,1,0),(0,0,1)), ((0,0,0),(0,0,1),(1,0,0)),
        ((1,0,0),(0,0,1),(0,1,4.1e27))]
with open(sys.argv[1], "wb") as f:
    f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
    for t in tris:
        f.write(struct.pack("<3f", 0, 0, 0))
        for v in t:
            f.write(struct.pack("<3f", *v))
        f.write(b"\0\0")
PY
expect_error 2 "far.stl" bounded 60 4000 "$P" build "$WORK/far.stl" --resolution 32 -o "$OUT" --quiet
# Headers a machine cannot hold (2^33 voxels, gzip so no size check can refuse them early) used
# to end in "internal error: std::bad_alloc" (exit 1).
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2048 2048 2048\nencoding: gzip\n\n' > "$WORK/big.nrrd"
head -c 4096 /dev/zero | gzip -c >> "$WORK/big.nrrd"
expect_error 2 "big.nrrd" bounded 60 4000 "$P" build "$WORK/big.nrrd" -o "$OUT" --quiet
# --max-memory: a build whose estimate exceeds it ends at once, with the estimate.
expect_error 2 "needs about .* MiB to build, more than the 16 MiB allowed" \
  "$P" build synth:sphere --resolution 64 --max-memory 16M -o "$OUT"
expect_error 2 "max-memory" "$P" build synth:sphere --max-memory lots -o "$OUT"
finish
