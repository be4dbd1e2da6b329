#pragma once
// Exact first intersection of a ray with a level's surface (paper §5).
//  - blend: the supports' entry/exit points split the ray into spans where the set of active
//    kernels is constant; on each span f(t) - eps is a quartic whose coefficients are summed over
//    the active kernels, and its first root is isolated exactly (quartic_root.hpp) once a running
//    Bernstein bound says the span may reach eps. The sweep is fed supports in the order of a
//    lower bound of their entry and solves a span only once every support that can start in it
//    is known, so it stops soon after the hit; entering the core of one ball (where that kernel
//    alone reaches eps) bounds the hit from above.
//    traceRay gathers the supports with an ordered BVH walk pruned by that core bound;
//    traceBeamRay (primary rays) scans a candidate list gathered once per block of pixels
//    (ray_beam.hpp), and skips ahead to just before a predicted depth when a bound shows no
//    root lies before it. All give bit-identical hits: ties in the sweep go to the lower ball
//    slot and sums over the active kernels are order-independent (fixed point), so the result
//    depends only on the set of supports, not on the order they were met in.
//  - union: closest hit among the balls of radius r_i (ordered stack walk, or the beam's list
//    scanned until its entry bound passes the best hit).
// Normals come from the analytic gradient.
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "k10/model/grid_geometry.hpp"
#include "k10/model/model.hpp"
#include "k10/render/ball_bvh.hpp"
#include "k10/util/vec3.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

// One level ready for tracing: balls in BVH leaf order (SoA), kernel and hierarchy.
class PreparedLevel {
  public:
    int level = 0;
    GridGeometry grid;
    BlendKernel kernel;
    std::vector<float> cx, cy, cz;
    std::vector<double> support2;    // R_i^2 = (k r_i)^2, blend support (double: exact depths)
    std::vector<double> radius2;     // r_i^2, union ball
    std::vector<float> strength;     // s_i
    std::vector<double> invSupport2; // 1 / R_i^2
    std::vector<double> core2;       // squared radius where kernel i alone reaches eps (0: never)
    std::vector<double> supportRadius, ballRadius; // R_i and r_i (beam culling)
    BallBvh bvh;                                   // over spheres of radius max(R_i, r_i)
    double sceneRadius = 1;                        // root-finding tolerances scale with it
    // Fixed-point exponents of the order-independent sums over active kernels (fixed_sum.hpp),
    // from bounds of one kernel's terms: the quartic's coefficients in powers of t, and the
    // gradient's components.
    int coefficientExponent[5] = {0, 0, 0, 0, 0};
    int gradientExponent = 0;
    size_t size() const { return cx.size(); }
};

// Builds a level from explicit balls (the model path goes through prepareLevel).
std::shared_ptr<const PreparedLevel> prepareBalls(const BallSet& balls, const BlendKernel& kernel,
                                                  const GridGeometry& grid, int level = 0);

struct RayHit {
    bool hit = false;
    double t = 0; // distance along the unit direction
    Vec3 normal;  // unit outward normal
};

// `dir` must be unit length.
RayHit traceRay(const PreparedLevel& level, RenderMode mode, const Vec3& origin, const Vec3& dir);

// The same answer as traceRay from beam.eye, for a unit `dir` inside the cone the beam was
// gathered for (ray_beam.hpp), scanning only the beam's candidates. `depthHint` (the pixel's
// depth predicted from its neighbours' hits) only steers the work: the sweep tries to start just
// before it, and supports that surely start beyond it are set aside until the sweep gets there.
// Any hint gives the same answer.
struct BeamCandidates;
RayHit traceBeamRay(const PreparedLevel& level, RenderMode mode, const BeamCandidates& beam,
                    const Vec3& dir, double depthHint = std::numeric_limits<double>::infinity());

// How often this thread's blend beam rays tried to skip ahead to their depth hint, and how often
// the bound allowed it (for benchmarks and tests).
struct SkipAheadStats {
    uint64_t tried = 0, shown = 0;
};
SkipAheadStats skipAheadStats();

// The work of this thread's blend beam rays, summed (for benchmarks: how it grows with the
// level): candidates read from the beam's list, supports among them the ray crosses, and the
// kernels active at the hit point (every one enters the exact sum and the normal).
struct BeamRayStats {
    uint64_t rays = 0, hits = 0, scanned = 0, crossed = 0, activeAtHits = 0;
};
BeamRayStats beamRayStats();

} // namespace k10
