#include "k10/render/ray_tracer.hpp"

#include "bvh_walk.hpp"
#include "double2.hpp"
#include "fixed_sum.hpp"
#include "k10/model/blob_kernel.hpp"
#include "k10/render/detail/beam_scan.hpp"
#include "k10/render/quartic_root.hpp"
#include "k10/render/ray_beam.hpp"
#include "kernel_sums.hpp"
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace k10 {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Around a beam ray's predicted depth, in scene radii: supports starting beyond depth +
// kDeferSlack are set aside, and the sweep tries to start at depth - kSkipSlack
// (traceBlendBeam). Flat optimum on the bunny at 512x512 (instruction and misprediction
// counts): 0.003-0.005 and 0.0003-0.0007; the predicted depth is within 1e-4 for 4 pixels in 5.
constexpr double kDeferSlack = 0.003, kSkipSlack = 0.0005;
// The packed sums over kernels (kernel_sums.hpp) pay from one whole block of four: below, their
// setup costs more than the scalar loops (generated blobs, about 2 kernels a ray: 2 % slower).
constexpr size_t kPackedFrom = 4;

// A kernel's support crossed by the ray: [t0, t1], closest approach tc at squared distance h2
// (the kernel's 1/R^2 and strength are read from the level by slot).
using Interval = EarlySupport;
// An event of the sweep: time and the interval it belongs to. Ties are broken by the ball's
// slot, so the sweep is a pure function of the gathered set, whatever order the supports were
// met in (single ray, beam or skip-ahead).
using Event = SweepEvent;

// A list whose capacity the caller reserves up front, so appending in the hot loops checks
// nothing (std::vector::push_back's capacity test was 8 % of a frame).
template <class T> class RayList {
  public:
    void reserve(size_t n) {
        if (store_.size() < n)
            store_.resize(std::max(n, 2 * store_.size()));
    }
    void push(const T& v) { store_[size_++] = v; } // within the reserved capacity
    void clear() { size_ = 0; }
    void resize(size_t n) { size_ = n; } // within the reserved capacity; new entries written
    size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    T& operator[](size_t i) { return store_[i]; }
    const T& operator[](size_t i) const { return store_[i]; }
    T& back() { return store_[size_ - 1]; }
    T* begin() { return store_.data(); }
    T* end() { return store_.data() + size_; }
    const T* begin() const { return store_.data(); }
    const T* end() const { return store_.data() + size_; }

  private:
    std::vector<T> store_;
    size_t size_ = 0;
};

// Per-thread scratch reused across rays, so tracing does not allocate. Every list holds at most
// one entry per support met, so one reserve per ray (or per support on the BVH path) covers all.
struct Scratch {
    RayList<Interval> ivals; // every support met by this ray before the hit bound
    RayList<Event> pending;  // entries not reached yet, ascending from pendingHead
    size_t pendingHead = 0;
    // Kernels active at the sweep point, in no particular order: every sum over them is
    // order-independent (fixed_sum.hpp). nextExit indexes the first of them to exit.
    RayList<Event> active;
    size_t nextExit = 0;
    // Beam rays: supports crossed that surely start beyond the depth hint, kept aside unsorted
    // with no interval computed. Most lie beyond the hit and are never needed; the sweep takes
    // them in (deferUntil = +inf) only if it has to go past the hint.
    using Deferred = LateSupport;
    RayList<Deferred> deferred;
    double deferUntil = kInf;
    int deferredTakes = 0;       // deferred supports taken in one at a time on this ray
    RayList<Event> spill;        // skipAhead's fallback reorders pending through it
    RayList<Deferred> spillLate; // skipAhead: supports starting beyond its start point
    void reset() {
        ivals.clear();
        pending.clear();
        pendingHead = 0;
        active.clear();
        nextExit = 0;
        deferred.clear();
        deferUntil = kInf;
        deferredTakes = 0;
    }
    void reserve(size_t n) {
        ivals.reserve(n);
        pending.reserve(n);
        active.reserve(n);
        deferred.reserve(n);
        spill.reserve(n);
        spillLate.reserve(n);
    }
};
thread_local Scratch tlsScratch;
thread_local SkipAheadStats tlsSkipStats;
thread_local BeamRayStats tlsBeamStats;

struct RaySetup {
    float org[3], invDir[3];
};
RaySetup setupRay(const Vec3& o, const Vec3& d) {
    RaySetup r;
    for (int a = 0; a < 3; ++a) {
        r.org[a] = float(o[a]);
        double c = d[a];
        if (std::fabs(c) < 1e-30)
            c = std::copysign(1e-30, c);
        r.invDir[a] = float(1.0 / c);
    }
    return r;
}

// (Bitwise, not short-circuit: as branches, these comparisons were a sixth of a frame's
// mispredictions.)
inline bool eventBefore(const Event& a, const Event& b) {
    return (a.t < b.t) | ((a.t == b.t) & (a.slot < b.slot));
}

// Supports arrive nearly in entry order (beam candidates are sorted by an entry lower bound),
// so insertion from the back is short.
inline void insertPending(Scratch& S, const Event& e) {
    S.pending.push(e);
    size_t j = S.pending.size() - 1;
    while (j > S.pendingHead && eventBefore(e, S.pending[j - 1])) {
        S.pending[j] = S.pending[j - 1];
        --j;
    }
    S.pending[j] = e;
}

inline void insertActive(Scratch& S, const Event& e) {
    S.active.push(e);
    if (S.active.size() == 1 || eventBefore(e, S.active[S.nextExit]))
        S.nextExit = S.active.size() - 1;
}

// Points nextExit at the active kernel that exits first.
inline void findNextExit(Scratch& S) {
    S.nextExit = 0;
    for (size_t j = 1; j < S.active.size(); ++j)
        if (eventBefore(S.active[j], S.active[S.nextExit]))
            S.nextExit = j;
}

// Removes the kernel that exits first.
inline void removeNextExit(Scratch& S) {
    S.active[S.nextExit] = S.active.back();
    S.active.resize(S.active.size() - 1);
    findNextExit(S);
}

Vec3 blendNormal(const PreparedLevel& L, const Scratch& S, const Vec3& p, const Vec3& dir) {
    // Every kernel that is non-zero at p is active on the span that holds p.
    const double scale = fixedPointScale(L.gradientExponent, S.active.size());
    FixedSum gx(scale), gy(scale), gz(scale);
    if (S.active.size() >= kPackedFrom && packedKernelSums()) {
        uint64_t sums[3] = {0, 0, 0};
        addGradientSums(L, S.active.begin(), S.active.size(), S.ivals.begin(), p, scale, sums);
        gx.addFixed(sums[0]);
        gy.addFixed(sums[1]);
        gz.addFixed(sums[2]);
    } else
        for (const Event& ev : S.active) {
            const Interval& a = S.ivals[ev.index];
            const uint32_t i = a.slot;
            const Vec3 q{p.x - L.cx[i], p.y - L.cy[i], p.z - L.cz[i]};
            const double invR2 = L.invSupport2[i];
            const double u = 1.0 - dot(q, q) * invR2;
            if (u <= 0)
                continue;
            const double w = -4.0 * double(L.strength[i]) * u * invR2;
            gx.add(q.x * w);
            gy.add(q.y * w);
            gz.add(q.z * w);
        }
    const Vec3 g{gx.value(), gy.value(), gz.value()};
    const double len = length(g);
    return len > 0 ? g * (-1.0 / len) : -dir;
}

// The running sum of the active kernels' quartics in tau = t - ref, kept in named scalars so
// it stays in registers (as an array, the compiler mixed scalar stores with packed loads of it,
// and every span stalled on store forwarding).
struct Quartic {
    double c0 = 0, c1 = 0, c2 = 0, c3 = 0, c4 = 0;
};

// One kernel s (1 - |o + t d - c|^2 / R^2)^2 along the ray as a quartic in tau = t - ref:
// with e = ref - tc and h2 the squared distance of closest approach, the kernel is
// s (al + be tau + ga tau^2)^2. Every sum of kernels (running, exact, skip-ahead) takes its
// terms from here, so they round alike.
struct KernelTerms {
    double t0, t1, t2, t3, t4;
};
inline KernelTerms kernelTerms(double s, double e, double h2, double invR2) {
    const double al = 1.0 - (e * e + h2) * invR2;
    const double be = -2.0 * e * invR2;
    const double ga = -invR2;
    return {s * al * al, s * 2.0 * al * be, s * (be * be + 2.0 * al * ga), s * 2.0 * be * ga,
            s * ga * ga};
}

inline void addTerms(Quartic& P, const KernelTerms& k) {
    P.c0 += k.t0;
    P.c1 += k.t1;
    P.c2 += k.t2;
    P.c3 += k.t3;
    P.c4 += k.t4;
}

// Adds sign * (kernel of interval a) to P.
inline void addKernel(Quartic& P, const PreparedLevel& L, const Interval& a, double ref,
                      double sign) {
    addTerms(
        P, kernelTerms(sign * double(L.strength[a.slot]), ref - a.tc, a.h2, L.invSupport2[a.slot]));
}

// Re-expands P around a point delta further along the ray (Taylor shift of a quartic: four
// rounds of synthetic division).
inline void shiftQuartic(Quartic& P, double delta) {
    P.c3 += delta * P.c4;
    P.c2 += delta * P.c3;
    P.c1 += delta * P.c2;
    P.c0 += delta * P.c1;
    P.c3 += delta * P.c4;
    P.c2 += delta * P.c3;
    P.c1 += delta * P.c2;
    P.c3 += delta * P.c4;
    P.c2 += delta * P.c3;
    P.c3 += delta * P.c4;
}

// Largest Bernstein coefficient of P - eps on [0, w]: an upper bound of P - eps there.
inline double bernsteinMax(const Quartic& P, double eps, double w) {
    const double a0 = P.c0 - eps, a1 = P.c1 * w, a2 = P.c2 * w * w, a3 = P.c3 * w * w * w,
                 a4 = P.c4 * w * w * w * w;
    // (Products by reciprocals, not divisions: this only rejects, with a margin far above them.)
    const double b1 = a0 + a1 * 0.25, b2 = a0 + a1 * 0.5 + a2 * (1.0 / 6.0),
                 b3 = a0 + 0.75 * a1 + 0.5 * a2 + 0.25 * a3, b4 = a0 + a1 + a2 + a3 + a4;
    return std::max(std::max(a0, b1), std::max(std::max(b2, b3), b4));
}

// What skipAhead learns from the supports starting before ts (ivals [first, end)): the sum of
// the largest value each kernel takes on [0, ts] (where the ray comes closest to its centre),
// the running quartic of the kernels active at ts (around ts, as addKernel would), the last
// event before ts, and the cores entered (bounding the hit, as in acceptSupport).
struct EarlySummary {
    double reachSum = 0, lastEvent = 0;
    Quartic P;
};

// The plain loop, kept for the side-by-side benchmark (K10_SWEEP_SCALAR=1).
inline void summariseEarlyScalar(const PreparedLevel& L, const Scratch& S, size_t first, size_t end,
                                 double ts, EarlySummary& out, double& bound) {
    double reachSum = 0, lastEvent = 0;
    Quartic P;
    for (size_t k = first; k < end; ++k) {
        const Interval& a = S.ivals[k];
        const double invR2 = L.invSupport2[a.slot], strength = double(L.strength[a.slot]);
        const double e = std::min(std::max(a.tc, a.t0), std::min(a.t1, ts)) - a.tc;
        const double u = std::max(1.0 - (e * e + a.h2) * invR2, 0.0);
        reachSum += strength * u * u;
        addTerms(P, kernelTerms(a.t1 > ts ? strength : 0.0, ts - a.tc, a.h2, invR2));
        lastEvent = std::max(lastEvent, a.t1 <= ts ? a.t1 : a.t0);
        const double c2 = L.core2[a.slot];
        const double tCore = std::max(a.tc - std::sqrt(std::max(c2 - a.h2, 0.0)), 0.0);
        const double padded = tCore + 1e-9 * (tCore + L.sceneRadius);
        bound = a.h2 < c2 ? std::min(bound, padded) : bound;
    }
    out = {reachSum, lastEvent, P};
}

// The same, operation for operation (same bits), with the per-support arithmetic two supports
// at a time and without branches (as compiled, the clamps of the plain loop were branches on
// whether the ray enters a core, which the predictor cannot learn); the sums still take their
// terms one by one in support order.
inline void summariseEarlyPairs(const PreparedLevel& L, const Scratch& S, size_t first, size_t end,
                                double ts, EarlySummary& out, double& bound) {
    const Double2 tsv = Double2::splat(ts), zero = Double2::splat(0.0), one = Double2::splat(1.0),
                  two = Double2::splat(2.0), minusTwo = Double2::splat(-2.0),
                  inf = Double2::splat(kInf), pad = Double2::splat(1e-9),
                  radius = Double2::splat(L.sceneRadius);
    double reachSum = 0, lastEvent = 0;
    Quartic P;
    for (size_t k = first; k < end; k += 2) {
        const Interval& a = S.ivals[k];
        const Interval& b = S.ivals[k + 1 < end ? k + 1 : k]; // an odd tail repeats a
        const Double2 t0 = Double2::pair(a.t0, b.t0), t1 = Double2::pair(a.t1, b.t1),
                      tc = Double2::pair(a.tc, b.tc), h2 = Double2::pair(a.h2, b.h2);
        const Double2 invR2 = Double2::pair(L.invSupport2[a.slot], L.invSupport2[b.slot]);
        const Double2 strength =
            Double2::pair(double(L.strength[a.slot]), double(L.strength[b.slot]));
        const Double2 c2 = Double2::pair(L.core2[a.slot], L.core2[b.slot]);
        const Double2 e = min(max(tc, t0), min(t1, tsv)) - tc;
        const Double2 u = max(one - (e * e + h2) * invR2, zero);
        const Double2 reach = strength * u * u;
        // kernelTerms(t1 > ts ? strength : 0, ts - tc, h2, invR2); 0 - invR2 is -invR2 exactly.
        const Double2 s = select(t1 > tsv, strength, zero), ek = tsv - tc;
        const Double2 al = one - (ek * ek + h2) * invR2, be = minusTwo * ek * invR2,
                      ga = zero - invR2;
        const Double2 k0 = s * al * al, k1 = s * two * al * be, k2 = s * (be * be + two * al * ga),
                      k3 = s * two * be * ga, k4 = s * ga * ga;
        const Double2 event = select(t1 <= tsv, t1, t0);
        const Double2 tCore = max(tc - sqrt(max(c2 - h2, zero)), zero);
        // min(bound, inf) is bound: the same as leaving bound alone where no core is entered.
        const Double2 core = select(h2 < c2, tCore + pad * (tCore + radius), inf);
        double v[9][2];
        reach.store(v[0]);
        k0.store(v[1]);
        k1.store(v[2]);
        k2.store(v[3]);
        k3.store(v[4]);
        k4.store(v[5]);
        event.store(v[6]);
        core.store(v[7]);
        const unsigned lanes = k + 1 < end ? 2 : 1;
        for (unsigned l = 0; l < lanes; ++l) {
            reachSum += v[0][l];
            addTerms(P, {v[1][l], v[2][l], v[3][l], v[4][l], v[5][l]});
            lastEvent = std::max(lastEvent, v[6][l]);
            bound = std::min(bound, v[7][l]);
        }
    }
    out = {reachSum, lastEvent, P};
}

// K10_SWEEP_SCALAR=1 selects the plain loops the packed ones replaced (same bits), so
// k10-bench-render can compare them in one build.
inline bool scalarSweepPath() {
    static const bool scalar = [] {
        const char* v = std::getenv("K10_SWEEP_SCALAR");
        return v != nullptr && v[0] == '1';
    }();
    return scalar;
}

// Closest approach of the ray to a centre: (ox, oy, oz) is the centre minus the ray origin; tc
// is the distance along the ray, h2 the squared distance from the centre. Every path computes it
// with these same operations, so beam and single rays see bit-identical intervals.
inline void closestApproach(double ox, double oy, double oz, const Vec3& d, double& tc,
                            double& h2) {
    tc = ox * d.x + oy * d.y + oz * d.z;
    const double px = ox - tc * d.x, py = oy - tc * d.y, pz = oz - tc * d.z;
    h2 = px * px + py * py + pz * pz;
}

// Records the support of ball `i` (crossed by the ray: h2 < R_i^2) unless it lies behind the
// origin or starts behind a core already entered, and lowers the bound when the ray enters the
// ball's core.
// `half` is the half chord sqrt(R_i^2 - h2).
inline bool acceptSupport(const PreparedLevel& L, uint32_t i, double tc, double h2, double half,
                          Scratch& S, double& bound) {
    const double t1 = tc + half;
    if (t1 <= 0)
        return false;
    const double t0 = std::max(tc - half, 0.0);
    if (t0 >= bound)
        return false; // cannot shape the first hit
    S.ivals.push({t0, t1, tc, h2, i});
    const double c2 = L.core2[i];
    if (h2 < c2) {
        const double tCore = std::max(tc - std::sqrt(c2 - h2), 0.0);
        // Padded so rounding in the core radius never cuts the true root off.
        const double padded = tCore + 1e-9 * (tCore + L.sceneRadius);
        if (padded < bound)
            bound = padded;
    }
    return true;
}

// Gathers the supports the ray crosses before the hit bound. The kernels are non-negative, so
// once the ray enters the core of one ball (where that kernel alone reaches eps) the surface is
// met at or before that entry: `bound` shrinks as cores are found, and the ordered stack walk
// (near child first) prunes every node that starts beyond it.
void gatherSupports(const PreparedLevel& L, const RaySetup& rs, const Vec3& o, const Vec3& d,
                    Scratch& S, double& bound) {
    walkBvhNearFirst(
        L.bvh, rs.org, rs.invDir, [&] { return bound; },
        [&](uint32_t i) {
            double tc, h2;
            closestApproach(double(L.cx[i]) - o.x, double(L.cy[i]) - o.y, double(L.cz[i]) - o.z, d,
                            tc, h2);
            if (h2 < L.support2[i]) {
                S.reserve(S.ivals.size() + 1);
                acceptSupport(L, i, tc, h2, std::sqrt(L.support2[i] - h2), S, bound);
            }
        });
}

// The first root of f - eps along the ray, sweeping the supports' entries and exits in order.
// `src` feeds supports in nondecreasing order of a lower bound of their entry (key); a span is
// solved once every support that can start inside it is known, so the scan stops soon after
// the hit. Spans are cut at the core bound, where f >= eps is certain. The events up to the
// hit, hence the result, depend only on the set of supports, not on how they were fed.
// Where the sweep starts: an event t (or 0) with S.active already holding the kernels active
// just after it, and the running sum P of their quartics expanded around `ref` (skipAhead);
// from 0 with nothing active otherwise.
struct SweepStart {
    double t = 0;
    Quartic P;
    double ref = 0;
};

template <class Source>
RayHit solveBlend(const PreparedLevel& L, Scratch& S, const Vec3& o, const Vec3& d, Source& src,
                  double bound, const SweepStart& start = {}) {
    RayHit hit;
    const double eps = L.kernel.threshold;
    const double tol = 1e-7 * L.sceneRadius;
    // Running sum of the active kernels' quartics, expanded around `ref`: entries and exits
    // update it in O(1), so most spans are rejected without touching every active kernel. It
    // only rejects (with a margin for its rounding); candidate spans are recomputed exactly.
    Quartic P = start.P;
    double ref = start.ref, tcur = start.t;
    const double margin = 1e-9 * (1.0 + eps);
    for (;;) {
        double nextEntry, nextExit;
        for (;;) {
            nextEntry = S.pendingHead < S.pending.size() ? S.pending[S.pendingHead].t : kInf;
            nextExit = S.active.empty() ? kInf : S.active[S.nextExit].t;
            if (!src.more() || src.key() >= std::min(std::min(nextEntry, nextExit), bound))
                break;
            src.take(S, bound);
        }
        const double tEvent = std::min(nextEntry, nextExit);
        const double spanEnd = std::min(tEvent, bound);
        if (S.deferUntil < kInf && spanEnd >= S.deferUntil) {
            // Past the hint: the deferred supports may start before the next event.
            src.takeFirstDeferred(S, bound);
            continue;
        }
        if (!S.active.empty() && spanEnd > tcur) {
            if (ref != tcur) {
                shiftQuartic(P, tcur - ref);
                ref = tcur;
            }
            if (bernsteinMax(P, eps, spanEnd - tcur) >= -margin) {
                // Exact coefficients from the kernels active on [tcur, spanEnd].
                const size_t n = S.active.size();
                const int* exponent = L.coefficientExponent;
                FixedSum s0(fixedPointScale(exponent[0], n)), s1(fixedPointScale(exponent[1], n)),
                    s2(fixedPointScale(exponent[2], n)), s3(fixedPointScale(exponent[3], n)),
                    s4(fixedPointScale(exponent[4], n));
                if (n >= kPackedFrom && packedKernelSums()) {
                    const double scale[5] = {s0.scale(), s1.scale(), s2.scale(), s3.scale(),
                                             s4.scale()};
                    uint64_t sums[5] = {0, 0, 0, 0, 0};
                    addQuarticSums(L, S.active.begin(), n, S.ivals.begin(), tcur, scale, sums);
                    s0.addFixed(sums[0]);
                    s1.addFixed(sums[1]);
                    s2.addFixed(sums[2]);
                    s3.addFixed(sums[3]);
                    s4.addFixed(sums[4]);
                } else
                    for (const Event& ev : S.active) {
                        const Interval& a = S.ivals[ev.index];
                        const KernelTerms k = kernelTerms(double(L.strength[a.slot]), tcur - a.tc,
                                                          a.h2, L.invSupport2[a.slot]);
                        s0.add(k.t0);
                        s1.add(k.t1);
                        s2.add(k.t2);
                        s3.add(k.t3);
                        s4.add(k.t4);
                    }
                double c[5] = {s0.value() - eps, s1.value(), s2.value(), s3.value(), s4.value()};
                double tau;
                if (firstQuarticRoot(c, spanEnd - tcur, tol, tau)) {
                    hit.hit = true;
                    hit.t = tcur + tau;
                    hit.normal = blendNormal(L, S, o + d * hit.t, d);
                    return hit;
                }
            }
        }
        if (bound <= tEvent) {
            if (bound < kInf) {
                // A core was entered, so f reaches eps there even if rounding hid the crossing.
                hit.hit = true;
                hit.t = bound;
                hit.normal = blendNormal(L, S, o + d * hit.t, d);
            }
            return hit;
        }
        tcur = tEvent;
        if (nextExit <= nextEntry) {
            addKernel(P, L, S.ivals[S.active[S.nextExit].index], ref, -1.0);
            removeNextExit(S);
            if (S.active.empty()) { // drop the accumulated rounding
                P = Quartic{};
            }
        } else {
            const Event e = S.pending[S.pendingHead++];
            const Interval& a = S.ivals[e.index];
            addKernel(P, L, a, ref, 1.0);
            insertActive(S, {a.t1, e.index, e.slot});
        }
    }
}

// Feeds nothing: every support is already pending (single rays gather them up front).
struct NoSource {
    bool more() const { return false; }
    double key() const { return kInf; }
    void take(Scratch&, double&) {}
    void takeDeferred(Scratch&, double&) {}
    void takeFirstDeferred(Scratch&, double&) {}
};

// closestApproach for the kBeamPad candidates from j, with the same operations in the same
// order (hence the same bits) two lanes at a time; returns the mask of the lanes the ray
// crosses (h2 < r2). Visiting only those costs a block one hard-to-predict branch (the end of
// the visit) instead of one per lane.
inline unsigned closestApproachBlock(const BeamCandidates& B, size_t j, const Vec3& d, double* tc,
                                     double* h2) {
    static_assert(kBeamPad == 4);
    const Double2 dx = Double2::splat(d.x), dy = Double2::splat(d.y), dz = Double2::splat(d.z);
    unsigned mask = 0;
    for (size_t k = 0; k < kBeamPad; k += 2) {
        const Double2 ox = Double2::load(B.ox.data() + j + k);
        const Double2 oy = Double2::load(B.oy.data() + j + k);
        const Double2 oz = Double2::load(B.oz.data() + j + k);
        const Double2 t = ox * dx + oy * dy + oz * dz;
        const Double2 px = ox - t * dx, py = oy - t * dy, pz = oz - t * dz;
        const Double2 q = px * px + py * py + pz * pz;
        t.store(tc + k);
        q.store(h2 + k);
        mask |= laneBits(q < Double2::load(B.r2.data() + j + k)) << k;
    }
    return mask;
}

// Feeds a beam's candidates in key order, testing each against the ray.
struct BeamSource {
    const PreparedLevel& L;
    const BeamCandidates& B;
    const Vec3& d;
    size_t j = 0;
    bool more() const { return j < B.size(); }
    double key() const { return B.key[j]; }
    // Takes a block of candidates at once: the crossing tests run without branches, and a few
    // candidates taken past the key limit change nothing (they start after the point the sweep
    // needed, and the sweep is a function of the set of supports).
    void take(Scratch& S, double& bound) {
        // The arrays are padded to whole blocks with entries no ray crosses.
        constexpr size_t kBlock = kBeamPad;
        double tc[kBlock], h2[kBlock];
        unsigned crossed = closestApproachBlock(B, j, d, tc, h2);
        while (crossed != 0) {
            const unsigned k = unsigned(__builtin_ctz(crossed));
            crossed &= crossed - 1;
            ++tlsBeamStats.crossed;
            const uint32_t slot = B.slot[j + k];
            const double half = std::sqrt(L.support2[slot] - h2[k]);
            if (tc[k] - half >= S.deferUntil) { // the entry, as acceptSupport computes it
                S.deferred.push({tc[k], h2[k], half, slot});
                continue;
            }
            accept(S, slot, tc[k], h2[k], half, bound);
        }
        j += std::min(kBlock, B.size() - j);
    }
    void accept(Scratch& S, uint32_t slot, double tc, double h2, double half, double& bound) {
        if (acceptSupport(L, slot, tc, h2, half, S, bound)) {
            const Interval& a = S.ivals.back();
            insertPending(S, {a.t0, uint32_t(S.ivals.size() - 1), a.slot});
        }
    }
    void takeDeferred(Scratch& S, double& bound) {
        S.deferUntil = kInf;
        for (const Scratch::Deferred& e : S.deferred)
            accept(S, e.slot, e.tc, e.h2, e.half, bound);
        S.deferred.clear();
    }
    // The sweep got past the deferral limit, usually just past the hint: take in only the
    // deferred support that starts first, and move the limit to the next one. (Taking them
    // all in, about twenty, on one ray in eight was a twentieth of a frame.) After a few, the
    // rest are taken in at once, so a bad hint costs no more than a sweep without one.
    void takeFirstDeferred(Scratch& S, double& bound) {
        constexpr int kOneByOne = 4;
        if (S.deferred.empty() || ++S.deferredTakes > kOneByOne) {
            takeDeferred(S, bound);
            return;
        }
        size_t first = 0;
        for (size_t k = 1; k < S.deferred.size(); ++k)
            first = entryOf(S.deferred[k]) < entryOf(S.deferred[first]) ? k : first;
        const Scratch::Deferred e = S.deferred[first];
        S.deferred[first] = S.deferred.back();
        S.deferred.resize(S.deferred.size() - 1);
        double next = kInf;
        for (const Scratch::Deferred& r : S.deferred)
            next = std::min(next, entryOf(r));
        S.deferUntil = next;
        accept(S, e.slot, e.tc, e.h2, e.half, bound);
    }
    static double entryOf(const Scratch::Deferred& e) { return e.tc - e.half; }

    // For a ray whose hit is likely a little beyond `ts` (the predicted depth, a bit nearer):
    // takes every candidate keyed before ts in one pass, without sorting them or
    // sweeping, and sums each crossed support's largest kernel value on [0, ts]. If that sum
    // stays below eps, no point before ts reaches it, so the sweep may start at the last event
    // before ts with the kernels active there: the same state, hence the same spans and bits,
    // as sweeping from 0. Returns false when this cannot be shown; the supports taken are then
    // pending in order, ready for a sweep from 0.
    bool skipAhead(Scratch& S, double ts, double& bound, SweepStart& start) {
        const double eps = L.kernel.threshold;
        const size_t firstEarly = S.ivals.size();
        const BeamLanes lanes{B.ox.data(),  B.oy.data(),   B.oz.data(), B.r2.data(),
                              B.key.data(), B.slot.data(), B.size()};
        const double dir[3] = {d.x, d.y, d.z};
        // Supports surely starting beyond deferUntil are set aside by the scan itself.
        const size_t firstFar = S.deferred.size();
        const ScanCounts n = scanBeforeDepth(
            lanes, j, dir, ts, std::max(S.deferUntil, ts),
            {S.ivals.begin() + firstEarly, S.spillLate.begin(), S.deferred.begin() + firstFar});
        S.deferred.resize(firstFar + n.far);
        tlsBeamStats.crossed += n.early + n.late + n.far;
        j = n.next;
        const size_t early = firstEarly + n.early;
        S.ivals.resize(early);
        // What the early supports tell (EarlySummary); bound shrinks by the cores entered.
        EarlySummary sum;
        if (early - firstEarly >= kPackedFrom && packedEarlySums()) {
            EarlySums packed;
            packed.bound = bound;
            summariseEarlyPacked(L, S.ivals.begin() + firstEarly, early - firstEarly, ts, packed);
            bound = packed.bound;
            const double* q = packed.quartic;
            sum = {packed.reachSum, packed.lastEvent, Quartic{q[0], q[1], q[2], q[3], q[4]}};
        } else if (scalarSweepPath())
            summariseEarlyScalar(L, S, firstEarly, early, ts, sum, bound);
        else
            summariseEarlyPairs(L, S, firstEarly, early, ts, sum, bound);
        const double reachSum = sum.reachSum, lastEvent = sum.lastEvent;
        const Quartic& P = sum.P;
        // The other supports starting at or beyond ts: pending in entry order.
        for (size_t k = 0; k < n.late; ++k) {
            const Scratch::Deferred& e = S.spillLate[k];
            accept(S, e.slot, e.tc, e.h2, e.half, bound);
        }
        if (bound > ts && reachSum < eps - 1e-9 * (1.0 + eps)) {
            for (size_t k = firstEarly; k < early; ++k) {
                const Interval& a = S.ivals[k];
                if (a.t1 > ts)
                    S.active.push({a.t1, uint32_t(k), a.slot});
            }
            findNextExit(S);
            start = {lastEvent, P, ts};
            return true;
        }
        // Not shown: queue the early supports before the later ones (all start beyond ts).
        S.spill.clear();
        for (size_t k = firstEarly; k < early; ++k)
            S.spill.push({S.ivals[k].t0, uint32_t(k), S.ivals[k].slot});
        std::sort(S.spill.begin(), S.spill.end(), eventBefore);
        for (size_t k = S.pendingHead; k < S.pending.size(); ++k)
            S.spill.push(S.pending[k]);
        S.pending.clear();
        S.pendingHead = 0;
        for (const Event& e : S.spill)
            S.pending.push(e);
        start = SweepStart{};
        return false;
    }
};

RayHit traceBlend(const PreparedLevel& L, const Vec3& o, const Vec3& d) {
    if (L.bvh.nodes.empty())
        return RayHit{};
    const RaySetup rs = setupRay(o, d);
    Scratch& S = tlsScratch;
    S.reset();
    double bound = kInf;
    gatherSupports(L, rs, o, d, S, bound);
    for (uint32_t k = 0; k < uint32_t(S.ivals.size()); ++k)
        if (S.ivals[k].t0 < bound)
            S.pending.push({S.ivals[k].t0, k, S.ivals[k].slot});
    std::sort(S.pending.begin(), S.pending.end(), eventBefore);
    NoSource none;
    return solveBlend(L, S, o, d, none, bound);
}

RayHit traceBlendBeam(const PreparedLevel& L, const BeamCandidates& B, const Vec3& d,
                      double nearbyDepth) {
    Scratch& S = tlsScratch;
    S.reset();
    S.reserve(B.ox.size()); // padded: skipAhead writes every lane before counting it
    BeamSource src{L, B, d};
    double bound = kInf;
    SweepStart start;
    if (nearbyDepth < kInf) {
        // Supports that surely start a little beyond the predicted depth are set aside, and the
        // sweep tries to start a little before it (kDeferSlack, kSkipSlack).
        S.deferUntil = nearbyDepth + kDeferSlack * L.sceneRadius;
        const double ts = nearbyDepth - kSkipSlack * L.sceneRadius;
        if (ts > 0) {
            ++tlsSkipStats.tried;
            tlsSkipStats.shown += src.skipAhead(S, ts, bound, start);
        }
    }
    const RayHit hit = solveBlend(L, S, B.eye, d, src, bound, start);
    BeamRayStats& st = tlsBeamStats;
    ++st.rays;
    st.scanned += std::min(src.j, B.size()); // the packed scan may stop inside the padding
    st.hits += hit.hit;
    st.activeAtHits += hit.hit ? S.active.size() : 0;
    return hit;
}

// Closest ball entry met so far along a union ray. Equal distances go to the lower slot, so the
// answer does not depend on the order the balls were met in.
struct UnionBest {
    double t = kInf;
    uint32_t slot = 0;
    bool inside = false;
};

inline void considerBall(const PreparedLevel& L, uint32_t i, double ox, double oy, double oz,
                         const Vec3& d, UnionBest& u) {
    const double tc = ox * d.x + oy * d.y + oz * d.z;
    const double px = ox - tc * d.x, py = oy - tc * d.y, pz = oz - tc * d.z;
    const double h2 = px * px + py * py + pz * pz;
    const double r2 = L.radius2[i];
    if (h2 >= r2)
        return;
    const double half = std::sqrt(r2 - h2);
    if (tc + half < 0)
        return;
    double t = tc - half;
    bool in = false;
    if (t < 0) {
        t = 0;
        in = true;
    }
    if (t < u.t || (t == u.t && i < u.slot)) {
        u.t = t;
        u.slot = i;
        u.inside = in;
    }
}

RayHit finishUnion(const PreparedLevel& L, const UnionBest& u, const Vec3& o, const Vec3& d) {
    RayHit hit;
    if (u.t == kInf)
        return hit;
    hit.hit = true;
    hit.t = u.t;
    if (u.inside) {
        hit.normal = -d;
    } else {
        const Vec3 p = o + d * u.t;
        hit.normal = normalize(Vec3{p.x - L.cx[u.slot], p.y - L.cy[u.slot], p.z - L.cz[u.slot]});
    }
    return hit;
}

RayHit traceUnion(const PreparedLevel& L, const Vec3& o, const Vec3& d) {
    if (L.bvh.nodes.empty())
        return RayHit{};
    const RaySetup rs = setupRay(o, d);
    UnionBest u;
    walkBvhNearFirst(
        L.bvh, rs.org, rs.invDir, [&] { return u.t; },
        [&](uint32_t i) {
            considerBall(L, i, double(L.cx[i]) - o.x, double(L.cy[i]) - o.y, double(L.cz[i]) - o.z,
                         d, u);
        });
    return finishUnion(L, u, o, d);
}

RayHit traceUnionBeam(const PreparedLevel& L, const BeamCandidates& B, const Vec3& d) {
    UnionBest u;
    const size_t m = B.size();
    // Keys are lower bounds of the entry distance: once one passes the best entry, so do all
    // the rest. (A ball holding the eye has a negative key and is always considered.)
    for (size_t j = 0; j < m && B.key[j] <= u.t; ++j)
        considerBall(L, B.slot[j], B.ox[j], B.oy[j], B.oz[j], d, u);
    return finishUnion(L, u, B.eye, d);
}

} // namespace

std::shared_ptr<const PreparedLevel> prepareBalls(const BallSet& balls, const BlendKernel& kernel,
                                                  const GridGeometry& grid, int level) {
    auto L = std::make_shared<PreparedLevel>();
    L->level = level;
    L->grid = grid;
    L->kernel = kernel;
    const double lenDiag = grid.diagonal();
    L->sceneRadius = lenDiag > 0 ? 0.5 * lenDiag : 1.0;
    const size_t n = balls.size();
    std::vector<float> bx, by, bz, br;
    std::vector<uint32_t> src;
    bx.reserve(n);
    by.reserve(n);
    bz.reserve(n);
    br.reserve(n);
    src.reserve(n);
    const float k = float(kernel.radiusFactor);
    for (size_t i = 0; i < n; ++i) {
        const float r = balls.radius[i];
        if (!(r > 0))
            continue; // a degenerate ball contributes nothing in either mode
        bx.push_back(balls.x[i]);
        by.push_back(balls.y[i]);
        bz.push_back(balls.z[i]);
        br.push_back(std::max(r, k * r));
        src.push_back(uint32_t(i));
    }
    L->bvh = buildBallBvh(bx.data(), by.data(), bz.data(), br.data(), bx.size(), 8);
    K10_CHECK(L->bvh.depth < kBvhStackSize - 1, "BVH of {} balls is {} levels deep", bx.size(),
              L->bvh.depth);
    const size_t m = bx.size();
    L->cx.resize(m);
    L->cy.resize(m);
    L->cz.resize(m);
    L->support2.resize(m);
    L->radius2.resize(m);
    L->strength.resize(m);
    L->invSupport2.resize(m);
    L->core2.resize(m);
    L->supportRadius.resize(m);
    L->ballRadius.resize(m);
    for (size_t slot = 0; slot < m; ++slot) {
        const uint32_t j = L->bvh.order[slot];
        const uint32_t i = src[j];
        L->cx[slot] = bx[j];
        L->cy[slot] = by[j];
        L->cz[slot] = bz[j];
        const double r = balls.radius[i], R = kernel.radiusFactor * r;
        L->support2[slot] = R * R;
        L->supportRadius[slot] = R;
        L->ballRadius[slot] = r;
        L->radius2[slot] = r * r;
        L->strength[slot] = balls.strength.size() == n ? balls.strength[i] : 1.0f;
        L->invSupport2[slot] = 1.0 / L->support2[slot];
        const double iso = isolatedBlobRadius(R, L->strength[slot], kernel.threshold);
        L->core2[slot] = iso * iso;
    }
    // Bounds of one kernel's terms where it is active (|t - tc|, sqrt(h2) <= R): s/R^k times
    // at most 6 for the coefficient of t^k, 4 s/R for a gradient component.
    double coefficientBound[5] = {0, 0, 0, 0, 0}, gradientBound = 0;
    for (size_t slot = 0; slot < m; ++slot) {
        const double s = std::fabs(double(L->strength[slot])), invR = 1.0 / L->supportRadius[slot];
        double p = 6.0 * s;
        for (int k = 0; k < 5; ++k, p *= invR)
            coefficientBound[k] = std::max(coefficientBound[k], p);
        gradientBound = std::max(gradientBound, 4.0 * s * invR);
    }
    for (int k = 0; k < 5; ++k)
        L->coefficientExponent[k] = fixedPointExponent(coefficientBound[k]);
    L->gradientExponent = fixedPointExponent(gradientBound);
    return L;
}

SkipAheadStats skipAheadStats() {
    return tlsSkipStats;
}

BeamRayStats beamRayStats() {
    return tlsBeamStats;
}

RayHit traceRay(const PreparedLevel& level, RenderMode mode, const Vec3& origin, const Vec3& dir) {
    return mode == RenderMode::Union ? traceUnion(level, origin, dir)
                                     : traceBlend(level, origin, dir);
}

RayHit traceBeamRay(const PreparedLevel& level, RenderMode mode, const BeamCandidates& beam,
                    const Vec3& dir, double depthHint) {
    return mode == RenderMode::Union ? traceUnionBeam(level, beam, dir)
                                     : traceBlendBeam(level, beam, dir, depthHint);
}

} // namespace k10
