#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "k10/model/blob_kernel.hpp"
#include "k10/model/grid_geometry.hpp"
#include "k10/model/model.hpp"
#include "k10/render/detail/beam_scan.hpp"
#include "k10/render/ray_beam.hpp"
#include "k10/render/ray_tracer.hpp"

using namespace k10;

namespace {

bool sameBits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool sameLate(const LateSupport& a, const LateSupport& b) {
    return a.slot == b.slot && sameBits(a.tc, b.tc) && sameBits(a.h2, b.h2) &&
           sameBits(a.half, b.half);
}

} // namespace

TEST_CASE("beam scan: both builds split the crossed supports exactly as the scalar tests do") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(-1.0, 1.0), rad(0.05, 0.3), unit(0.0, 1.0);
    BallSet b;
    for (int i = 0; i < 400; ++i)
        b.push(float(pos(rng)), float(pos(rng)), float(pos(rng)), float(rad(rng)));
    GridGeometry g;
    g.dims = {64, 64, 64};
    g.origin = {-2.0, -2.0, -2.0};
    g.spacing = {4.0 / 64, 4.0 / 64, 4.0 / 64};
    BlendKernel kernel;
    kernel.radiusFactor = 1.3;
    kernel.threshold = 0.5;
    const auto L = prepareBalls(b, kernel, g);
    BeamCandidates beam;
    size_t early = 0, late = 0, far = 0, compared = 0;
    bool quadsRan = false;
    for (int trial = 0; trial < 200; ++trial) {
        // Eyes outside and inside the cloud, a beam of a few degrees around a random direction.
        const Vec3 eye{3.0 * pos(rng), 3.0 * pos(rng), 3.0 * pos(rng)};
        const Vec3 axis = normalize(Vec3{pos(rng), pos(rng), pos(rng)} * 0.3 - eye);
        const Vec3 u = normalize(cross(axis, Vec3{0.3, 1, 0.1})), v = cross(axis, u);
        const double w = 0.1;
        const Vec3 corners[4] = {axis + (u + v) * w, axis + (u - v) * w, axis - (u + v) * w,
                                 axis + (v - u) * w};
        gatherBeam(*L, RenderMode::Blend, eye, corners, beam);
        const Vec3 d =
            normalize(axis + u * (w * (2 * unit(rng) - 1)) + v * (w * (2 * unit(rng) - 1)));
        const double dir[3] = {d.x, d.y, d.z};
        const double ts = length(eye) * (0.5 + unit(rng));
        const double farFrom = ts + 0.1 * unit(rng);
        const BeamLanes lanes{beam.ox.data(),  beam.oy.data(),   beam.oz.data(), beam.r2.data(),
                              beam.key.data(), beam.slot.data(), beam.size()};
        const size_t room = beam.ox.size() + 4;
        std::vector<EarlySupport> e2(room), e4(room);
        std::vector<LateSupport> l2(room), l4(room), f2(room), f4(room);
        const ScanCounts n2 =
            scanBeforeDepthPairs(lanes, 0, dir, ts, farFrom, {e2.data(), l2.data(), f2.data()});
        // The scalar reference: closest approach, then entry and exit, candidate by candidate.
        size_t re = 0, rl = 0, rf = 0;
        for (size_t j = 0; j < n2.next; ++j) {
            const double ox = beam.ox[j], oy = beam.oy[j], oz = beam.oz[j];
            const double tc = ox * d.x + oy * d.y + oz * d.z;
            const double px = ox - tc * d.x, py = oy - tc * d.y, pz = oz - tc * d.z;
            const double h2 = px * px + py * py + pz * pz;
            if (!(h2 < beam.r2[j]))
                continue;
            const double half = std::sqrt(beam.r2[j] - h2);
            const LateSupport expected{tc, h2, half, beam.slot[j]};
            if (tc - half >= farFrom) {
                REQUIRE(rf < n2.far);
                CHECK(sameLate(f2[rf++], expected));
            } else if (tc - half >= ts) {
                REQUIRE(rl < n2.late);
                CHECK(sameLate(l2[rl++], expected));
            } else if (tc + half > 0) {
                REQUIRE(re < n2.early);
                CHECK(e2[re].slot == beam.slot[j]);
                CHECK(sameBits(e2[re].t0, std::max(tc - half, 0.0)));
                CHECK(sameBits(e2[re].t1, tc + half));
                CHECK(sameBits(e2[re].tc, tc));
                CHECK(sameBits(e2[re].h2, h2));
                ++re;
            }
        }
        CHECK(re == n2.early);
        CHECK(rl == n2.late);
        CHECK(rf == n2.far);
        // The scan stops at the first block keyed at or beyond ts.
        CHECK(n2.next % 4 == 0);
        if (n2.next < beam.size())
            CHECK(beam.key[n2.next] >= ts);
        if (n2.next > 0)
            CHECK(beam.key[n2.next - 4] < ts);
        early += n2.early;
        late += n2.late;
        far += n2.far;
        ScanCounts n4;
        if (scanBeforeDepthQuads(lanes, 0, dir, ts, farFrom, {e4.data(), l4.data(), f4.data()},
                                 n4)) {
            quadsRan = true;
            REQUIRE(n4.next == n2.next);
            REQUIRE(n4.early == n2.early);
            REQUIRE(n4.late == n2.late);
            REQUIRE(n4.far == n2.far);
            for (size_t k = 0; k < n2.early; ++k) {
                CHECK(e4[k].slot == e2[k].slot);
                CHECK((sameBits(e4[k].t0, e2[k].t0) && sameBits(e4[k].t1, e2[k].t1) &&
                       sameBits(e4[k].tc, e2[k].tc) && sameBits(e4[k].h2, e2[k].h2)));
            }
            for (size_t k = 0; k < n2.late; ++k)
                CHECK(sameLate(l4[k], l2[k]));
            for (size_t k = 0; k < n2.far; ++k)
                CHECK(sameLate(f4[k], f2[k]));
            ++compared;
        }
    }
    // Both kinds of support occur, so the checks above mean something.
    CHECK(early > 200);
    CHECK(late > 50);
    CHECK(far > 50);
    if (!quadsRan)
        MESSAGE("this CPU has no AVX2: only the two-lane build was checked");
    else
        CHECK(compared == 200);
}
