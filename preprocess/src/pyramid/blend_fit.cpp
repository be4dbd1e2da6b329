#include "k10/preprocess/pyramid/blend_fit.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "k10/preprocess/voxel/ball_slabs.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"

namespace k10 {
namespace {

constexpr double kEpsLo = 0.05, kEpsHi = 0.95;
constexpr int kBins = 4096;

// Weighted histograms of a field over object and background samples; bin b holds values in
// [lo + b w, lo + (b+1) w), bin kBins holds values >= hi, values below lo are dropped (they are
// outside the surface for every candidate threshold).
struct ThresholdHistogram {
    std::vector<double> obj = std::vector<double>(kBins + 1, 0.0),
                        bg = std::vector<double>(kBins + 1, 0.0);
    double objTotal = 0;
    void add(float f, bool isObject, double weight) {
        objTotal += isObject ? weight : 0.0;
        if (f < kEpsLo)
            return;
        const int bin = std::min(kBins, int((f - kEpsLo) / ((kEpsHi - kEpsLo) / kBins)));
        (isObject ? obj : bg)[size_t(bin)] += weight;
    }
    void merge(const ThresholdHistogram& o) {
        for (int t = 0; t <= kBins; ++t) {
            obj[size_t(t)] += o.obj[size_t(t)];
            bg[size_t(t)] += o.bg[size_t(t)];
        }
        objTotal += o.objTotal;
    }
    // Sweep eps = lo + b w from the top: TP, FP = (weighted) samples with field >= eps.
    double best(double* eps) const {
        const double w = (kEpsHi - kEpsLo) / kBins;
        double tp = 0, fp = 0, bestIou = -1, bestEps = 0.5;
        for (int b = kBins; b >= 0; --b) {
            tp += obj[size_t(b)];
            fp += bg[size_t(b)];
            const double iou = objTotal + fp > 0 ? tp / (objTotal + fp) : 0.0;
            if (iou > bestIou) {
                bestIou = iou;
                bestEps = kEpsLo + b * w;
            }
        }
        if (eps)
            *eps = bestEps;
        return std::max(0.0, bestIou);
    }
};

// The voxels the fit looks at. Grids up to kExactVoxels: all of them (the fit is exact). Larger
// grids are sampled on every kRowStride-th row in y and z only (a ball then visits a quarter of
// its rows), weighted accordingly.
// Larger grids: every boundary voxel (a 6-neighbour has the other label), where the choice of
// (k, eps) decides most, plus a regular lattice of stride
// kStride elsewhere weighted kStride^3 — an unbiased estimate of the far counts, which barely
// depend on (k, eps). Samples are stored per grid row (CSR) so a ball visits only its rows.
constexpr size_t kExactVoxels = size_t(1) << 22;
constexpr int64_t kStride = 3;
constexpr int64_t kRowStride = 2;

struct FitSamples {
    std::vector<uint32_t> rowStart; // per row (j + ny k): first sample
    std::vector<int32_t> i;         // x index of each sample, increasing within a row
    std::vector<float> x;           // its physical x coordinate
    std::vector<float> weight;
    std::vector<uint8_t> isObject;
    int64_t rowStride = 1; // rows with j and k multiples of it hold samples
};

FitSamples chooseSamples(const BinaryVolume& object) {
    const GridGeometry& g = object.grid;
    const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    const bool exact = g.voxelCount() <= kExactVoxels;
    std::vector<uint8_t> band;
    if (!exact) {
        band.assign(g.voxelCount(), 0);
        parallelFor(size_t(nz), [&](size_t k0, size_t k1) {
            for (int64_t k = int64_t(k0); k < int64_t(k1); ++k)
                for (int64_t j = 0; j < ny; ++j)
                    for (int64_t i = 0; i < nx; ++i) {
                        const uint8_t c = object.inside[g.index(i, j, k)];
                        bool edge = false;
                        if (i > 0)
                            edge |= object.inside[g.index(i - 1, j, k)] != c;
                        if (i + 1 < nx)
                            edge |= object.inside[g.index(i + 1, j, k)] != c;
                        if (j > 0)
                            edge |= object.inside[g.index(i, j - 1, k)] != c;
                        if (j + 1 < ny)
                            edge |= object.inside[g.index(i, j + 1, k)] != c;
                        if (k > 0)
                            edge |= object.inside[g.index(i, j, k - 1)] != c;
                        if (k + 1 < nz)
                            edge |= object.inside[g.index(i, j, k + 1)] != c;
                        band[g.index(i, j, k)] = edge;
                    }
        });
    }
    FitSamples s;
    const size_t rows = size_t(ny * nz);
    s.rowStart.assign(rows + 1, 0);
    s.rowStride = exact ? 1 : kRowStride;
    const int64_t rs = s.rowStride, latticeRows = rs * kStride;
    const float near = float(rs * rs), far = float(kStride * latticeRows * latticeRows);
    for (int64_t k = 0; k < nz; ++k)
        for (int64_t j = 0; j < ny; ++j) {
            if (j % rs == 0 && k % rs == 0) {
                const bool lattice = j % latticeRows == 0 && k % latticeRows == 0;
                for (int64_t i = 0; i < nx; ++i) {
                    const size_t v = g.index(i, j, k);
                    float w = near;
                    if (!exact && !band[v]) {
                        if (!lattice || i % kStride != 0)
                            continue;
                        w = far;
                    }
                    s.i.push_back(int32_t(i));
                    s.x.push_back(float(g.origin[0] + double(i) * g.spacing[0]));
                    s.weight.push_back(w);
                    s.isObject.push_back(object.inside[v]);
                }
            }
            s.rowStart[size_t(j + ny * k) + 1] = uint32_t(s.i.size());
        }
    return s;
}

// Blend field with radius factor k at every sample, threaded over z-slabs (each ball is splat
// by the slabs its support crosses, into the rows of its support box only).
void sampleField(const GridGeometry& g, const FitSamples& s, const BallSet& balls, double k,
                 std::vector<float>& field) {
    field.assign(s.i.size(), 0.0f);
    const int64_t ny = g.dims[1], nz = g.dims[2];
    constexpr int64_t slab = 4;
    const int64_t slabs = (nz + slab - 1) / slab;
    const std::vector<std::vector<uint32_t>> bySlab = ballsBySlab(g, balls, k, slab);
    parallelFor(size_t(slabs), [&](size_t begin, size_t end) {
        for (size_t sl = begin; sl < end; ++sl) {
            const int64_t kLo = int64_t(sl) * slab, kHi = std::min<int64_t>(nz, kLo + slab);
            for (uint32_t b : bySlab[sl]) {
                const double R = k * double(balls.radius[b]);
                const double R2 = R * R;
                const float inv = float(1.0 / R2),
                            str = balls.strength.empty() ? 1.0f : balls.strength[b];
                const float cx = balls.x[b];
                const double gy = (balls.y[b] - g.origin[1]) / g.spacing[1],
                             gz = (balls.z[b] - g.origin[2]) / g.spacing[2];
                const double gx = (balls.x[b] - g.origin[0]) / g.spacing[0];
                const int64_t k0 =
                    std::max<int64_t>(kLo, int64_t(std::ceil(gz - R / g.spacing[2])));
                const int64_t k1 =
                    std::min<int64_t>(kHi - 1, int64_t(std::floor(gz + R / g.spacing[2])));
                const int64_t rs = s.rowStride;
                for (int64_t kk = (k0 + rs - 1) / rs * rs; kk <= k1; kk += rs) {
                    const double dz = (double(kk) - gz) * g.spacing[2];
                    const double remZ = R2 - dz * dz;
                    if (remZ <= 0)
                        continue;
                    const double ry = std::sqrt(remZ) / g.spacing[1];
                    const int64_t j0 = std::max<int64_t>(0, int64_t(std::ceil(gy - ry)));
                    const int64_t j1 = std::min<int64_t>(ny - 1, int64_t(std::floor(gy + ry)));
                    for (int64_t j = (j0 + rs - 1) / rs * rs; j <= j1; j += rs) {
                        const double dy = (double(j) - gy) * g.spacing[1];
                        const double remY = remZ - dy * dy;
                        if (remY <= 0)
                            continue;
                        const size_t row = size_t(j + ny * kk);
                        uint32_t a = s.rowStart[row], e = s.rowStart[row + 1];
                        if (a == e)
                            continue;
                        const double rx = std::sqrt(remY) / g.spacing[0];
                        const int32_t i0 = int32_t(std::ceil(gx - rx)),
                                      i1 = int32_t(std::floor(gx + rx));
                        a = uint32_t(std::lower_bound(s.i.begin() + a, s.i.begin() + e, i0) -
                                     s.i.begin());
                        e = uint32_t(std::upper_bound(s.i.begin() + a, s.i.begin() + e, i1) -
                                     s.i.begin());
                        const float dyz = float(dy * dy + dz * dz);
                        // Branch-free over the span so the loop vectorises.
                        for (uint32_t t = a; t < e; ++t) {
                            const float dx = s.x[t] - cx;
                            const float u = std::max(0.0f, 1.0f - (dx * dx + dyz) * inv);
                            field[t] += str * u * u;
                        }
                    }
                }
            }
        }
    });
}

double bestSampledThreshold(const FitSamples& s, const std::vector<float>& field, double* eps) {
    ThresholdHistogram total;
    std::mutex m;
    parallelFor(
        field.size(),
        [&](size_t b, size_t e) {
            ThresholdHistogram h;
            for (size_t t = b; t < e; ++t)
                h.add(field[t], s.isObject[t], s.weight[t]);
            std::lock_guard lock(m);
            total.merge(h);
        },
        1 << 20);
    return total.best(eps);
}

} // namespace

struct BlendSampler::Samples {
    FitSamples s;
};

BlendSampler::BlendSampler(const BinaryVolume& object)
    : object_(object), samples_(new Samples{chooseSamples(object)}) {}

BlendSampler::~BlendSampler() {
    delete samples_;
}

BlendSampler::Curve BlendSampler::sample(const BallSet& balls, double k) const {
    std::vector<float> field;
    sampleField(object_.grid, samples_->s, balls, k, field);
    ThresholdHistogram total;
    std::mutex m;
    parallelFor(
        field.size(),
        [&](size_t b, size_t e) {
            ThresholdHistogram h;
            for (size_t t = b; t < e; ++t)
                h.add(field[t], samples_->s.isObject[t], samples_->s.weight[t]);
            std::lock_guard lock(m);
            total.merge(h);
        },
        1 << 20);
    // Merge order varies with the threads, but the weights are small integers held exactly in
    // double: the sums do not depend on it.
    Curve c;
    c.objTotal = total.objTotal;
    c.bestIou = total.best(&c.bestEps);
    c.tp.assign(kBins + 2, 0.0);
    c.fp.assign(kBins + 2, 0.0);
    for (int b = kBins; b >= 0; --b) {
        c.tp[size_t(b)] = c.tp[size_t(b) + 1] + total.obj[size_t(b)];
        c.fp[size_t(b)] = c.fp[size_t(b) + 1] + total.bg[size_t(b)];
    }
    return c;
}

double BlendSampler::Curve::iouAt(double eps) const {
    const double w = (kEpsHi - kEpsLo) / kBins;
    const int b = std::clamp(int(std::lround((eps - kEpsLo) / w)), 0, kBins);
    const double u = objTotal + fp[size_t(b)];
    return u > 0 ? tp[size_t(b)] / u : 0.0;
}

double bestThreshold(const BinaryVolume& object, const std::vector<float>& field, double* eps) {
    ThresholdHistogram total;
    std::mutex m;
    parallelFor(
        field.size(),
        [&](size_t b, size_t e) {
            ThresholdHistogram h;
            for (size_t v = b; v < e; ++v)
                h.add(field[v], object.inside[v], 1.0);
            std::lock_guard lock(m);
            total.merge(h);
        },
        1 << 20);
    return total.best(eps);
}

BlendFit fitBlend(const BinaryVolume& object, const BallSet& balls, double kMin, double kMax) {
    BlendFit fit;
    Timer timer;
    const FitSamples fitSamples = chooseSamples(object);
    const double sampleMs = timer.elapsedMs();
    std::vector<float> field;
    auto evaluate = [&](double k, double* eps) {
        sampleField(object.grid, fitSamples, balls, k, field);
        ++fit.evaluations;
        return bestSampledThreshold(fitSamples, field, eps);
    };
    // Coarse scan, then golden section around the best sample.
    const int samples = 5;
    double bestK = kMin, bestIou = -1, bestEps = 0.5;
    for (int s = 0; s < samples; ++s) {
        const double k = kMin + (kMax - kMin) * s / (samples - 1);
        double e = 0;
        const double iou = evaluate(k, &e);
        if (iou > bestIou) {
            bestIou = iou;
            bestK = k;
            bestEps = e;
        }
    }
    const double step = (kMax - kMin) / (samples - 1);
    double a = std::max(kMin, bestK - step), b = std::min(kMax, bestK + step);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - phi * (b - a), d = a + phi * (b - a);
    double ec = 0, ed = 0;
    double fc = evaluate(c, &ec), fd = evaluate(d, &ed);
    for (int it = 0; it < 6; ++it) {
        if (fc >= fd) {
            b = d;
            d = c;
            fd = fc;
            ed = ec;
            c = b - phi * (b - a);
            fc = evaluate(c, &ec);
        } else {
            a = c;
            c = d;
            fc = fd;
            ec = ed;
            d = a + phi * (b - a);
            fd = evaluate(d, &ed);
        }
    }
    if (fc > bestIou) {
        bestIou = fc;
        bestK = c;
        bestEps = ec;
    }
    if (fd > bestIou) {
        bestIou = fd;
        bestK = d;
        bestEps = ed;
    }
    fit.kernel.radiusFactor = bestK;
    fit.kernel.threshold = bestEps;
    fit.kernel.fitted = true;
    fit.iou = bestIou;
    spdlog::debug(
        "blend fit: k = {:.4f}, eps = {:.4f}, IoU = {:.5f} ({} field evaluations on {} of "
        "{} voxels, samples chosen in {:.0f} ms, total {:.0f} ms)",
        bestK, bestEps, bestIou, fit.evaluations, fitSamples.i.size(), object.grid.voxelCount(),
        sampleMs, timer.elapsedMs());
    return fit;
}

} // namespace k10
