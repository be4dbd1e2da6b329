#include "k10/preprocess/skeleton/skeleton.hpp"

#include <cmath>
#include <spdlog/spdlog.h>

#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "k10/preprocess/skeleton/medial_axis.hpp"
#include "k10/preprocess/skeleton/minimal_ball_cover.hpp"
#include "k10/preprocess/support/progress.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/timer.hpp"

namespace k10 {

SkeletonResult computeSkeleton(const BinaryVolume& object, bool showProgress) {
    SkeletonResult r;
    const GridGeometry& g = object.grid;
    Progress progress("skeleton", 4, showProgress);
    Timer t;
    std::vector<float> dt = squaredDistanceTransform(object);
    r.edtMs = t.elapsedMs();
    for (float d : dt)
        r.dtVoxels += d > 0;
    progress.advance();

    t.reset();
    MedialBalls medial = reducedMedialAxis(g, dt);
    dt.clear();
    dt.shrink_to_fit();
    r.cmb = medial.centre.size();
    r.skeletonMs = t.elapsedMs();
    progress.advance();

    t.reset();
    const std::vector<uint32_t> kept = minimalBallCover(object, medial);
    r.minimal = kept.size();
    r.minimalityMs = t.elapsedMs();
    progress.advance();

    r.balls.reserve(kept.size());
    const uint64_t nx = uint64_t(g.dims[0]), ny = uint64_t(g.dims[1]);
    for (uint32_t b : kept) {
        const uint64_t c = medial.centre[b];
        const Vec3 p =
            g.voxelCentre(int64_t(c % nx), int64_t((c / nx) % ny), int64_t(c / (nx * ny)));
        r.balls.push(float(p.x), float(p.y), float(p.z),
                     storedRadius(double(medial.squaredRadius[b])));
    }

    t.reset();
    const BinaryVolume rebuilt = rasterizeBallUnion(g, r.balls);
    r.reconstructionMismatchVoxels = countMismatches(rebuilt, object);
    r.checkMs = t.elapsedMs();
    progress.advance();
    progress.finish();
    spdlog::info("skeleton: {} object voxels, {} maximal balls, {} minimal, {} mismatching voxels",
                 r.dtVoxels, r.cmb, r.minimal, r.reconstructionMismatchVoxels);
    return r;
}

} // namespace k10
