#include "k10/model/level_edges.hpp"

#include <algorithm>

namespace k10 {
namespace {

std::vector<uint64_t> packPairs(const EdgeList& e) {
    std::vector<uint64_t> p(e.size());
    for (size_t i = 0; i < e.size(); ++i)
        p[i] = uint64_t(e.a[i]) << 32 | e.b[i];
    return p;
}

EdgeList unpackPairs(const std::vector<uint64_t>& p) {
    EdgeList e;
    e.a.resize(p.size());
    e.b.resize(p.size());
    for (size_t i = 0; i < p.size(); ++i) {
        e.a[i] = uint32_t(p[i] >> 32);
        e.b[i] = uint32_t(p[i]);
    }
    return e;
}

} // namespace

EdgeList canonicalEdges(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
    std::vector<uint64_t> p;
    p.reserve(std::min(a.size(), b.size()));
    for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
        if (a[i] == b[i])
            continue;
        const uint32_t lo = std::min(a[i], b[i]), hi = std::max(a[i], b[i]);
        p.push_back(uint64_t(lo) << 32 | hi);
    }
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
    return unpackPairs(p);
}

EdgeList contractEdges(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                       const std::vector<uint16_t>& removedAtLevel,
                       const std::vector<uint32_t>& parent, int level) {
    auto image = [&](uint32_t v) { return removedAtLevel[v] == level ? parent[v] : v; };
    std::vector<uint32_t> ca(a.size()), cb(b.size());
    for (size_t i = 0; i < a.size(); ++i)
        ca[i] = image(a[i]);
    for (size_t i = 0; i < b.size(); ++i)
        cb[i] = image(b[i]);
    return canonicalEdges(ca, cb);
}

void edgeDifference(const EdgeList& from, const EdgeList& to, EdgeList& added, EdgeList& dropped) {
    const std::vector<uint64_t> f = packPairs(from), t = packPairs(to);
    std::vector<uint64_t> plus, minus;
    std::set_difference(t.begin(), t.end(), f.begin(), f.end(), std::back_inserter(plus));
    std::set_difference(f.begin(), f.end(), t.begin(), t.end(), std::back_inserter(minus));
    added = unpackPairs(plus);
    dropped = unpackPairs(minus);
}

EdgeList applyEdgeDifference(const EdgeList& from, const EdgeList& added, const EdgeList& dropped) {
    const std::vector<uint64_t> f = packPairs(from), plus = packPairs(added),
                                minus = packPairs(dropped);
    std::vector<uint64_t> kept, out;
    std::set_difference(f.begin(), f.end(), minus.begin(), minus.end(), std::back_inserter(kept));
    std::set_union(kept.begin(), kept.end(), plus.begin(), plus.end(), std::back_inserter(out));
    return unpackPairs(out);
}

} // namespace k10
