#include "k10/model/level_morph.hpp"

#include <cmath>
#include <fmt/format.h>

#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

// In double, rounded once: the same bytes on every machine and thread.
inline float lerp(float a, float b, double f) {
    return float(double(a) + (double(b) - double(a)) * f);
}

} // namespace

std::string levelProblem(const Model& model, double t) {
    if (!std::isfinite(t) || t < 0 || t > maxLevel(model))
        return fmt::format("out of range: the model has levels 0 to {} (any real in between)",
                           model.levelCount() - 1);
    return {};
}

BallSet morphBalls(const Model& model, double t) {
    const std::string problem = levelProblem(model, t);
    if (!problem.empty())
        throw InputError(fmt::format("level {}", t), problem);
    const double lower = std::floor(t);
    const int l = int(lower);
    if (t == lower)
        return model.levelBalls(l);
    const double f = t - lower;
    std::vector<uint32_t> fineIndex, coarseIndex;
    const BallSet fine = model.levelBalls(l, &fineIndex);
    const BallSet coarse = model.levelBalls(l + 1, &coarseIndex);
    const size_t n = model.balls.size();
    std::vector<int64_t> coarseSlot(n, -1);
    for (size_t s = 0; s < coarseIndex.size(); ++s)
        coarseSlot[coarseIndex[s]] = int64_t(s);
    BallSet out;
    out.reserve(fine.size());
    for (size_t s = 0; s < fine.size(); ++s) {
        const uint32_t i = fineIndex[s];
        int64_t c = coarseSlot[i];
        float strength = 0.0f;
        if (c >= 0) {
            strength = coarse.strength[size_t(c)];
        } else {
            // Removed at l + 1: its parent survives it (model validation); follow the chain,
            // bounded, in case a model made in memory has a parent removed at the same level.
            uint32_t p = i;
            for (size_t step = 0; step < n && c < 0; ++step) {
                const uint32_t next = p < model.parent.size() ? model.parent[p] : p;
                if (next == p || next >= n)
                    break;
                p = next;
                c = coarseSlot[p];
            }
        }
        if (c < 0) { // no survivor to move into: fade in place
            out.push(fine.x[s], fine.y[s], fine.z[s], fine.radius[s],
                     lerp(fine.strength[s], 0.0f, f));
            continue;
        }
        const size_t k = size_t(c);
        out.push(lerp(fine.x[s], coarse.x[k], f), lerp(fine.y[s], coarse.y[k], f),
                 lerp(fine.z[s], coarse.z[k], f), lerp(fine.radius[s], coarse.radius[k], f),
                 lerp(fine.strength[s], strength, f));
    }
    return out;
}

BlendKernel morphKernel(const Model& model, double t) {
    const std::string problem = levelProblem(model, t);
    if (!problem.empty())
        throw InputError(fmt::format("level {}", t), problem);
    const double lower = std::floor(t);
    const int l = int(lower);
    const BlendKernel fine = model.levelKernel(l);
    if (t == lower)
        return fine;
    const BlendKernel coarse = model.levelKernel(l + 1);
    const double f = t - lower;
    BlendKernel k = fine;
    k.radiusFactor = fine.radiusFactor + (coarse.radiusFactor - fine.radiusFactor) * f;
    k.threshold = fine.threshold + (coarse.threshold - fine.threshold) * f;
    return k;
}

} // namespace k10
