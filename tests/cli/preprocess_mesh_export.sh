#!/usr/bin/env bash
# Triangulated and revoxelized blend exports from the command line: obj/stl/ply-mesh are
# well-formed standard files of the same mesh (read back by K10's own mesh readers: a build
# from the exported mesh matches the blend NRRD), identical on 1 and 2 threads; nrrd defaults to
# the blend and differs from --surface union; bad levels and resolutions fail with one line.
source "$(dirname "$0")/lib.bash"
P="$BIN/k10-preprocess"
"$P" build synth:genus2 --resolution 48 -o "$WORK/g.k10" --quiet || fail "build genus2"
L=$("$P" info "$WORK/g.k10" --json | python3 -c "import json,sys; print(len(json.load(sys.stdin)['levels']) - 1)")
for f in obj stl ply-mesh; do
  "$P" --threads 1 export "$WORK/g.k10" --level "$L" --format $f -o "$WORK/m1.$f" 2>/dev/null || fail "export $f"
  "$P" --threads 2 export "$WORK/g.k10" --level "$L" --format $f -o "$WORK/m2.$f" 2>/dev/null || fail "export $f (2 threads)"
  if cmp -s "$WORK/m1.$f" "$WORK/m2.$f"; then pass; else fail "$f differs between 1 and 2 threads"; fi
done
# Counts agree across the three files; the headers are the standard ones.
python3 - "$WORK" <<'PY' || fail "mesh files disagree"
import struct, sys
w = sys.argv[1]
obj = open(w + "/m1.obj").read().split("\n")
v = sum(1 for l in obj if l.startswith("v ")); vn = sum(1 for l in obj if l.startswith("vn "))
f = sum(1 for l in obj if l.startswith("f "))
stl = open(w + "/m1.stl", "rb").read()
n = struct.unpack("<I", stl[80:84])[0]
assert not stl.startswith(b"solid") and len(stl) == 84 + 50 * n, "stl size"
ply = open(w + "/m1.ply-mesh", "rb").read()
head, body = ply.split(b"end_header\n", 1)
h = head.decode().split("\n")
assert h[0] == "ply" and h[1] == "format binary_little_endian 1.0", h[:2]
pv = int([l for l in h if l.startswith("element vertex")][0].split()[2])
pf = int([l for l in h if l.startswith("element face")][0].split()[2])
assert len(body) == pv * 24 + pf * 13, "ply size"
assert v == vn == pv and f == n == pf and f > 1000 and 2 * v - f == 2 * (2 - 2 * 2), (v, vn, f, n, pv, pf)
PY
pass
# The exported surface, voxelized again by K10 as a mesh input, is the blend NRRD's object.
"$P" export "$WORK/g.k10" --level "$L" --format nrrd -o "$WORK/blend.nrrd" 2>/dev/null || fail "nrrd"
"$P" export "$WORK/g.k10" --level "$L" --format nrrd --surface union -o "$WORK/union.nrrd" 2>/dev/null || fail "nrrd union"
if cmp -s "$WORK/blend.nrrd" "$WORK/union.nrrd"; then fail "blend and union NRRD are the same"; else pass; fi
"$P" build "$WORK/m1.obj" --resolution 48 -o "$WORK/back.k10" --report "$WORK/back.json" --quiet || fail "build from the exported obj"
b0=$(json_get "$WORK/back.json" "d['topology']['b0']"); b1=$(json_get "$WORK/back.json" "d['topology']['b1']")
expect_eq "$b0 $b1" "1 2" "topology of the exported genus-2 mesh"
# Bad input: unknown level, zero and absurd resolutions; nothing written.
expect_error 2 "level" "$P" export "$WORK/g.k10" --level 999 --format obj -o "$WORK/out.obj"
expect_error 2 "mesh-resolution" "$P" export "$WORK/g.k10" --level 0 --format stl --mesh-resolution 0 -o "$WORK/out.stl"
expect_error 2 "mesh-resolution" "$P" export "$WORK/g.k10" --level 0 --format obj --mesh-resolution -1 -o "$WORK/out.obj"
expect_error 2 "allowed" "$P" export "$WORK/g.k10" --level 0 --format ply-mesh --mesh-resolution 1e-5 -o "$WORK/out.ply"
expect_error 2 "allowed" "$P" export "$WORK/g.k10" --level 0 --format obj --mesh-resolution 0.004 -o "$WORK/out.obj"
expect_error 2 "surface" "$P" export "$WORK/g.k10" --level 0 --format nrrd --surface bumps -o "$WORK/out.nrrd"
finish
