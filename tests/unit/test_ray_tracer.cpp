#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "k10/model/blob_kernel.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/render/quartic_root.hpp"
#include "k10/render/ray_beam.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"
#include "k10/view/camera.hpp"

using namespace k10;

namespace {

GridGeometry gridAround(double lo, double hi) {
    GridGeometry g;
    const int64_t n = 32;
    const double s = (hi - lo) / double(n);
    g.dims = {n, n, n};
    g.spacing = {s, s, s};
    g.origin = {lo + 0.5 * s, lo + 0.5 * s, lo + 0.5 * s};
    return g;
}

BlendKernel kernelOf(double k, double eps) {
    BlendKernel kr;
    kr.radiusFactor = k;
    kr.threshold = eps;
    return kr;
}

// First intersection of a ray with a sphere, or -1.
double sphereHit(const Vec3& o, const Vec3& d, const Vec3& c, double r) {
    const Vec3 oc = c - o;
    const double tc = dot(oc, d);
    const Vec3 perp = oc - d * tc;
    const double h2 = dot(perp, perp);
    if (h2 >= r * r)
        return -1;
    const double t = tc - std::sqrt(r * r - h2);
    return t >= 0 ? t : -1;
}

double unionHit(const BallSet& b, const Vec3& o, const Vec3& d) {
    double best = -1;
    for (size_t i = 0; i < b.size(); ++i) {
        const double t = sphereHit(o, d, {b.x[i], b.y[i], b.z[i]}, b.radius[i]);
        if (t >= 0 && (best < 0 || t < best))
            best = t;
    }
    return best;
}

double field(const BallSet& b, double k, const Vec3& p) {
    double f = 0;
    for (size_t i = 0; i < b.size(); ++i) {
        const Vec3 q = p - Vec3{b.x[i], b.y[i], b.z[i]};
        const double R = k * b.radius[i];
        f += blobKernel(dot(q, q), R * R, b.strength[i]);
    }
    return f;
}

// Brute force: fine sampling of f along the ray, then bisection of the first bracket.
struct Brute {
    double t = -1;
    double maxField = 0;
};
Brute bruteBlend(const BallSet& b, double k, double eps, const Vec3& o, const Vec3& d, double tMax,
                 double step) {
    Brute r;
    double prevT = 0, prevF = field(b, k, o) - eps;
    for (double t = step; t <= tMax; t += step) {
        const double f = field(b, k, o + d * t) - eps;
        r.maxField = std::max(r.maxField, f + eps);
        if (prevF < 0 && f >= 0 && r.t < 0) {
            double lo = prevT, hi = t;
            for (int i = 0; i < 60; ++i) {
                const double m = 0.5 * (lo + hi);
                (field(b, k, o + d * m) - eps < 0 ? lo : hi) = m;
            }
            r.t = 0.5 * (lo + hi);
        }
        prevT = t;
        prevF = f;
    }
    return r;
}

Vec3 randomUnit(std::mt19937& rng) {
    std::normal_distribution<double> n(0, 1);
    return normalize(Vec3{n(rng), n(rng), n(rng)});
}

BallSet ringOfBalls(int count, double ringRadius, double ballRadius) {
    BallSet b;
    for (int i = 0; i < count; ++i) {
        const double a = 2 * M_PI * i / count;
        b.push(float(ringRadius * std::cos(a)), float(ringRadius * std::sin(a)), 0.0f,
               float(ballRadius));
    }
    return b;
}

} // namespace

TEST_CASE("first quartic root: exact against polynomials with known roots") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 3);
    for (int trial = 0; trial < 2000; ++trial) {
        double r[4];
        for (double& x : r)
            x = u(rng);
        // p = -(t - r0)(t - r1)(t - r2)(t - r3) shifted so p(0) < 0 when possible.
        double c[5] = {1, 0, 0, 0, 0};
        for (double root : r) { // multiply by (t - root)
            double n[5] = {0, 0, 0, 0, 0};
            for (int i = 0; i < 4; ++i) {
                n[i + 1] += c[i];
                n[i] -= root * c[i];
            }
            for (int i = 0; i < 5; ++i)
                c[i] = n[i];
        }
        if (c[0] > 0)
            for (double& x : c)
                x = -x;
        if (c[0] == 0)
            continue;
        const double width = 2.0;
        double expect = -1;
        // First root in [0, width] where the sign goes from - to + (or touches).
        std::sort(r, r + 4);
        for (double x : r)
            if (x >= 0 && x <= width) {
                // Sign just after x must be >= 0 for a crossing from below.
                const double after =
                    (((c[4] * (x + 1e-9) + c[3]) * (x + 1e-9) + c[2]) * (x + 1e-9) + c[1]) *
                        (x + 1e-9) +
                    c[0];
                if (after >= 0 || std::count(r, r + 4, x) > 1) {
                    expect = x;
                    break;
                }
            }
        double got;
        const bool found = firstQuarticRoot(c, width, 1e-10, got);
        // Close double roots are ill-conditioned; skip the near-degenerate draws.
        bool nearDouble = false;
        for (int i = 0; i < 3; ++i)
            nearDouble |= r[i + 1] - r[i] < 1e-3;
        if (nearDouble)
            continue;
        REQUIRE(found == (expect >= 0));
        if (found)
            CHECK(got == doctest::Approx(expect).epsilon(1e-7));
    }
}

TEST_CASE("one ball: union silhouette and depth are the analytic sphere") {
    BallSet b;
    b.push(0.1f, -0.2f, 0.3f, 1.0f);
    const GridGeometry g = gridAround(-2, 2);
    const auto L = prepareBalls(b, kernelOf(1.3, 0.5), g);
    const Camera cam = makeCamera(g, ViewSpec{25, 15, 2.5}, 96, 64);
    int hits = 0, checked = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const Vec3 d = cam.rayDirection(x, y);
            const double t = sphereHit(cam.eye, d, {0.1, -0.2, 0.3}, 1.0);
            const RayHit h = traceRay(*L, RenderMode::Union, cam.eye, d);
            REQUIRE(h.hit == (t >= 0));
            if (h.hit) {
                ++hits;
                CHECK(h.t == doctest::Approx(t).epsilon(1e-7));
                const Vec3 p = cam.eye + d * h.t;
                const Vec3 radial = normalize(p - Vec3{0.1, -0.2, 0.3});
                CHECK(dot(radial, h.normal) == doctest::Approx(1.0).epsilon(1e-6));
            }
            ++checked;
        }
    CHECK(hits > checked / 10);
}

TEST_CASE("one ball: blend surface is the sphere of radius R sqrt(1 - sqrt(eps/s))") {
    BallSet b;
    b.push(0.0f, 0.0f, 0.0f, 1.0f, 1.0f);
    b.push(0.0f, 0.0f, 5.0f, 0.5f, 2.0f); // far away, different strength
    const double k = 1.3, eps = 0.5;
    const GridGeometry g = gridAround(-2, 6);
    const auto L = prepareBalls(b, kernelOf(k, eps), g);
    const double rho0 = isolatedBlobRadius(k * 1.0, 1.0, eps);
    const double rho1 = isolatedBlobRadius(k * 0.5, 2.0, eps);
    CHECK(rho0 < 1.0);
    std::mt19937 rng(3);
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
        const Vec3 o = randomUnit(rng) * 9.0 + Vec3{0, 0, 2.5};
        const Vec3 target = Vec3{0, 0, (i % 2) * 5.0} + randomUnit(rng) * 1.2;
        const Vec3 d = normalize(target - o);
        const double t0 = sphereHit(o, d, {0, 0, 0}, rho0), t1 = sphereHit(o, d, {0, 0, 5}, rho1);
        double t = t0;
        if (t1 >= 0 && (t < 0 || t1 < t))
            t = t1;
        const RayHit h = traceRay(*L, RenderMode::Blend, o, d);
        // Grazing rays within 1e-6 of the silhouette are ambiguous in float geometry.
        const double h0 = length(cross(Vec3{0, 0, 0} - o, d)),
                     h1 = length(cross(Vec3{0, 0, 5} - o, d));
        if (std::fabs(h0 - rho0) < 1e-5 || std::fabs(h1 - rho1) < 1e-5)
            continue;
        REQUIRE(h.hit == (t >= 0));
        if (h.hit) {
            ++hits;
            CHECK(h.t == doctest::Approx(t).epsilon(1e-6));
        }
    }
    CHECK(hits > 300);
}

TEST_CASE("two overlapping balls: union depth is the nearer sphere, blend bulges between") {
    BallSet b;
    b.push(-0.6f, 0.0f, 0.0f, 1.0f);
    b.push(0.7f, 0.1f, 0.0f, 0.8f);
    const GridGeometry g = gridAround(-2, 2);
    const auto L = prepareBalls(b, kernelOf(1.3, 0.5), g);
    std::mt19937 rng(11);
    for (int i = 0; i < 3000; ++i) {
        const Vec3 o = randomUnit(rng) * 6.0;
        const Vec3 d = normalize(randomUnit(rng) * 1.5 - o);
        const double t = unionHit(b, o, d);
        const RayHit h = traceRay(*L, RenderMode::Union, o, d);
        REQUIRE(h.hit == (t >= 0));
        if (h.hit)
            CHECK(h.t == doctest::Approx(t).epsilon(1e-7));
    }
    // Blend: on the axis between the centres the fields add up, so the surface passes through
    // the waist where each ball alone would leave a gap... check against brute force.
    for (int i = 0; i < 300; ++i) {
        const Vec3 o = randomUnit(rng) * 5.0;
        const Vec3 d = normalize(randomUnit(rng) * 1.2 - o);
        const Brute br = bruteBlend(b, 1.3, 0.5, o, d, 10.0, 1e-3);
        const RayHit h = traceRay(*L, RenderMode::Blend, o, d);
        if (h.hit != (br.t >= 0)) {
            CHECK(std::fabs(br.maxField - 0.5) < 1e-4); // only grazing rays may disagree
            continue;
        }
        if (h.hit)
            CHECK(h.t == doctest::Approx(br.t).epsilon(1e-6));
    }
}

TEST_CASE("torus of balls: union and blend match brute force, normals match the gradient") {
    const BallSet b = ringOfBalls(40, 2.0, 0.45);
    const double k = 1.3, eps = 0.5;
    const GridGeometry g = gridAround(-3, 3);
    const auto L = prepareBalls(b, kernelOf(k, eps), g);
    std::mt19937 rng(5);
    int blendHits = 0;
    for (int i = 0; i < 2000; ++i) {
        const Vec3 o = randomUnit(rng) * 7.0;
        const Vec3 d = normalize(randomUnit(rng) * 2.5 - o);
        const double t = unionHit(b, o, d);
        const RayHit h = traceRay(*L, RenderMode::Union, o, d);
        REQUIRE(h.hit == (t >= 0));
        if (h.hit)
            CHECK(h.t == doctest::Approx(t).epsilon(1e-7));
    }
    for (int i = 0; i < 300; ++i) {
        const Vec3 o = randomUnit(rng) * 6.0;
        const Vec3 d = normalize(randomUnit(rng) * 2.5 - o);
        const Brute br = bruteBlend(b, k, eps, o, d, 12.0, 2e-3);
        const RayHit h = traceRay(*L, RenderMode::Blend, o, d);
        if (h.hit != (br.t >= 0)) {
            CHECK(std::fabs(br.maxField - eps) < 1e-3);
            continue;
        }
        if (!h.hit)
            continue;
        ++blendHits;
        CHECK(h.t == doctest::Approx(br.t).epsilon(1e-6));
        const Vec3 p = o + d * h.t;
        CHECK(field(b, k, p) == doctest::Approx(eps).epsilon(1e-6));
        // Numerical gradient.
        const double e = 1e-5;
        const Vec3 grad{field(b, k, p + Vec3{e, 0, 0}) - field(b, k, p - Vec3{e, 0, 0}),
                        field(b, k, p + Vec3{0, e, 0}) - field(b, k, p - Vec3{0, e, 0}),
                        field(b, k, p + Vec3{0, 0, e}) - field(b, k, p - Vec3{0, 0, e})};
        CHECK(dot(normalize(-grad), h.normal) == doctest::Approx(1.0).epsilon(1e-5));
    }
    CHECK(blendHits > 30);
    // The hole: a ray down the axis passes through the middle of the ring.
    CHECK_FALSE(traceRay(*L, RenderMode::Blend, {0, 0, 5}, {0, 0, -1}).hit);
    CHECK_FALSE(traceRay(*L, RenderMode::Union, {0, 0, 5}, {0, 0, -1}).hit);
    const RayHit down = traceRay(*L, RenderMode::Union, {2, 0, 5}, {0, 0, -1});
    REQUIRE(down.hit);
    CHECK(down.t == doctest::Approx(5 - 0.45));
}

TEST_CASE("random overlapping blob: blend matches brute force") {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> pos(-1.5, 1.5), rad(0.1, 0.35), str(0.7, 1.5);
    BallSet b;
    for (int i = 0; i < 150; ++i)
        b.push(float(pos(rng)), float(pos(rng)), float(pos(rng)), float(rad(rng)), float(str(rng)));
    const GridGeometry g = gridAround(-2.5, 2.5);
    const auto L = prepareBalls(b, kernelOf(1.4, 0.6), g);
    int hits = 0;
    for (int i = 0; i < 150; ++i) {
        const Vec3 o = randomUnit(rng) * 5.0;
        const Vec3 d = normalize(randomUnit(rng) * 1.5 - o);
        const Brute br = bruteBlend(b, 1.4, 0.6, o, d, 10.0, 1e-3);
        const RayHit h = traceRay(*L, RenderMode::Blend, o, d);
        if (h.hit != (br.t >= 0)) {
            CHECK(std::fabs(br.maxField - 0.6) < 1e-3);
            continue;
        }
        if (h.hit) {
            ++hits;
            // The brute force's first bracket may skip a sliver thinner than its step; ours not.
            CHECK(h.t <= br.t + 1e-6);
            CHECK(field(b, 1.4, o + d * h.t) == doctest::Approx(0.6).epsilon(1e-6));
        }
    }
    CHECK(hits > 50);
}

TEST_CASE("frames are the same bytes for any thread count and tiles agree with the frame") {
    const BallSet b = ringOfBalls(30, 2.0, 0.5);
    Model m = Model::singleLevel("test:ring", gridAround(-3, 3), b);
    const auto L = prepareLevel(m, 0);
    CHECK(primitiveCount(*L) == 30);
    CHECK_THROWS_AS(prepareLevel(m, 1), InputError);
    CHECK_THROWS_AS(prepareLevel(m, -1), InputError);
    FrameSettings fs;
    fs.width = 77;
    fs.height = 45;
    fs.view = ViewSpec{40, 35, 2.2};
    for (RenderMode mode : {RenderMode::Blend, RenderMode::Union}) {
        fs.mode = mode;
        setThreadCount(1);
        const Pixels one = renderFrame(*L, fs);
        setThreadCount(2);
        const Pixels two = renderFrame(*L, fs);
        setThreadCount(0);
        CHECK(one == two);
        TileRect r{33, 10, 20, 17};
        Pixels tile;
        renderTile(*L, fs, r, tile);
        bool same = true;
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width * 3; ++x)
                same &= tile[size_t(y * r.width * 3 + x)] ==
                        one[size_t((r.y0 + y) * fs.width * 3 + r.x0 * 3 + x)];
        CHECK(same);
        // Something is drawn and something is background.
        size_t bg = 0;
        for (size_t i = 0; i < one.size(); i += 3)
            bg += one[i] == 41 && one[i + 1] == 44;
        CHECK(bg > 100);
        CHECK(bg < one.size() / 3 - 100);
    }
    Pixels tile;
    CHECK_THROWS_AS(renderTile(*L, fs, TileRect{70, 0, 10, 10}, tile), InputError);
}

TEST_CASE("preparing a level of 50,000 balls") {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> pos(0, 100), rad(0.5, 2.0);
    BallSet b;
    for (int i = 0; i < 50000; ++i)
        b.push(float(pos(rng)), float(pos(rng)), float(pos(rng)), float(rad(rng)));
    Model m = Model::singleLevel("test:random", gridAround(0, 100), b);
    Timer t;
    const auto L = prepareLevel(m, 0);
    const double ms = t.elapsedMs();
    MESSAGE("prepareLevel(50k) took " << ms << " ms (k10-bench-render measures it)");
    CHECK(primitiveCount(*L) == 50000);
}

TEST_CASE("beam tracing gives the same hits as single rays from outside and inside") {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> pos(-1.5, 1.5), rad(0.1, 0.4), str(0.7, 1.5);
    BallSet b;
    for (int i = 0; i < 300; ++i)
        b.push(float(pos(rng)), float(pos(rng)), float(pos(rng)), float(rad(rng)), float(str(rng)));
    const GridGeometry g = gridAround(-2.5, 2.5);
    const auto L = prepareBalls(b, kernelOf(1.4, 0.6), g);
    // Views from afar and from inside the cloud (eye inside supports and balls).
    const ViewSpec views[] = {{30, 20, 2.2}, {200, -40, 1.3}, {75, 10, 0.2}, {310, 60, 0.05}};
    BeamCandidates beam;
    size_t rays = 0, hits = 0, candidates = 0, beams = 0, keyChecks = 0, keyViolations = 0;
    uint64_t skipTried = 0, skipShown = 0; // with the hit itself as the hint
    for (const ViewSpec& v : views) {
        const Camera cam = makeCamera(g, v, 61, 47);
        auto corner = [&](double x, double y) {
            const double sx = (x / cam.width * 2.0 - 1.0) * cam.tanHalfV * cam.aspect;
            const double sy = (1.0 - y / cam.height * 2.0) * cam.tanHalfV;
            return cam.forward + cam.right * sx + cam.up * sy;
        };
        // Blocks of varied shapes, down to one pixel.
        for (int by = 0; by < cam.height;) {
            const int h = 1 + int(rng() % 9);
            const int ey = std::min(cam.height, by + h);
            for (int bx = 0; bx < cam.width;) {
                const int w = 1 + int(rng() % 9);
                const int ex = std::min(cam.width, bx + w);
                const Vec3 corners[4] = {corner(bx, by), corner(ex, by), corner(ex, ey),
                                         corner(bx, ey)};
                for (RenderMode mode : {RenderMode::Blend, RenderMode::Union}) {
                    gatherBeam(*L, mode, cam.eye, corners, beam);
                    candidates += beam.size();
                    ++beams;
                    for (int y = by; y < ey; ++y)
                        for (int x = bx; x < ex; ++x) {
                            const Vec3 d = cam.rayDirection(x, y);
                            // Every key is a lower bound of where this ray enters that ball.
                            for (size_t j = 0; j < beam.size(); ++j) {
                                const Vec3 oc{beam.ox[j], beam.oy[j], beam.oz[j]};
                                const double tc = dot(oc, d);
                                const Vec3 perp = oc - d * tc;
                                const double h2 = dot(perp, perp);
                                if (h2 >= beam.r2[j])
                                    continue;
                                const double half = std::sqrt(beam.r2[j] - h2);
                                if (tc + half <= 0)
                                    continue;
                                keyViolations += beam.key[j] > std::max(tc - half, 0.0);
                                ++keyChecks;
                            }
                            const RayHit a = traceRay(*L, mode, cam.eye, d);
                            ++rays;
                            hits += a.hit;
                            // Depth hints only steer the work: none, far too near (everything
                            // set aside), around the hit (where the sweep starts just before
                            // it, or has to fall back when the hint is a little too far), and
                            // far beyond it.
                            const double noHint = std::numeric_limits<double>::infinity();
                            const double hints[] = {noHint,
                                                    0.0,
                                                    a.hit ? a.t * 0.97 : 1.0,
                                                    a.hit ? a.t * 0.9995 : 1.5,
                                                    a.hit ? a.t : 2.0,
                                                    a.hit ? a.t * 1.0005 : 2.5,
                                                    a.hit ? a.t * 1.02 : 3.0,
                                                    1e6};
                            for (double hint : hints) {
                                const SkipAheadStats before = skipAheadStats();
                                const RayHit c = traceBeamRay(*L, mode, beam, d, hint);
                                if (a.hit && hint == a.t) {
                                    skipTried += skipAheadStats().tried - before.tried;
                                    skipShown += skipAheadStats().shown - before.shown;
                                }
                                REQUIRE(a.hit == c.hit);
                                if (a.hit) {
                                    CHECK(a.t == c.t);
                                    CHECK(a.normal.x == c.normal.x);
                                    CHECK(a.normal.y == c.normal.y);
                                    CHECK(a.normal.z == c.normal.z);
                                }
                            }
                        }
                }
                bx = ex;
            }
            by = ey;
        }
    }
    CHECK(hits > rays / 4);
    CHECK(hits < rays);
    CHECK(keyChecks > rays);
    CHECK(keyViolations == 0);
    // Given the true depth, both ways are exercised: skipping ahead (the bound shows no root
    // before it) and falling back to a sweep from 0 (it cannot show that in this dense cloud).
    MESSAGE("skip-ahead: " << skipShown << " of " << skipTried);
    CHECK(skipShown > 500);
    CHECK(skipTried - skipShown > 500);
    // The cull must actually cull: far fewer candidates per beam than balls.
    CHECK(double(candidates) / double(beams) < 0.5 * double(b.size()));
}

TEST_CASE("beam ray statistics count the candidates, crossings and kernels of each ray") {
    // Two balls one behind the other on the z axis, seen from the eye at z = -5.
    BallSet b;
    b.push(0.0f, 0.0f, 0.0f, 1.0f, 1.0f);
    b.push(0.0f, 0.0f, 3.0f, 1.0f, 1.0f);
    const GridGeometry g = gridAround(-2, 5);
    const auto L = prepareBalls(b, kernelOf(1.3, 0.5), g);
    const Vec3 eye{0, 0, -5};
    const Vec3 corners[4] = {{-0.5, -0.5, 1}, {0.5, -0.5, 1}, {0.5, 0.5, 1}, {-0.5, 0.5, 1}};
    BeamCandidates beam;
    gatherBeam(*L, RenderMode::Blend, eye, corners, beam);
    REQUIRE(beam.size() == 2);
    // Along the axis: both supports crossed, the first ball's kernel alone at the hit.
    BeamRayStats before = beamRayStats();
    const RayHit h = traceBeamRay(*L, RenderMode::Blend, beam, Vec3{0, 0, 1});
    BeamRayStats after = beamRayStats();
    REQUIRE(h.hit);
    CHECK(after.rays - before.rays == 1);
    CHECK(after.hits - before.hits == 1);
    CHECK(after.activeAtHits - before.activeAtHits == 1);
    CHECK(after.crossed - before.crossed >= 1);
    CHECK(after.crossed - before.crossed <= after.scanned - before.scanned);
    CHECK(after.scanned - before.scanned <= beam.size());
    // 0.38 rad off the axis: both supports (radius 1.3 at distances 5 and 8) are missed.
    before = beamRayStats();
    const RayHit m = traceBeamRay(*L, RenderMode::Blend, beam, normalize(Vec3{0.4, 0, 1}));
    after = beamRayStats();
    CHECK_FALSE(m.hit);
    CHECK(after.rays - before.rays == 1);
    CHECK(after.hits - before.hits == 0);
    CHECK(after.crossed - before.crossed == 0);
    CHECK(after.activeAtHits - before.activeAtHits == 0);
}
