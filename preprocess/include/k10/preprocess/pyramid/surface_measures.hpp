#pragma once
// Surface figures of a level (DESIGN.md ndev_mean, ndev_p95, area_ratio): the blend surface is
// meshed at kSurfaceStepFactor voxels (blend_mesh.hpp), `samples` points are drawn area-uniformly
// from it by stratified sampling of its cumulative area (deterministic: the centroid of the
// triangle each stratum's midpoint falls in), and at each the angle between the blend's normal
// (its analytic gradient) and the normal of the nearest point of the reference is taken, as the
// angle between lines (0..90 degrees, so an input mesh's orientation does not matter).
// area_ratio = area of the blend mesh / area of the reference.
#include <functional>

#include "k10/model/grid_geometry.hpp"
#include "k10/model/model.hpp"
#include "k10/preprocess/export/blend_field.hpp"
#include "k10/preprocess/export/iso_surface.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"

namespace k10 {

struct SurfaceFigures {
    double ndevMean = 0, ndevP95 = 0, areaRatio = 0;
    size_t samples = 0;
};

SurfaceFigures measureSurface(const SurfaceMesh& blendMesh, const BlendField& field,
                              const ReferenceSurface& reference, size_t samples = 30000);
// The same for any closed mesh, with its facet normals (the voxel baseline of the benchmark).
SurfaceFigures measureMesh(const SurfaceMesh& mesh, const ReferenceSurface& reference,
                           size_t samples = 30000);
// Twice the voxel size: on the bunny the figures move by under 0.1 degree and 0.2 % of area
// from those at one voxel (k10-bench-surface), for a third of the time.
constexpr double kSurfaceStepFactor = 2.0;

// The blend meshed at `stepFactor` voxels.
SurfaceFigures measureSurface(const BlendField& field, const GridGeometry& grid,
                              const ReferenceSurface& reference, size_t samples = 30000,
                              double stepFactor = 1.0);

// The figures from the crossings of isotropic probe lines with the blend (surface_probes.hpp),
// spaced for about `samples` crossings on a surface of the reference's area: the crossings are
// exact points of f = eps, area-uniform, and the blend's area is estimated from their count.
// `seed` picks another set of line offsets (for the figures' sampling spread).
constexpr size_t kProbeFamilies = 128;
SurfaceFigures measureSurfaceByProbes(const BlendField& field, const ReferenceSurface& reference,
                                      size_t samples = 30000, unsigned seed = 0);

// Fills the surface figures of every level of the model by probe lines (stats only: the content
// hash and the geometry do not change).
void measureLevelSurfaces(Model& model, const ReferenceSurface& reference);

} // namespace k10
