#pragma once
// The whole multiresolution stage of `k10-preprocess build`: spanning graph, blend fit, the
// decimation pyramid with per-level relaxation and error figures, all written into the Model.
#include "k10/binary_volume.hpp"
#include "k10/model.hpp"

namespace k10 {

struct PyramidOptions {
    bool relax = true;
    double floorFraction = 0.01; // stop at this share of level 0's primitives
    int removalsPerStep = 0;     // 0 = automatic (40 % of the current level per step)
    bool quiet = false;
    // Wall-clock budget of the relaxation over all levels (ms, <= 0: unlimited), shared out
    // level by level over the levels still expected, so the coarse levels get their share.
    double relaxBudgetMs = 1500;
};

struct PyramidTimings {
    double graph = 0, pyramid = 0, relax = 0; // milliseconds
};

// Input: model with level 0 = the minimal balls (Model::singleLevel) and the object volume.
// Fills model.levels (edges, stats, relaxed changes), removedAtLevel, parent and the fitted
// kernel. The graph figures are those of model.levels[0]'s edges.
PyramidTimings buildPyramid(Model& model, const BinaryVolume& object,
                            const Topology& objectTopology, const PyramidOptions& options);

} // namespace k10
