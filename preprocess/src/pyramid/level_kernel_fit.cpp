#include "k10/preprocess/pyramid/level_kernel_fit.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <iterator>

#include "k10/preprocess/export/blend_field.hpp"
#include "k10/preprocess/pyramid/blend_fit.hpp"
#include "k10/preprocess/pyramid/level_error.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "k10/preprocess/pyramid/strength_fit.hpp"
#include "k10/preprocess/pyramid/surface_measures.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/timer.hpp"

namespace k10 {
namespace {

// Radius factors tried, as multiples of the model's k: from the near-union the IoU fit picks to
// a blend whose supports reach well past the balls (the smooth end).
constexpr double kFactors[] = {1.0, 1.1, 1.21};
// Thresholds tried per k, as multiples of the one that maximises the IoU at that k.
constexpr double kEpsFactors[] = {0.8, 1.0, 1.25};
// Radius factors tried with fitted per-ball strengths (absolute: the fit makes them independent
// of the near-union k); eps = (1 - 1/k^2)^2 so that a ball of strength 1 alone is its sphere.
constexpr double kWideFactors[] = {1.12, 1.17, 1.23, 1.3};
constexpr int kMaxVerified = 3;      // candidates checked on the full grid before giving up
constexpr int kMaxVerifiedToFix = 8; // the same for a level whose topology is not the object's

struct Candidate {
    double k, eps, iou, score;
    SurfaceFigures figures;
    bool strengths = false; // balls holds fitted strengths
    BallSet balls;
};

constexpr size_t kPointsPerBall = 16, kMinPoints = 20000;

// Every stride-th point, its weight multiplied by the stride, for about `count` points.
SurfacePoints thinned(const SurfacePoints& all, size_t count) {
    const size_t stride = std::max<size_t>(1, all.p.size() / std::max<size_t>(1, count));
    if (stride == 1)
        return all;
    SurfacePoints out;
    for (size_t j = 0; j < all.p.size(); j += stride) {
        out.p.push_back(all.p[j]);
        out.w.push_back(all.w[j] * double(stride));
    }
    return out;
}

} // namespace

double levelKernelScore(const LevelScoreInputs& c, const LevelScoreInputs& s) {
    // Each term is 1 (or its weight) for the model's kernel: a level's own kernel must improve
    // the sum. The IoU enters by its error 1 - IoU, so that halving the misclassified voxels
    // weighs as much as a third off the mean normal deviation.
    const double miss = std::max(1e-4, 1.0 - s.iou);
    return c.ndevMean / std::max(1e-6, s.ndevMean) + 0.5 * c.ndevP95 / std::max(1e-6, s.ndevP95) +
           5.0 * std::fabs(c.areaRatio - 1.0) + 0.7 * (1.0 - c.iou) / miss;
}

std::vector<LevelKernelChoice> fitLevelKernels(Model& model, const BinaryVolume& object,
                                               const ReferenceSurface& reference,
                                               const LevelKernelOptions& options) {
    Timer total;
    std::vector<LevelKernelChoice> choices(size_t(model.levelCount()));
    const BlendSampler sampler(object);
    const LevelErrorMeter meter(object);
    const BlendKernel shared = model.kernel;
    const SurfacePoints points = surfacePointsOf(reference, StrengthFitOptions{}.maxPoints);
    for (int l = 0; l < model.levelCount(); ++l) {
        Timer t;
        Level& level = model.levels[size_t(l)];
        level.kernel.clear();
        level.strengths.clear();
        LevelKernelChoice& choice = choices[size_t(l)];
        choice.kernel = shared;
        const BallSet balls = model.levelBalls(l);
        if (balls.empty())
            continue;
        auto figuresOf = [&](const BallSet& b, double k, double eps) {
            return measureSurfaceByProbes(BlendField(b, k, eps), reference, options.probeSamples);
        };
        // About kPointsPerBall reference points a ball (at least kMinPoints): a coarse level
        // needs fewer to fix its fewer strengths.
        const SurfacePoints levelPoints =
            thinned(points, std::max(kMinPoints, kPointsPerBall * balls.size()));
        const BlendSampler::Curve sharedCurve = sampler.sample(balls, shared.radiusFactor);
        const double sharedIou = sharedCurve.iouAt(shared.threshold);
        const SurfaceFigures sf = figuresOf(balls, shared.radiusFactor, shared.threshold);
        if (sf.samples == 0)
            continue;
        const LevelScoreInputs sharedIn{sf.ndevMean, sf.ndevP95, sf.areaRatio, sharedIou};
        choice.sharedScore = choice.score = levelKernelScore(sharedIn, sharedIn);
        // The next coarser level is much like this one: once a level took fitted strengths at
        // some k, the next tries only k near it (and the shared k with other eps), unless its
        // topology needs fixing.
        const bool levelWrong = level.stats.measured && (level.stats.b0 != model.topology.b0 ||
                                                         level.stats.b1 != model.topology.b1);
        const LevelKernelChoice* prev = l > 0 ? &choices[size_t(l) - 1] : nullptr;
        const bool warm = prev && prev->own && prev->strengths && !levelWrong;
        std::vector<double> wide(std::begin(kWideFactors), std::end(kWideFactors));
        if (warm)
            wide = {prev->kernel.radiusFactor / 1.05, prev->kernel.radiusFactor,
                    prev->kernel.radiusFactor * 1.05};
        std::vector<Candidate> candidates;
        for (double factor : kFactors) {
            if (warm && factor != 1.0)
                continue;
            const double k = shared.radiusFactor * factor;
            const BlendSampler::Curve curve =
                factor == 1.0 ? sharedCurve : sampler.sample(balls, k);
            for (double ef : kEpsFactors) {
                const double eps = std::clamp(curve.bestEps * ef, 0.05, 0.95);
                if (factor == 1.0 && std::fabs(eps - shared.threshold) < 1e-9)
                    continue; // the shared kernel itself
                const double iou = curve.iouAt(eps);
                if (iou < sharedIou - options.iouDrop)
                    continue;
                const SurfaceFigures f = figuresOf(balls, k, eps);
                ++choice.candidates;
                if (f.samples == 0)
                    continue;
                const double score =
                    levelKernelScore({f.ndevMean, f.ndevP95, f.areaRatio, iou}, sharedIn);
                spdlog::debug("level {} kernel candidate k {:.4f} eps {:.4f}: IoU {:.4f}, ndev "
                              "{:.2f}/{:.2f}, area {:.3f}, score {:.3f} (shared {:.3f})",
                              l, k, eps, iou, f.ndevMean, f.ndevP95, f.areaRatio, score,
                              choice.sharedScore);
                candidates.push_back({k, eps, iou, score, f, false, {}});
            }
        }
        for (double k : wide) {
            const double eps = std::pow(1.0 - 1.0 / (k * k), 2.0);
            BallSet fitted = fitStrengths(balls, k, eps, levelPoints);
            const double iou = sampler.sample(fitted, k).iouAt(eps);
            ++choice.candidates;
            if (iou < sharedIou - options.iouDrop) {
                spdlog::debug("level {} fitted strengths k {:.3f}: IoU {:.4f} (shared {:.4f})", l,
                              k, iou, sharedIou);
                continue;
            }
            const SurfaceFigures f = figuresOf(fitted, k, eps);
            if (f.samples == 0)
                continue;
            const double score =
                levelKernelScore({f.ndevMean, f.ndevP95, f.areaRatio, iou}, sharedIn);
            spdlog::debug("level {} fitted strengths k {:.4f} eps {:.4f}: IoU {:.4f}, ndev "
                          "{:.2f}/{:.2f}, area {:.3f}, score {:.3f} (shared {:.3f}; ndev "
                          "{:.2f}/{:.2f}, IoU {:.4f})",
                          l, k, eps, iou, f.ndevMean, f.ndevP95, f.areaRatio, score,
                          choice.sharedScore, sf.ndevMean, sf.ndevP95, sharedIou);
            candidates.push_back({k, eps, iou, score, f, true, std::move(fitted)});
        }
        std::stable_sort(candidates.begin(), candidates.end(),
                         [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
        const LevelStats before = level.stats;
        const Topology& want = model.topology;
        // A level whose blend has another topology than the object (the near-union kernel can
        // join balls across a thin gap) checks more candidates: one that gives the object's
        // b0 and b1 fixes it and is taken even without a gain in the score.
        const bool wrong = before.measured && (before.b0 != want.b0 || before.b1 != want.b1);
        const int maxVerified = wrong ? kMaxVerifiedToFix : kMaxVerified;
        const Candidate* fallback = nullptr;
        LevelStats fallbackStats;
        const Candidate* taken = nullptr;
        LevelStats takenStats;
        for (const Candidate& c : candidates) {
            const bool gains = c.score <= choice.sharedScore * (1.0 - options.minGain);
            if ((!gains && !wrong) || choice.verified >= maxVerified)
                break;
            ++choice.verified;
            // The exact check on the full grid: topology, IoU and Hausdorff of the revoxelized
            // blend.
            PotentialGrid grid(object, c.k, c.eps);
            grid.build(c.strengths ? c.balls : balls);
            LevelStats st = meter.measure(grid.surface());
            const bool keeps = st.b0 == before.b0 && st.b1 == before.b1;
            const bool fixes = st.b0 == want.b0 && st.b1 == want.b1;
            const bool accurate = !before.measured || st.iou >= before.iou - options.iouDrop;
            const bool close =
                !before.measured ||
                st.hausdorffVox <= std::max(1.15 * before.hausdorffVox, before.hausdorffVox + 1.0);
            spdlog::debug("level {} kernel k {:.4f} eps {:.4f}: IoU {:.4f} (was {:.4f}), "
                          "Hausdorff {:.2f} vox (was {:.2f}), b0 {} b1 {} (was {} {})",
                          l, c.k, c.eps, st.iou, before.iou, st.hausdorffVox, before.hausdorffVox,
                          st.b0, st.b1, before.b0, before.b1);
            if (!accurate || !close)
                continue;
            if (fixes && (wrong || gains)) {
                taken = &c;
                takenStats = st;
                break;
            }
            if (wrong && keeps && gains && !fallback) {
                fallback = &c;
                fallbackStats = st;
            }
        }
        if (!taken && fallback) {
            taken = fallback;
            takenStats = fallbackStats;
        }
        if (taken) {
            const Candidate& c = *taken;
            LevelStats st = takenStats;
            st.primitives = before.primitives;
            st.iouBeforeRelax = before.iouBeforeRelax;
            level.stats = st;
            level.kernel = {c.k, c.eps};
            if (c.strengths)
                level.strengths = c.balls.strength;
            choice.kernel = model.levelKernel(l);
            choice.score = c.score;
            choice.own = true;
            choice.strengths = c.strengths;
            if (wrong && st.b0 == want.b0 && st.b1 == want.b1 && !options.quiet)
                spdlog::info("level {}: its own kernel fixes the blend's topology (b0 {}, b1 {} "
                             "was b0 {}, b1 {})",
                             l, st.b0, st.b1, before.b0, before.b1);
        }
        if (!options.quiet) {
            if (choice.own)
                spdlog::info("level {}: own kernel k = {:.3f}, eps = {:.3f} (score {:.3f} vs "
                             "{:.3f} with the shared one; IoU {:.4f}, Hausdorff {:.2f} vox) in "
                             "{:.0f} ms",
                             l, choice.kernel.radiusFactor, choice.kernel.threshold, choice.score,
                             choice.sharedScore, level.stats.iou, level.stats.hausdorffVox,
                             t.elapsedMs());
            else
                spdlog::info("level {}: keeps the shared kernel ({} candidates, {} checked) in "
                             "{:.0f} ms",
                             l, choice.candidates, choice.verified, t.elapsedMs());
        }
    }
    // Item 5: every level's blend against the object's topology, said once per run of levels.
    for (int l = 0; l < model.levelCount();) {
        const LevelStats& s = model.levels[size_t(l)].stats;
        if (!s.measured || (s.b0 == model.topology.b0 && s.b1 == model.topology.b1)) {
            ++l;
            continue;
        }
        int last = l;
        while (last + 1 < model.levelCount() && model.levels[size_t(last) + 1].stats.b0 == s.b0 &&
               model.levels[size_t(last) + 1].stats.b1 == s.b1)
            ++last;
        spdlog::warn("level{} {}{}: the blend surface has b0 = {}, b1 = {} but the object has "
                     "b0 = {}, b1 = {}; no kernel tried (k from {:.3f} to {:.3f}, with and "
                     "without fitted strengths) fixes it within the IoU and Hausdorff bounds",
                     last > l ? "s" : "", l, last > l ? fmt::format(" to {}", last) : "", s.b0,
                     s.b1, model.topology.b0, model.topology.b1, shared.radiusFactor,
                     std::max(shared.radiusFactor * kFactors[std::size(kFactors) - 1],
                              kWideFactors[std::size(kWideFactors) - 1]));
        l = last + 1;
    }
    spdlog::debug("level kernels fitted in {:.0f} ms", total.elapsedMs());
    return choices;
}

} // namespace k10
