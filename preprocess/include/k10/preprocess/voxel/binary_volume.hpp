#pragma once
// A segmented object on a grid: inside[index] is 1 for object voxels, 0 for background.
#include <cstdint>
#include <vector>

#include "k10/model/grid_geometry.hpp"

namespace k10 {

struct BinaryVolume {
    GridGeometry grid;
    std::vector<uint8_t> inside;

    BinaryVolume() = default;
    explicit BinaryVolume(const GridGeometry& g) : grid(g), inside(g.voxelCount(), 0) {}
    uint8_t at(int64_t i, int64_t j, int64_t k) const { return inside[grid.index(i, j, k)]; }
    uint8_t& at(int64_t i, int64_t j, int64_t k) { return inside[grid.index(i, j, k)]; }
    size_t countInside() const {
        size_t n = 0;
        for (uint8_t v : inside)
            n += v != 0;
        return n;
    }
};

} // namespace k10
