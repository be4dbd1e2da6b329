#pragma once
// Test helper: plain flood fills and an Euler characteristic on a BinaryVolume, written
// independently of the code under test so topology claims can be checked.
#include <array>
#include <cstdint>
#include <vector>

#include "k10/preprocess/voxel/binary_volume.hpp"

namespace k10::testing {

// Connected components of voxels equal to `value`; 26-neighbourhood if full, else 6.
inline int countComponents(const BinaryVolume& v, uint8_t value, bool full) {
    const auto& g = v.grid;
    std::vector<uint8_t> seen(g.voxelCount(), 0);
    std::vector<std::array<int64_t, 3>> stack;
    int comps = 0;
    for (int64_t k = 0; k < g.dims[2]; ++k)
        for (int64_t j = 0; j < g.dims[1]; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i) {
                const size_t s = g.index(i, j, k);
                if (seen[s] || (v.inside[s] != 0) != (value != 0))
                    continue;
                ++comps;
                seen[s] = 1;
                stack.push_back({i, j, k});
                while (!stack.empty()) {
                    auto [x, y, z] = stack.back();
                    stack.pop_back();
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                const int n = (dx != 0) + (dy != 0) + (dz != 0);
                                if (n == 0 || (!full && n > 1))
                                    continue;
                                const int64_t a = x + dx, b = y + dy, c = z + dz;
                                if (!g.contains(a, b, c))
                                    continue;
                                const size_t t = g.index(a, b, c);
                                if (seen[t] || (v.inside[t] != 0) != (value != 0))
                                    continue;
                                seen[t] = 1;
                                stack.push_back({a, b, c});
                            }
                }
            }
    return comps;
}

inline int objectComponents(const BinaryVolume& v) {
    return countComponents(v, 1, true);
}
inline int backgroundComponents(const BinaryVolume& v) {
    return countComponents(v, 0, false);
}

// Euler characteristic of the union of the object's closed unit cubes (26-connected object):
// V - E + F - C over the distinct cells of the union.
inline int64_t eulerCharacteristic(const BinaryVolume& v) {
    const auto& g = v.grid;
    auto in = [&](int64_t i, int64_t j, int64_t k) {
        return g.contains(i, j, k) && v.at(i, j, k) != 0;
    };
    int64_t chi = 0;
    for (int64_t k = 0; k <= g.dims[2]; ++k)
        for (int64_t j = 0; j <= g.dims[1]; ++j)
            for (int64_t i = 0; i <= g.dims[0]; ++i) {
                // Cells with lower corner (i,j,k): vertex, 3 edges, 3 faces, 1 cube. A cell is in
                // the union when any voxel containing it is an object voxel.
                auto any = [&](int ex, int ey, int ez) { // extent 1 along the axes where e* = 1
                    for (int c = 0; c <= 1 - ez; ++c)
                        for (int b = 0; b <= 1 - ey; ++b)
                            for (int a = 0; a <= 1 - ex; ++a)
                                if (in(i - 1 + a + ex, j - 1 + b + ey, k - 1 + c + ez))
                                    return true;
                    return false;
                };
                chi += any(0, 0, 0);
                chi -= any(1, 0, 0) + any(0, 1, 0) + any(0, 0, 1);
                chi += any(1, 1, 0) + any(1, 0, 1) + any(0, 1, 1);
                chi -= in(i, j, k);
            }
    return chi;
}

struct Betti {
    int b0, b1, b2;
};

inline Betti betti(const BinaryVolume& v) {
    const int b0 = objectComponents(v);
    const int b2 = backgroundComponents(v) - 1;
    return {b0, int(int64_t(b0) + b2 - testing::eulerCharacteristic(v)), b2};
}

// Slices with no object voxel strictly between the first and last occupied slice, per axis.
inline int emptySlabs(const BinaryVolume& v) {
    const auto& g = v.grid;
    int empty = 0;
    for (int a = 0; a < 3; ++a) {
        std::vector<size_t> count(size_t(g.dims[a]), 0);
        for (int64_t k = 0; k < g.dims[2]; ++k)
            for (int64_t j = 0; j < g.dims[1]; ++j)
                for (int64_t i = 0; i < g.dims[0]; ++i)
                    if (v.at(i, j, k))
                        ++count[size_t(a == 0 ? i : a == 1 ? j : k)];
        int64_t first = -1, last = -1;
        for (int64_t s = 0; s < g.dims[a]; ++s)
            if (count[size_t(s)]) {
                if (first < 0)
                    first = s;
                last = s;
            }
        for (int64_t s = first; s >= 0 && s <= last; ++s)
            empty += count[size_t(s)] == 0;
    }
    return empty;
}

// Object voxels within `margin` voxels of the grid's border.
inline size_t voxelsNearBorder(const BinaryVolume& v, int margin) {
    const auto& g = v.grid;
    size_t n = 0;
    for (int64_t k = 0; k < g.dims[2]; ++k)
        for (int64_t j = 0; j < g.dims[1]; ++j)
            for (int64_t i = 0; i < g.dims[0]; ++i) {
                const bool border = i < margin || j < margin || k < margin ||
                                    i >= g.dims[0] - margin || j >= g.dims[1] - margin ||
                                    k >= g.dims[2] - margin;
                n += border && v.at(i, j, k);
            }
    return n;
}

} // namespace k10::testing
