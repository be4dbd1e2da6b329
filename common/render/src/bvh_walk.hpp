#pragma once
// The one ordered walk of the ball hierarchy that every intersector shares (blend supports,
// union of balls): nearest child first, a node skipped when the ray enters it beyond the
// current bound. What a visit does is the caller's: `visitBall(slot)` sees every ball of each
// reached leaf and may shrink the bound, which `bound()` reads back before every prune.
#include "k10/render/ball_bvh.hpp"
#include "k10/util/check.hpp"

namespace k10 {

template <class Bound, class VisitBall>
inline void walkBvhNearFirst(const BallBvh& bvh, const float org[3], const float invDir[3],
                             Bound&& bound, VisitBall&& visitBall) {
    struct Entry {
        float t;
        uint32_t node;
    };
    if (bvh.nodes.empty())
        return;
    const BvhNode* nodes = bvh.nodes.data();
    float tn, tf;
    if (!rayBox(nodes[0], org, invDir, tn, tf) || tf < 0)
        return;
    // At most depth + 1 entries are live (one pending sibling per level), and the build bounds
    // the depth (kBvhSahDepth), checked when the level is prepared.
    Entry stack[kBvhStackSize];
    int top = 0;
    stack[top++] = {tn, 0};
    while (top > 0) {
        const Entry e = stack[--top];
        if (double(e.t) > bound())
            continue;
        const BvhNode& n = nodes[e.node];
        if (n.count > 0) {
            for (uint32_t i = n.first; i < n.first + n.count; ++i)
                visitBall(i);
            continue;
        }
        const uint32_t a = n.first, b = n.first + 1;
        float ta, tfa, tb, tfb;
        const bool ha = rayBox(nodes[a], org, invDir, ta, tfa) && tfa >= 0 && double(ta) <= bound();
        const bool hb = rayBox(nodes[b], org, invDir, tb, tfb) && tfb >= 0 && double(tb) <= bound();
        K10_DCHECK(top + 2 <= kBvhStackSize, "BVH walk stack overflow");
        if (ha && hb) {
            if (ta <= tb) {
                stack[top++] = {tb, b};
                stack[top++] = {ta, a};
            } else {
                stack[top++] = {ta, a};
                stack[top++] = {tb, b};
            }
        } else if (ha) {
            stack[top++] = {ta, a};
        } else if (hb) {
            stack[top++] = {tb, b};
        }
    }
}

} // namespace k10
