#include "k10/preprocess/topology.hpp"

#include <vector>

namespace k10 {
namespace {

// Flood fill labelling over a padded grid; returns the number of components of cells whose
// value equals `target`, for the given neighbour offsets.
int countComponents(const std::vector<uint8_t>& cells, const std::array<int64_t, 3>& dims,
                    uint8_t target, bool full26) {
    const int64_t nx = dims[0], ny = dims[1], nz = dims[2];
    std::vector<uint8_t> seen(cells.size(), 0);
    std::vector<int64_t> stack;
    std::vector<std::array<int, 3>> offsets;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int manhattan = std::abs(dx) + std::abs(dy) + std::abs(dz);
                if (manhattan == 0 || (!full26 && manhattan != 1))
                    continue;
                offsets.push_back({dx, dy, dz});
            }
    int components = 0;
    for (int64_t start = 0; start < int64_t(cells.size()); ++start) {
        if (cells[size_t(start)] != target || seen[size_t(start)])
            continue;
        ++components;
        seen[size_t(start)] = 1;
        stack.push_back(start);
        while (!stack.empty()) {
            const int64_t c = stack.back();
            stack.pop_back();
            const int64_t x = c % nx, y = (c / nx) % ny, z = c / (nx * ny);
            for (const auto& o : offsets) {
                const int64_t X = x + o[0], Y = y + o[1], Z = z + o[2];
                if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz)
                    continue;
                const int64_t n = X + nx * (Y + ny * Z);
                if (cells[size_t(n)] != target || seen[size_t(n)])
                    continue;
                seen[size_t(n)] = 1;
                stack.push_back(n);
            }
        }
    }
    return components;
}

// The object with one layer of background around it, so the outside is one component.
std::vector<uint8_t> padded(const BinaryVolume& v, std::array<int64_t, 3>& dims) {
    const auto& d = v.grid.dims;
    dims = {d[0] + 2, d[1] + 2, d[2] + 2};
    std::vector<uint8_t> out(size_t(dims[0] * dims[1] * dims[2]), 0);
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t j = 0; j < d[1]; ++j) {
            const uint8_t* src = v.inside.data() + v.grid.index(0, j, k);
            uint8_t* dst = out.data() + size_t(1 + dims[0] * ((j + 1) + dims[1] * (k + 1)));
            for (int64_t i = 0; i < d[0]; ++i)
                dst[i] = src[i] ? 1 : 0;
        }
    return out;
}

} // namespace

int countObjectComponents(const BinaryVolume& object) {
    std::array<int64_t, 3> dims{};
    return countComponents(padded(object, dims), dims, 1, true);
}

int countBackgroundComponents(const BinaryVolume& object) {
    std::array<int64_t, 3> dims{};
    return countComponents(padded(object, dims), dims, 0, false);
}

int64_t eulerCharacteristic(const BinaryVolume& object) {
    // Each lattice cell (vertex, edge, face, cube) of the closed-cube complex is present when any
    // voxel incident to it is inside. Walking the vertex lattice (dims + 1 per axis) and looking
    // at the 2x2x2 voxels around each vertex counts every cell once: a cell is attributed to its
    // lowest-corner vertex.
    std::array<int64_t, 3> pd{};
    const std::vector<uint8_t> p = padded(object, pd);
    auto at = [&](int64_t x, int64_t y, int64_t z) -> int {
        return p[size_t(x + pd[0] * (y + pd[1] * z))];
    };
    int64_t V = 0, E = 0, F = 0, C = 0;
    // Vertex (x,y,z) in padded coordinates sits at the corner shared by voxels x-1..x, etc.
    for (int64_t z = 1; z < pd[2]; ++z)
        for (int64_t y = 1; y < pd[1]; ++y)
            for (int64_t x = 1; x < pd[0]; ++x) {
                const int a000 = at(x - 1, y - 1, z - 1), a100 = at(x, y - 1, z - 1);
                const int a010 = at(x - 1, y, z - 1), a110 = at(x, y, z - 1);
                const int a001 = at(x - 1, y - 1, z), a101 = at(x, y - 1, z);
                const int a011 = at(x - 1, y, z), a111 = at(x, y, z);
                V += (a000 | a100 | a010 | a110 | a001 | a101 | a011 | a111);
                // Edges from this vertex towards +x, +y, +z: each touches 4 voxels.
                E += (a100 | a110 | a101 | a111); // +x edge
                E += (a010 | a110 | a011 | a111); // +y edge
                E += (a001 | a101 | a011 | a111); // +z edge
                // Faces spanned from this vertex in +x+y, +x+z, +y+z: each touches 2 voxels.
                F += (a110 | a111);
                F += (a101 | a111);
                F += (a011 | a111);
                C += a111;
            }
    return V - E + F - C;
}

Topology bettiNumbers(const BinaryVolume& object) {
    Topology t;
    t.b0 = countObjectComponents(object);
    t.b2 = countBackgroundComponents(object) - 1;
    const int64_t chi = eulerCharacteristic(object);
    t.b1 = int(int64_t(t.b0) + t.b2 - chi);
    return t;
}

} // namespace k10
