#include "k10/preprocess/skeleton/simple_point.hpp"

#include <array>
#include <cstdlib>

namespace k10 {
namespace {

struct Adjacency {
    std::array<uint32_t, 27> n26{}; // 26-neighbours of each cube position, inside the cube
    std::array<uint32_t, 27> n6{};  // 6-neighbours
    uint32_t mask18 = 0, mask6 = 0, mask26 = 0;
    Adjacency() {
        for (int a = 0; a < 27; ++a) {
            const int ax = a % 3 - 1, ay = a / 3 % 3 - 1, az = a / 9 - 1;
            const int da = std::abs(ax) + std::abs(ay) + std::abs(az);
            if (da > 0)
                mask26 |= 1u << a;
            if (da > 0 && da <= 2)
                mask18 |= 1u << a;
            if (da == 1)
                mask6 |= 1u << a;
            for (int b = 0; b < 27; ++b) {
                if (a == b)
                    continue;
                const int dx = std::abs(b % 3 - 1 - ax), dy = std::abs(b / 3 % 3 - 1 - ay),
                          dz = std::abs(b / 9 - 1 - az);
                if (dx > 1 || dy > 1 || dz > 1)
                    continue;
                n26[a] |= 1u << b;
                if (dx + dy + dz == 1)
                    n6[a] |= 1u << b;
            }
        }
    }
};

const Adjacency& adjacency() {
    static const Adjacency a;
    return a;
}

// Number of components of `set` (bit mask) under the given adjacency; when `seeds` is non-zero,
// only components containing a seed are counted.
int components(uint32_t set, const std::array<uint32_t, 27>& adj, uint32_t seeds) {
    int count = 0;
    uint32_t left = set;
    while (left) {
        const int start = __builtin_ctz(left);
        uint32_t comp = 1u << start, frontier = comp;
        while (frontier) {
            const int v = __builtin_ctz(frontier);
            frontier &= frontier - 1;
            const uint32_t add = adj[v] & set & ~comp;
            comp |= add;
            frontier |= add;
        }
        left &= ~comp;
        if (!seeds || (comp & seeds))
            ++count;
    }
    return count;
}

} // namespace

bool isSimplePoint(uint32_t cube) {
    const Adjacency& a = adjacency();
    const uint32_t object = cube & a.mask26;
    if (components(object, a.n26, 0) != 1)
        return false;
    const uint32_t background = ~cube & a.mask18;
    return components(background, a.n6, a.mask6) == 1;
}

} // namespace k10
