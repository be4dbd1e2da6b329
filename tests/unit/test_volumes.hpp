#pragma once
// Small generated volumes shared by the unit tests.
#include <array>
#include <random>

#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10::testvol {

inline BinaryVolume randomVolume(std::mt19937& rng, std::array<int64_t, 3> dims,
                                 std::array<double, 3> spacing, double density) {
    GridGeometry g;
    g.dims = dims;
    g.spacing = spacing;
    g.origin = {-1.5, 2.0, 0.25};
    BinaryVolume v(g);
    std::bernoulli_distribution in(density);
    for (auto& x : v.inside)
        x = in(rng) ? 1 : 0;
    return v;
}

// Random union of a few solid blobs (more object-like than noise).
inline BinaryVolume randomBlobs(std::mt19937& rng, std::array<int64_t, 3> dims,
                                std::array<double, 3> spacing, int blobs) {
    GridGeometry g;
    g.dims = dims;
    g.spacing = spacing;
    BinaryVolume v(g);
    std::uniform_real_distribution<double> u(0, 1);
    for (int b = 0; b < blobs; ++b) {
        const double cx = u(rng) * double(dims[0]), cy = u(rng) * double(dims[1]),
                     cz = u(rng) * double(dims[2]);
        const double r = 1.5 + u(rng) * double(dims[0]) / 4;
        for (int64_t k = 0; k < dims[2]; ++k)
            for (int64_t j = 0; j < dims[1]; ++j)
                for (int64_t i = 0; i < dims[0]; ++i) {
                    const double dx = double(i) - cx, dy = double(j) - cy, dz = double(k) - cz;
                    if (dx * dx + dy * dy + dz * dz < r * r)
                        v.at(i, j, k) = 1;
                }
    }
    return v;
}

} // namespace k10::testvol
