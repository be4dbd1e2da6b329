#pragma once
// The whole multiresolution stage of `k10-preprocess build`: spanning graph, blend fit, the
// decimation pyramid with per-level relaxation and error figures, all written into the Model.
#include "k10/model/model.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct PyramidOptions {
    bool relax = true;
    double floorFraction = 0.01; // stop at this share of level 0's primitives
    int removalsPerStep = 0;     // 0 = automatic (30 % of the current level per step)
    bool quiet = false;
    // Work budget of the relaxation over all levels (RelaxOptions::workBudget units: voxels of
    // the scored moves' support boxes; <= 0: unlimited), shared out level by level over the
    // levels still expected, so the coarse levels get their share. Work, not time, so a build
    // gives the same model on any machine. 4e8 took about 1.5 s for the bunny at 256 on the
    // machine the benchmarks ran on (README); 3e8 left the mushroom's 50-ball floor level
    // behind the naive cover on the Hausdorff error.
    double relaxWork = 4e8;
    // Fit each level's own blend kernel against the surface figures (level_kernel_fit.hpp).
    // Off by default: the wider kernels it finds overlap more, so frames render about twice as
    // slowly and the build takes about three times the CPU (README); false: every level renders
    // with the one kernel fitted at level 0.
    bool levelKernels = false;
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
