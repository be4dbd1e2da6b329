#include "k10/preprocess/export/reference_field.hpp"

#include <algorithm>
#include <cmath>

#include "k10/preprocess/skeleton/distance_transform.hpp"
#include "k10/util/check.hpp"

namespace k10 {

ReferenceDistance referenceDistanceOf(const BinaryVolume& object, int maxSide) {
    K10_CHECK(maxSide >= 2, "reference field of {} samples a side", maxSide);
    const GridGeometry& g = object.grid;
    int64_t largest = 1;
    for (int a = 0; a < 3; ++a)
        largest = std::max<int64_t>(largest, g.dims[size_t(a)]);
    const int64_t stride = std::max<int64_t>(1, (largest + maxSide - 1) / maxSide);
    const double finest = std::min({g.spacing[0], g.spacing[1], g.spacing[2]});
    ReferenceDistance r;
    r.step = finest / 4;
    int64_t n[3];
    for (int a = 0; a < 3; ++a) {
        n[a] = (int64_t(g.dims[size_t(a)]) - 1) / stride + 1;
        r.dims.push_back(uint32_t(n[a]));
        r.origin.push_back(g.origin[size_t(a)]);
        r.spacing.push_back(g.spacing[size_t(a)] * double(stride));
    }
    r.codes.assign(size_t(n[0] * n[1] * n[2]), 0);
    // The surface lies half a voxel beyond the last voxel centre on either side.
    auto quantise = [&](double d) {
        return int8_t(std::clamp(std::lround(d / r.step), -127l, 127l));
    };
    // One EDT at a time (each is 4 bytes a voxel): inside voxels first, then the background.
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<float> d2;
        if (pass == 0) {
            d2 = squaredDistanceTransform(object);
        } else {
            BinaryVolume background(g);
            for (size_t i = 0; i < background.inside.size(); ++i)
                background.inside[i] = object.inside[i] ? 0 : 1;
            // (Beyond the grid counts as background here too: a point outside within reach of
            // the grid's border reads at most its distance to the border.)
            d2 = squaredDistanceTransform(background);
        }
        const double sign = pass == 0 ? 1.0 : -1.0;
        for (int64_t k = 0; k < n[2]; ++k)
            for (int64_t j = 0; j < n[1]; ++j)
                for (int64_t i = 0; i < n[0]; ++i) {
                    const int64_t vi = i * stride, vj = j * stride, vk = k * stride;
                    const bool in = object.at(vi, vj, vk) != 0;
                    if (in != (pass == 0))
                        continue;
                    const double d = std::sqrt(double(d2[g.index(vi, vj, vk)])) - finest / 2;
                    r.codes[size_t((k * n[1] + j) * n[0] + i)] = quantise(sign * std::max(d, 0.0));
                }
    }
    return r;
}

} // namespace k10
