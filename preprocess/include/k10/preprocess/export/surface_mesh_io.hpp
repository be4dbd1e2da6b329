#pragma once
// Writers of a SurfaceMesh in standard formats that MeshLab and ParaView open as they are: ascii
// OBJ with per-vertex normals, binary STL (facet normals from the geometry, as STL expects),
// binary little-endian PLY with per-vertex normals and a face list. All written atomically.
#include <string>

#include "k10/preprocess/export/iso_surface.hpp"

namespace k10 {

void writeMeshObj(const SurfaceMesh& mesh, const std::string& comment, const std::string& path);
void writeMeshStl(const SurfaceMesh& mesh, const std::string& comment, const std::string& path);
void writeMeshPly(const SurfaceMesh& mesh, const std::string& comment, const std::string& path);

} // namespace k10
