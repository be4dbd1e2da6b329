#include "k10/preprocess/blend_fit.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "k10/logging.hpp"
#include "k10/parallel_for.hpp"
#include "k10/preprocess/potential_grid.hpp"

namespace k10 {

double bestThreshold(const BinaryVolume& object, const std::vector<float>& field, double* eps) {
    constexpr double lo = 0.05, hi = 0.95;
    constexpr int bins = 4096;
    std::vector<int64_t> objHist(bins + 1, 0), bgHist(bins + 1, 0);
    int64_t objTotal = 0, objBelow = 0;
    std::mutex m;
    // Bin b holds values in [lo + b w, lo + (b+1) w); bin `bins` holds values >= hi.
    const double w = (hi - lo) / bins;
    parallelFor(
        field.size(),
        [&](size_t b, size_t e) {
            std::vector<int64_t> oh(bins + 1, 0), bh(bins + 1, 0);
            int64_t ot = 0, ob = 0;
            for (size_t v = b; v < e; ++v) {
                const double f = field[v];
                const bool obj = object.inside[v];
                ot += obj;
                if (f < lo) {
                    ob += obj;
                    continue;
                }
                const int bin = std::min(bins, int((f - lo) / w));
                (obj ? oh : bh)[size_t(bin)]++;
            }
            std::lock_guard lock(m);
            for (int t = 0; t <= bins; ++t) {
                objHist[size_t(t)] += oh[size_t(t)];
                bgHist[size_t(t)] += bh[size_t(t)];
            }
            objTotal += ot;
            objBelow += ob;
        },
        1 << 20);
    // Sweep eps = lo + b w from the top: TP, FP = voxels with field >= eps.
    int64_t tp = 0, fp = 0;
    double best = -1, bestEps = 0.5;
    for (int b = bins; b >= 0; --b) {
        tp += objHist[size_t(b)];
        fp += bgHist[size_t(b)];
        const double iou = double(tp) / double(objTotal + fp);
        if (iou > best) {
            best = iou;
            bestEps = lo + b * w;
        }
    }
    (void)objBelow;
    if (eps)
        *eps = bestEps;
    return std::max(0.0, best);
}

BlendFit fitBlend(const BinaryVolume& object, const BallSet& balls, double kMin, double kMax) {
    BlendFit fit;
    auto evaluate = [&](double k, double* eps) {
        PotentialGrid g(object, k, 0.5);
        g.build(balls);
        ++fit.evaluations;
        return bestThreshold(object, g.field(), eps);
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
    spdlog::debug("blend fit: k = {:.4f}, eps = {:.4f}, IoU = {:.5f} ({} field evaluations)", bestK,
                  bestEps, bestIou, fit.evaluations);
    return fit;
}

} // namespace k10
