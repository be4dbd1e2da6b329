#pragma once
// Mesh files: OFF (and its C/N/ST variants), PLY (ascii, binary little/big endian), OBJ, STL
// (ascii and binary). Bad files raise InputError "<path>: <problem>".
#include <string>

#include "k10/preprocess/io/triangle_mesh.hpp"

namespace k10 {

// True when the extension is .off, .ply, .obj or .stl (any case).
bool isMeshPath(const std::string& path);

// Reads the mesh; vertices must be finite, indices in range, at least one face.
TriangleMesh readMesh(const std::string& path);

} // namespace k10
