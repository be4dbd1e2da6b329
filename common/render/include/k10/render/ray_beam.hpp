#pragma once
// A beam: the primary rays of a small block of pixels share the eye and span a thin convex cone,
// so the balls they can meet are gathered once per block (a walk of the BVH against the cone's
// four side planes) instead of once per ray. The candidates are sorted by a lower bound of the
// distance at which any ray of the beam can enter them, so each ray scans them front to back and
// stops at its hit bound: a hit ray only touches the few balls in front of its hit.
#include <cstdint>
#include <vector>

#include "k10/util/vec3.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

class PreparedLevel;

inline constexpr size_t kBeamPad = 4;

// Candidate balls of one beam, structure of arrays sorted by (key, slot).
struct BeamCandidates {
    Vec3 eye;
    std::vector<double> ox, oy, oz; // ball centre minus eye, as the per-ray path computes it
    std::vector<double> r2;         // squared radius of the ball in this mode (R_i^2 or r_i^2)
    std::vector<double> key;        // no ray of the beam enters the ball before this distance
    std::vector<uint32_t> slot;     // ball slot in the prepared level
    size_t count = 0;               // candidates; the arrays are padded to a multiple of
                                    // kBeamPad with entries no ray crosses (r2 < 0, key = inf)
    size_t size() const { return count; }
};

// Gathers the balls of `level` that may meet a ray from `eye` whose direction lies in the cone
// spanned by the four corner directions (given in order around the cone, any length). Balls
// are the blend supports (R_i) or, in union mode, the balls themselves (r_i). Conservative: a
// ball left out is met by no ray of the cone.
void gatherBeam(const PreparedLevel& level, RenderMode mode, const Vec3& eye, const Vec3 corners[4],
                BeamCandidates& out);

} // namespace k10
