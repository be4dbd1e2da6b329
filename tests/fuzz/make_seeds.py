#!/usr/bin/env python3
"""Writes the committed seed corpus of the volume and mesh readers (tests/fuzz/corpus/NAME/):
one or two small valid files per format, so the fuzzer starts from inputs that pass the header
checks. Run from tests/fuzz/; the message and model seeds come from make_seeds.cpp and
k10-preprocess."""
import gzip, os, struct

def put(target, name, data):
    os.makedirs(f"corpus/{target}", exist_ok=True)
    with open(f"corpus/{target}/{name}", "wb") as f:
        f.write(data)

vox = bytes((i * 7) % 5 == 0 for i in range(4 * 4 * 4))
hdr = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nspacings: 1 1 2\nencoding: %s\n\n"
put("volume_nrrd", "raw.nrrd", (hdr % "raw").encode() + vox)
put("volume_nrrd", "gzip.nrrd", (hdr % "gzip").encode() + gzip.compress(vox))
put("volume_nrrd", "dirs.nrrd", b"NRRD0005\ntype: short\ndimension: 3\nsizes: 4 4 4\n"
    b"space directions: (1,0,0) (0,1,0) (0,0,1.5)\nspace origin: (1,2,3)\nendian: big\n"
    b"encoding: raw\n\n" + bytes(2 * 64))

def nifti(dtype, bitpix, data, slope=0.0):
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, 4, 4, 4, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, dtype, bitpix)
    struct.pack_into("<8f", h, 76, 1, 1, 1, 2, 1, 1, 1, 1)
    struct.pack_into("<fff", h, 108, 352, slope, 0)
    h[344:348] = b"n+1\0"
    return bytes(h) + data
put("volume_nii", "u8.nii", nifti(2, 8, vox))
put("volume_nii", "i16.nii", nifti(4, 16, bytes(128), slope=2.0))

def inr(fields, data):
    text = "#INRIMAGE-4#{\n" + fields
    text += "\n" * (252 - len(text)) + "##}\n"
    return text.encode() + data
put("volume_inr", "u8.inr", inr("XDIM=4\nYDIM=4\nZDIM=4\nVDIM=1\nTYPE=unsigned fixed\n"
                               "PIXSIZE=8 bits\nCPU=decm\nVX=1\nVY=1\nVZ=2\n", vox))
put("volume_inr", "i16.inr", inr("XDIM=4\nYDIM=4\nZDIM=4\nVDIM=1\nTYPE=signed fixed\n"
                                "PIXSIZE=16 bits\nCPU=sun\n", bytes(128)))

mha = ("ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = %s\n"
       "ElementSpacing = 1 1 2\n%sElementDataFile = LOCAL\n")
put("volume_mha", "u8.mha", (mha % ("MET_UCHAR", "")).encode() + vox)
import zlib
put("volume_mha", "zlib.mha", (mha % ("MET_UCHAR", "CompressedData = True\n")).encode()
    + zlib.compress(vox))

# Raw: 4 bytes of layout (dims 4 4 4, uint8) then the samples.
put("volume_raw", "u8.raw", bytes([3, 3, 3, 0]) + vox)

tet_v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
tet_f = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
off = "OFF\n4 4 6\n" + "".join("%g %g %g\n" % v for v in tet_v) + \
      "".join("3 %d %d %d\n" % f for f in tet_f)
put("mesh_off", "tet.off", off.encode())
ply = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
       "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n")
ply += "".join("%g %g %g\n" % v for v in tet_v) + "".join("3 %d %d %d\n" % f for f in tet_f)
put("mesh_ply", "tet_ascii.ply", ply.encode())
bply = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
        "property float y\nproperty float z\nelement face 4\n"
        "property list uchar int vertex_indices\nend_header\n").encode()
bply += b"".join(struct.pack("<3f", *v) for v in tet_v)
bply += b"".join(struct.pack("<B3i", 3, *f) for f in tet_f)
put("mesh_ply", "tet_binary.ply", bply)
obj = "".join("v %g %g %g\n" % v for v in tet_v) + \
      "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in tet_f)
put("mesh_obj", "tet.obj", obj.encode())
stl = "solid t\n"
for f in tet_f:
    stl += " facet normal 0 0 0\n  outer loop\n"
    stl += "".join("   vertex %g %g %g\n" % tet_v[i] for i in f)
    stl += "  endloop\n endfacet\n"
put("mesh_stl", "tet_ascii.stl", (stl + "endsolid t\n").encode())
bstl = b"\0" * 80 + struct.pack("<I", 4)
for f in tet_f:
    bstl += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *tet_v[i]) for i in f)
    bstl += b"\0\0"
put("mesh_stl", "tet_binary.stl", bstl)
