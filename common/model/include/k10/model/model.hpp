#pragma once
// The in-memory K10 model: every level of detail of one object, stored once (paper §3-4).
#include <cstdint>
#include <string>
#include <vector>

#include "k10/model/ball_set.hpp"
#include "k10/model/grid_geometry.hpp"
#include "k10/model/reference_distance.hpp"

namespace k10 {

struct BlendKernel {
    double radiusFactor = 1.3; // R_i = radiusFactor * r_i
    double threshold = 0.5;    // iso-value epsilon
    bool fitted = false;
};

struct LevelStats {
    uint32_t primitives = 0;
    double coverage = 0, iou = 0, hausdorffVox = 0, hausdorffRel = 0, iouBeforeRelax = 0;
    int b0 = 0, b1 = 0;
    bool measured = false;
    // Blend normal vs reference normal (degrees) and blend / reference area; reported only
    // (not part of the content hash).
    double ndevMean = 0, ndevP95 = 0, areaRatio = 0;
    bool surfaceMeasured = false;
};

struct ChangedBall {
    uint32_t index;
    float x, y, z, radius, strength;
};

struct Level {
    LevelStats stats;
    std::vector<uint32_t> edgeA, edgeB; // overlap-graph edges among this level's balls
    std::vector<ChangedBall> changed;   // relaxed primitives that differ from the base arrays
    // This level's own blend kernel {radiusFactor, threshold}, fitted for it; empty: the model's
    // kernel. Optional so that files written before it keep their bytes and hash.
    std::vector<double> kernel;
    // This level's own ball strengths, one per ball of the level in index order (what
    // levelBalls lists), replacing the inherited ones for this level only; empty: none.
    std::vector<float> strengths;
};

struct Topology {
    int b0 = 0, b1 = 0, b2 = 0;
};

struct Model {
    std::string source;
    GridGeometry grid;
    BlendKernel kernel;
    BallSet balls;                        // every ball of level 0, base values
    std::vector<uint16_t> removedAtLevel; // ball i is in levels [0, removedAtLevel[i])
    std::vector<uint32_t> parent;         // survivor a removed ball maps to
    std::vector<Level> levels;            // at least one (level 0)
    Topology topology;
    uint64_t voxelsInside = 0;
    std::string contentHash; // filled by writeModel / checked by readModel
    std::string createdBy;
    uint8_t upAxis = 0; // UpAxis code of the input's convention (up_axis.hpp): meshes y, else z
    // The input object's distance field, for --colour-by level-error (empty in files before
    // format 4 and in models made without an input object).
    ReferenceDistance reference;

    int levelCount() const { return int(levels.size()); }
    // The balls of one level with its relaxed values applied, and their indices in `balls`.
    BallSet levelBalls(int level, std::vector<uint32_t>* indices = nullptr) const;
    // The blend kernel of one level: its own when it has one, else the model's.
    BlendKernel levelKernel(int level) const;
    // A model with one level holding all balls (what the skeleton stage produces).
    static Model singleLevel(std::string source, const GridGeometry& grid, BallSet balls);
};

} // namespace k10
