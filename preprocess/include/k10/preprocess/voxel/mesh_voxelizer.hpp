#pragma once
// Mesh to binary volume with generalized winding numbers (Jacobson et al. 2013): a voxel is inside
// iff w(centre) >= 1/2, which stays right on open meshes and meshes with small gaps.
#include <string>

#include "k10/preprocess/io/triangle_mesh.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

// `resolution` voxels along the longest side of the mesh's bounding box, plus a margin of
// background voxels; isotropic spacing in mesh units; voxel centres are mesh coordinates.
// InputError (naming nameForErrors) for a resolution outside [1, 2048] or an empty result.
BinaryVolume voxelizeMesh(const TriangleMesh& mesh, int resolution,
                          const std::string& nameForErrors);

// Background voxels left around the object on every side.
constexpr int kVoxelizerMargin = 2;

} // namespace k10
