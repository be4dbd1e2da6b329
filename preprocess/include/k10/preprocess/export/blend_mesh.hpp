#pragma once
// The blend surface f = eps of one level as a closed triangle mesh (DESIGN.md export
// obj|stl|ply-mesh): the exact field sampled on a lattice aligned with the model's voxel centres,
// marching tetrahedra, each vertex moved onto f = eps by root finding along its edge on the exact
// field, outward unit normals from the analytic gradient.
#include <cstddef>
#include <string>

#include "k10/model/model.hpp"
#include "k10/preprocess/export/blend_field.hpp"
#include "k10/preprocess/export/iso_surface.hpp"

namespace k10 {

struct BlendMeshOptions {
    double step = 0;     // lattice step (physical units); 0 = the model's voxel spacing
    size_t maxBytes = 0; // memory the mesh may take; 0 = half of the available memory
};

// Throws InputError (naming `what`) when the step is not positive or the mesh would not fit.
SurfaceMesh meshBlendSurface(const BlendField& field, const GridGeometry& grid,
                             const BlendMeshOptions& options, const std::string& what);
SurfaceMesh meshBlendLevel(const Model& model, int level, const BlendMeshOptions& options);

// Half of MemAvailable (or of physical memory when /proc/meminfo cannot be read).
size_t defaultMeshMemory();

} // namespace k10
