#include "k10/render/ray_beam.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "k10/render/ray_tracer.hpp"
#include "k10/util/check.hpp"

namespace k10 {
namespace {

struct Plane {
    double n[3]; // unit normal through the eye, pointing into the beam
};

// Largest signed distance of a box corner to the plane: below zero, the box is outside.
inline double boxReach(const BvhNode& b, const Vec3& eye, const Plane& p) {
    double s = 0;
    for (int a = 0; a < 3; ++a) {
        const double n = p.n[a];
        s += n * ((n > 0 ? double(b.hi[a]) : double(b.lo[a])) - eye[a]);
    }
    return s;
}

// A lower bound of the distance at which a ray of the cone enters a ball of radius r whose
// centre is at distance dist from the eye and `outside` beyond one of the cone's side planes.
// A ray at angle theta from the centre direction enters at dist cos(theta) - sqrt(r^2 -
// dist^2 sin^2(theta)), which grows with theta when the eye is outside the ball, and every ray
// of the cone is at least asin(outside / dist) away from the centre direction. Both the angle
// and the distance are taken with margins far above rounding, so the bound stays conservative.
inline double entryLowerBound(double dist, double r, double outside, double pad) {
    const double margin = 1e-9 * (dist + r) + pad;
    const double reach = outside - pad;
    if (!(dist > r) || !(reach > 0))
        return dist - r - margin; // the ball may hold the eye or lie across the cone
    const double sinT = std::min(reach / dist, 1.0);
    const double cosT = std::sqrt(1.0 - sinT * sinT);
    const double h2 = dist * dist * sinT * sinT;
    const double half = h2 < r * r ? std::sqrt(r * r - h2) : 0.0;
    return dist * cosT - half - margin;
}

struct Keyed {
    double key;
    uint32_t slot;
};

} // namespace

void gatherBeam(const PreparedLevel& L, RenderMode mode, const Vec3& eye, const Vec3 corners[4],
                BeamCandidates& out) {
    out.eye = eye;
    out.count = 0;
    out.ox.clear();
    out.oy.clear();
    out.oz.clear();
    out.r2.clear();
    out.key.clear();
    out.slot.clear();
    if (L.bvh.nodes.empty())
        return;
    const Vec3 centre = corners[0] + corners[1] + corners[2] + corners[3];
    Plane planes[4];
    for (int k = 0; k < 4; ++k) {
        Vec3 n = cross(corners[k], corners[(k + 1) % 4]);
        if (dot(n, centre) < 0)
            n = -n;
        const double len = length(n);
        // A degenerate beam (one pixel wide, or coincident corners): no side plane to cull with.
        n = len > 0 ? n / len : Vec3{0, 0, 0};
        planes[k] = {{n.x, n.y, n.z}};
    }
    const bool blend = mode == RenderMode::Blend;
    // Side tests are padded by a relative margin far above rounding, so culling stays
    // conservative; the extra candidates it admits are rejected by the exact per-ray test.
    const double pad = 1e-7 * (length(L.grid.boundsMax() - eye) + length(L.grid.boundsMin() - eye));
    thread_local std::vector<Keyed> keyed;
    keyed.clear();
    uint32_t stack[kBvhStackSize]; // at most depth + 1 live entries (the build bounds the depth)
    int top = 0;
    stack[top++] = 0;
    const BvhNode* nodes = L.bvh.nodes.data();
    while (top > 0) {
        const BvhNode& n = nodes[stack[--top]];
        bool inside = true;
        for (int k = 0; k < 4 && inside; ++k)
            inside = boxReach(n, eye, planes[k]) >= -pad;
        if (!inside)
            continue;
        if (n.count == 0) {
            K10_DCHECK(top + 2 <= kBvhStackSize, "beam walk stack overflow");
            stack[top++] = n.first + 1;
            stack[top++] = n.first;
            continue;
        }
        for (uint32_t i = n.first; i < n.first + n.count; ++i) {
            const double r = blend ? L.supportRadius[i] : L.ballRadius[i];
            const Vec3 oc{double(L.cx[i]) - eye.x, double(L.cy[i]) - eye.y,
                          double(L.cz[i]) - eye.z};
            // outside: how far the centre lies beyond the farthest side plane it is outside of.
            double outside = 0;
            bool in = true;
            for (int k = 0; k < 4 && in; ++k) {
                const double s =
                    oc.x * planes[k].n[0] + oc.y * planes[k].n[1] + oc.z * planes[k].n[2];
                in = s >= -(r + pad);
                outside = std::max(outside, -s);
            }
            if (!in)
                continue;
            keyed.push_back({entryLowerBound(length(oc), r, outside, pad), i});
        }
    }
    std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
        return a.key < b.key || (a.key == b.key && a.slot < b.slot);
    });
    const size_t m = keyed.size();
    out.count = m;
    const size_t padded = (m + kBeamPad - 1) / kBeamPad * kBeamPad;
    out.ox.assign(padded, 0.0);
    out.oy.assign(padded, 0.0);
    out.oz.assign(padded, 0.0);
    out.r2.assign(padded, -1.0);
    out.key.assign(padded, std::numeric_limits<double>::infinity());
    out.slot.assign(padded, 0);
    for (size_t j = 0; j < m; ++j) {
        const uint32_t i = keyed[j].slot;
        out.ox[j] = double(L.cx[i]) - eye.x;
        out.oy[j] = double(L.cy[i]) - eye.y;
        out.oz[j] = double(L.cz[i]) - eye.z;
        out.r2[j] = blend ? L.support2[i] : L.radius2[i];
        out.key[j] = keyed[j].key;
        out.slot[j] = i;
    }
}

} // namespace k10
