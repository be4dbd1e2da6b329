#pragma once
// Geometry of a voxel grid: voxel (i,j,k) has its centre at origin + (i*sx, j*sy, k*sz); x fastest.
#include <array>
#include <cstddef>
#include <cstdint>

#include "k10/util/vec3.hpp"

namespace k10 {

struct GridGeometry {
    std::array<int64_t, 3> dims{0, 0, 0};
    std::array<double, 3> spacing{1, 1, 1};
    std::array<double, 3> origin{0, 0, 0};

    size_t voxelCount() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
    size_t index(int64_t i, int64_t j, int64_t k) const {
        return size_t(i) + size_t(dims[0]) * (size_t(j) + size_t(dims[1]) * size_t(k));
    }
    bool contains(int64_t i, int64_t j, int64_t k) const {
        return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
    }
    Vec3 voxelCentre(int64_t i, int64_t j, int64_t k) const {
        return {origin[0] + double(i) * spacing[0], origin[1] + double(j) * spacing[1],
                origin[2] + double(k) * spacing[2]};
    }
    // Physical bounding box of the voxel cells (centres +- half a voxel).
    Vec3 boundsMin() const {
        return {origin[0] - 0.5 * spacing[0], origin[1] - 0.5 * spacing[1],
                origin[2] - 0.5 * spacing[2]};
    }
    Vec3 boundsMax() const {
        return {origin[0] + (double(dims[0]) - 0.5) * spacing[0],
                origin[1] + (double(dims[1]) - 0.5) * spacing[1],
                origin[2] + (double(dims[2]) - 0.5) * spacing[2]};
    }
    double diagonal() const { return length(boundsMax() - boundsMin()); }
};

} // namespace k10
