#pragma once
// Bounding volume hierarchy over spheres (the kernels' supports), built top-down with binned SAH.
// Nodes are 32 bytes; the two children of an inner node are adjacent (left = first,
// right = first + 1); a leaf holds balls [first, first + count) of `order`.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace k10 {

struct BvhNode {
    float lo[3];
    uint32_t first; // leaf: first ball slot; inner: index of the left child
    float hi[3];
    uint32_t count; // leaf: number of balls (> 0); inner: 0
};

// Below this depth the build splits by SAH; from it on it halves the range, so that no input
// (however clustered) makes the tree deeper than kBvhSahDepth + log2(n) levels and the walks'
// fixed stacks (kBvhStackSize entries: at most depth + 1 are live) always suffice.
inline constexpr int kBvhSahDepth = 48;
inline constexpr int kBvhStackSize = 128;

struct BallBvh {
    std::vector<BvhNode> nodes;  // nodes[0] is the root (absent when there are no balls)
    std::vector<uint32_t> order; // order[slot] = input index of the ball in that leaf slot
    int depth = 0;               // levels of nodes below the root (0: the root is a leaf)
};

// Builds the hierarchy of the spheres (x[i], y[i], z[i], radius[i]). Boxes are padded by a tiny
// relative margin so float rounding never makes a box smaller than its spheres.
BallBvh buildBallBvh(const float* x, const float* y, const float* z, const float* radius, size_t n,
                     int maxLeafSize = 4);

// Slab test of a ray against a node box; invDir is 1/dir per axis. On a hit, [tNear, tFar] is the
// parameter interval inside the box.
inline bool rayBox(const BvhNode& n, const float org[3], const float invDir[3], float& tNear,
                   float& tFar) {
    float t0 = 0.0f, t1 = 3.0e38f;
    for (int a = 0; a < 3; ++a) {
        float ta = (n.lo[a] - org[a]) * invDir[a];
        float tb = (n.hi[a] - org[a]) * invDir[a];
        if (ta > tb) {
            const float s = ta;
            ta = tb;
            tb = s;
        }
        t0 = ta > t0 ? ta : t0;
        t1 = tb < t1 ? tb : t1;
    }
    tNear = t0;
    tFar = t1;
    return t0 <= t1;
}

} // namespace k10
