#pragma once
// The exact object's distance field, stored beside the levels so that a renderer can show where a
// level departs from the object (k10-render --colour-by level-error): the signed Euclidean
// distance to the input object's surface (positive inside), sampled on a coarse grid aligned
// with the model's voxel grid and quantised to int8 codes of `step` physical units each.
#include <cstdint>
#include <vector>

namespace k10 {

struct ReferenceDistance {
    std::vector<uint32_t> dims;          // samples along x, y, z (3), empty: no field stored
    std::vector<double> origin, spacing; // 3 each: physical centre of sample (0,0,0), spacing
    double step = 0;                     // physical distance of one code
    std::vector<int8_t> codes;           // dims[0] * dims[1] * dims[2], x fastest

    bool empty() const { return dims.empty(); }
    // Distance of one saturated code: the field says "at least this far" beyond it.
    double saturation() const { return 127.0 * step; }
    // |d| at a physical point: trilinear on the signed codes (so the zero crossing between two
    // samples is kept), the point clamped to the sampled box. Requires !empty().
    double absDistance(double x, double y, double z) const;
};

// Why `field` is not a well-formed field (dims, spacing, step, code count), or empty.
const char* referenceDistanceProblem(const ReferenceDistance& field);

} // namespace k10
