#include "k10/render/ball_bvh.hpp"

#include <algorithm>
#include <cmath>

namespace k10 {
namespace {

constexpr int kBins = 12;

struct Box {
    float lo[3] = {3e38f, 3e38f, 3e38f};
    float hi[3] = {-3e38f, -3e38f, -3e38f};
    void grow(const float* l, const float* h) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], l[a]);
            hi[a] = std::max(hi[a], h[a]);
        }
    }
    void grow(const Box& b) { grow(b.lo, b.hi); }
    void growPoint(const float* p) { grow(p, p); }
    float area() const {
        const float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
        if (dx < 0)
            return 0;
        return dx * dy + dy * dz + dz * dx;
    }
};

// One sphere during the build: its padded box and centre, moved in place by the partitions so
// the passes stream through memory instead of chasing indices.
struct Prim {
    float lo[3], hi[3], c[3];
    uint32_t index;
};

struct Task {
    uint32_t node, begin, end;
    Box box, cbox; // bounds of the spheres and of their centres, known from the parent's bins
    int depth = 0;
};

void boundsOf(const Prim* p, uint32_t begin, uint32_t end, Box& box, Box& cbox) {
    for (uint32_t k = begin; k < end; ++k) {
        box.grow(p[k].lo, p[k].hi);
        cbox.growPoint(p[k].c);
    }
}

} // namespace

BallBvh buildBallBvh(const float* x, const float* y, const float* z, const float* radius, size_t n,
                     int maxLeafSize) {
    BallBvh bvh;
    if (n == 0)
        return bvh;
    maxLeafSize = std::max(1, maxLeafSize);
    std::vector<Prim> prims(n);
    for (size_t i = 0; i < n; ++i) {
        Prim& p = prims[i];
        p.c[0] = x[i];
        p.c[1] = y[i];
        p.c[2] = z[i];
        const float r = radius[i];
        for (int a = 0; a < 3; ++a) {
            // Pad by a relative ulp-scale margin: ray code compares float box bounds against
            // double sphere intervals.
            const float pad = 1e-6f * (std::fabs(p.c[a]) + r);
            p.lo[a] = p.c[a] - r - pad;
            p.hi[a] = p.c[a] + r + pad;
        }
        p.index = uint32_t(i);
    }
    Prim* P = prims.data();
    bvh.nodes.reserve(2 * n / size_t(maxLeafSize) + 16);
    bvh.nodes.push_back({});
    std::vector<Task> tasks;
    tasks.reserve(128);
    {
        Task root{0, 0, uint32_t(n), {}, {}, 0};
        boundsOf(P, 0, uint32_t(n), root.box, root.cbox);
        tasks.push_back(root);
    }
    while (!tasks.empty()) {
        const Task t = tasks.back();
        tasks.pop_back();
        {
            BvhNode& node = bvh.nodes[t.node];
            for (int a = 0; a < 3; ++a) {
                node.lo[a] = t.box.lo[a];
                node.hi[a] = t.box.hi[a];
            }
        }
        const uint32_t count = t.end - t.begin;
        bvh.depth = std::max(bvh.depth, t.depth);
        if (count <= uint32_t(maxLeafSize)) {
            bvh.nodes[t.node].first = t.begin;
            bvh.nodes[t.node].count = count;
            continue;
        }
        int axis = 0;
        float ext = t.cbox.hi[0] - t.cbox.lo[0];
        for (int a = 1; a < 3; ++a)
            if (t.cbox.hi[a] - t.cbox.lo[a] > ext) {
                ext = t.cbox.hi[a] - t.cbox.lo[a];
                axis = a;
            }
        uint32_t mid = t.begin + count / 2;
        Box leftBox, leftC, rightBox, rightC;
        bool haveBounds = false;
        if (ext > 0 && t.depth < kBvhSahDepth) {
            // Binned SAH along the widest centroid axis.
            Box bins[kBins], binC[kBins];
            uint32_t binCount[kBins] = {};
            const float lo = t.cbox.lo[axis];
            const float scale = float(kBins) / ext * 0.99999f;
            for (uint32_t k = t.begin; k < t.end; ++k) {
                const int b = std::min(kBins - 1, std::max(0, int((P[k].c[axis] - lo) * scale)));
                bins[b].grow(P[k].lo, P[k].hi);
                binC[b].growPoint(P[k].c);
                ++binCount[b];
            }
            float rightArea[kBins];
            uint32_t rightCount[kBins];
            Box acc;
            uint32_t cnt = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.grow(bins[b]);
                cnt += binCount[b];
                rightArea[b] = acc.area();
                rightCount[b] = cnt;
            }
            Box left;
            uint32_t leftCount = 0;
            float bestCost = 3e38f;
            int bestSplit = -1;
            for (int b = 1; b < kBins; ++b) {
                left.grow(bins[b - 1]);
                leftCount += binCount[b - 1];
                if (leftCount == 0 || rightCount[b] == 0)
                    continue;
                const float cost =
                    left.area() * float(leftCount) + rightArea[b] * float(rightCount[b]);
                if (cost < bestCost) {
                    bestCost = cost;
                    bestSplit = b;
                }
            }
            if (bestSplit > 0) {
                Prim* m = std::partition(P + t.begin, P + t.end, [&](const Prim& p) {
                    return std::min(kBins - 1, std::max(0, int((p.c[axis] - lo) * scale))) <
                           bestSplit;
                });
                mid = uint32_t(m - P);
                for (int b = 0; b < kBins; ++b) {
                    if (b < bestSplit) {
                        leftBox.grow(bins[b]);
                        leftC.grow(binC[b]);
                    } else {
                        rightBox.grow(bins[b]);
                        rightC.grow(binC[b]);
                    }
                }
                haveBounds = mid > t.begin && mid < t.end;
            }
            if (!haveBounds)
                mid = t.begin + count / 2;
        }
        if (!haveBounds) { // coincident centres or no useful split: halve the range
            leftBox = leftC = rightBox = rightC = Box{};
            boundsOf(P, t.begin, mid, leftBox, leftC);
            boundsOf(P, mid, t.end, rightBox, rightC);
        }
        const uint32_t leftIndex = uint32_t(bvh.nodes.size());
        bvh.nodes.push_back({});
        bvh.nodes.push_back({});
        bvh.nodes[t.node].first = leftIndex;
        bvh.nodes[t.node].count = 0;
        tasks.push_back({leftIndex + 1, mid, t.end, rightBox, rightC, t.depth + 1});
        tasks.push_back({leftIndex, t.begin, mid, leftBox, leftC, t.depth + 1});
    }
    bvh.order.resize(n);
    for (size_t k = 0; k < n; ++k)
        bvh.order[k] = P[k].index;
    return bvh;
}

} // namespace k10
