#pragma once
// Per-level blend kernels (issue 14 item 2): the pyramid is built with one kernel (k, eps),
// fitted at level 0 by IoU, which is a near-union and leaves beads on the surface. Each level
// then searches its own (k, eps) against a score that weighs the surface figures (normal
// deviation mean and p95 against the reference, the area ratio) with the IoU, so that a level
// is both accurate and smooth. A candidate is kept only when the revoxelized blend keeps the
// level's b0 and b1, its IoU stays within a tolerance and its Hausdorff distance does not grow
// beyond one; otherwise the level keeps the model's kernel (and stores none).
#include <vector>

#include "k10/model/model.hpp"
#include "k10/preprocess/pyramid/reference_surface.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct LevelKernelOptions {
    size_t probeSamples = 6000; // surface samples per candidate (the report uses more)
    double iouDrop = 0.006;     // largest IoU loss a level accepts for a smoother surface
    double minGain = 0.03;      // relative score gain needed to store a level's own kernel
    bool quiet = false;
};

struct LevelKernelChoice {
    BlendKernel kernel;                // the level's kernel (the model's when not changed)
    double score = 0, sharedScore = 0; // lower is better; the model's kernel scores sharedScore
    bool own = false;                  // the level stores its own kernel
    bool strengths = false;            // and its own fitted strengths
    int candidates = 0, verified = 0;
};

// Scores of one level's blend: surface figures plus the IoU, relative to the model's kernel.
struct LevelScoreInputs {
    double ndevMean, ndevP95, areaRatio, iou;
};
double levelKernelScore(const LevelScoreInputs& candidate, const LevelScoreInputs& shared);

// Fits every level's kernel in place (Level::kernel and the level's error figures); returns the
// choice per level.
std::vector<LevelKernelChoice> fitLevelKernels(Model& model, const BinaryVolume& object,
                                               const ReferenceSurface& reference,
                                               const LevelKernelOptions& options = {});

} // namespace k10
