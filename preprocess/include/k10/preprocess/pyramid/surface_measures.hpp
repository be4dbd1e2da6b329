#pragma once
// Surface figures of a level (DESIGN.md ndev_mean, ndev_p95, area_ratio): at area-uniform points
// of the blend surface, the angle between the blend's normal (its analytic gradient) and the normal
// of the nearest point of the reference, as the angle between lines (0..90 degrees, so an input
// mesh's orientation does not matter); area_ratio = area of the blend / area of the reference.
// The build takes the points where isotropic probe lines cross the blend (measureSurfaceByProbes);
// the meshed variant (the blend meshed as blend_mesh.hpp does, `samples` triangle centroids drawn
// by stratified sampling of its cumulative area) is kept for the benchmarks' comparison.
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
