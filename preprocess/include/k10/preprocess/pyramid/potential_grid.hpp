#pragma once
// The discrete potential grid (paper §4): the blend field sum_i s_i (1 - d^2/R_i^2)^2 sampled at
// every voxel centre of the input grid, with the revoxelized surface (field >= epsilon) and its
// agreement with the object. Changes of single balls are evaluated and applied locally (only the
// voxels inside the changed supports are visited), optionally guarded so that every flipped voxel
// is a simple point: the topology of the surface then never changes.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10 {

struct KernelBall {
    float x = 0, y = 0, z = 0, radius = 0, strength = 1;
};

inline KernelBall kernelBallOf(const BallSet& b, size_t i) {
    return {b.x[i], b.y[i], b.z[i], b.radius[i], b.strength[i]};
}

class PotentialGrid {
  public:
    PotentialGrid(const BinaryVolume& object, double radiusFactor, double threshold);

    // Recomputes the field of `balls` from scratch (threaded over z-slabs).
    void build(const BallSet& balls);

    // Change in misclassified voxels (false positives + false negatives) if `from` were replaced
    // by `to`; either may be null (add / remove). Read-only.
    int64_t evaluate(const KernelBall* from, const KernelBall* to) const;
    // Applies the replacement. With guardTopology, the voxels that flip must all be simple points
    // (tried in repeated passes); otherwise nothing changes and false is returned.
    bool apply(const KernelBall* from, const KernelBall* to, bool guardTopology,
               int64_t* errorDelta = nullptr);
    // apply() unless the change would add more than maxDelta errors (one pass: the cost is
    // measured while the flips are gathered). errorDelta gets the change, measured or made.
    enum class Outcome { applied, tooCostly, notSimple };
    Outcome tryApply(const KernelBall* from, const KernelBall* to, bool guardTopology,
                     int64_t maxDelta, int64_t* errorDelta);
    // The two halves of tryApply: the voxels that would change side and the error change
    // (read-only; threaded over large supports if `threaded`), then applying exactly those
    // flips, which must still be current (no change since, in the support's box).
    int64_t collectFlips(const KernelBall* from, const KernelBall* to, std::vector<uint32_t>& flips,
                         bool threaded) const;
    Outcome applyFlips(const KernelBall* from, const KernelBall* to, bool guardTopology,
                       const std::vector<uint32_t>& flips, int64_t* errorDelta);
    // The two halves of applyFlips: the surface side (the guarded flips, counts and per-block
    // errors) and then the field and its block ranges over the support. Between them the field
    // is stale inside the support's box; changes whose boxes share no block may update their
    // fields concurrently (updateField with threaded = false).
    Outcome flipSurface(bool guardTopology, const std::vector<uint32_t>& flips,
                        int64_t* errorDelta);
    void updateField(const KernelBall* from, const KernelBall* to, bool threaded);
    static constexpr int64_t blockSize() { return kBlock; }

    const GridGeometry& grid() const { return object_.grid; }
    const BinaryVolume& object() const { return object_; }
    double radiusFactor() const { return k_; }
    double threshold() const { return eps_; }
    const std::vector<float>& field() const { return field_; }
    const std::vector<uint8_t>& surface() const { return surface_; }
    BinaryVolume surfaceVolume() const;
    int64_t truePositives() const { return tp_; }
    int64_t falsePositives() const { return fp_; }
    int64_t falseNegatives() const { return fn_; }
    int64_t errors() const { return fp_ + fn_; }
    // Misclassified voxels in the blocks of kBlock^3 voxels that meet the support of b (a cheap
    // upper bound of those inside the support, to rank balls for relaxation).
    // `blocks` (optional) gets the number of blocks counted.
    int64_t errorsNear(const KernelBall& b, int64_t* blocks = nullptr) const;
    double iou() const {
        const double u = double(tp_ + fp_ + fn_);
        return u > 0 ? double(tp_) / u : 1.0;
    }

  private:
    uint32_t neighbourhood(int64_t i, int64_t j, int64_t k) const;
    void recount();
    void splatBall(const KernelBall& b, int64_t kLo, int64_t kHi);
    // fn(block, row, a, e, change) for the x-spans [a, e] of rows (row = index of voxel (0, j, k))
    // of the block of that index inside the supports of `from` (negative) and `to`, change(i) being
    // the change of the field at voxel i of the row; with activeOnly, only in blocks where the
    // change can move a voxel across the threshold. Spans never cross a block, and come in block
    // order.
    template <class Fn>
    void forEachChangedSpan(const KernelBall* from, const KernelBall* to, bool activeOnly,
                            int64_t bkFirst, int64_t bkLast, Fn&& fn) const;

  public:
    // Grid-index box (inclusive) holding both supports; false if neither meets the grid.
    bool supportBox(const KernelBall* from, const KernelBall* to, int64_t lo[3],
                    int64_t hi[3]) const;

  private:
    // Supports with at least this many voxels in their box are updated by several threads
    // (below this, waking the pool costs more than the split saves).
    static constexpr int64_t kParallelVoxels = int64_t(1) << 18;
    // Recomputes the field bounds of the blocks of a box of grid indices (inclusive), or of one.
    void refreshBlocks(const int64_t lo[3], const int64_t hi[3]);
    void refreshBlock(size_t block);

    const BinaryVolume& object_;
    double k_, eps_;
    std::vector<float> field_;
    std::vector<uint8_t> surface_;
    int64_t tp_ = 0, fp_ = 0, fn_ = 0;
    // Per block of kBlock^3 voxels, the lowest field value on the surface (field >= eps; +inf if
    // none) and the highest off it (-inf if none), to skip blocks a change cannot flip.
    static constexpr int64_t kBlock = 8;
    std::array<int64_t, 3> blockDims_{};
    std::vector<float> blockLowestIn_, blockHighestOut_;
    std::vector<int32_t> blockErrors_; // misclassified voxels per block
    size_t blockOf(int64_t i, int64_t j, int64_t k) const {
        return size_t(i / kBlock + blockDims_[0] * (j / kBlock + blockDims_[1] * (k / kBlock)));
    }
    std::vector<uint32_t> flips_; // scratch for apply()
};

} // namespace k10
