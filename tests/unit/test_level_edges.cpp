#include <doctest/doctest.h>

#include <algorithm>
#include <capnp/message.h>
#include <capnp/serialize.h>
#include <cstdio>
#include <fcntl.h>
#include <random>
#include <set>
#include <unistd.h>

#include "k10/model/level_edges.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/proto/model.capnp.h"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {

std::set<std::pair<uint32_t, uint32_t>> asSet(const std::vector<uint32_t>& a,
                                              const std::vector<uint32_t>& b) {
    std::set<std::pair<uint32_t, uint32_t>> s;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i] != b[i])
            s.insert({std::min(a[i], b[i]), std::max(a[i], b[i])});
    return s;
}

// A model of n balls in a row whose levels remove random balls onto random survivors; each
// level's edges are the contraction of the previous level's, plus, with `perturb`, edges added
// and dropped at random (what a future operator might do).
Model randomPyramid(uint32_t seed, bool perturb) {
    std::mt19937 rng(seed);
    const uint32_t n = 40;
    BallSet b;
    for (uint32_t i = 0; i < n; ++i)
        b.push(float(i), 0, 0, 0.8f);
    GridGeometry g;
    g.dims = {48, 4, 4};
    Model m = Model::singleLevel("synth:test", g, b);
    for (uint32_t i = 0; i + 1 < n; ++i) {
        m.levels[0].edgeA.push_back(i + 1); // deliberately not canonical at level 0
        m.levels[0].edgeB.push_back(i);
    }
    std::vector<uint32_t> alive(n);
    for (uint32_t i = 0; i < n; ++i)
        alive[i] = i;
    for (int level = 1; level <= 5 && alive.size() > 4; ++level) {
        std::shuffle(alive.begin(), alive.end(), rng);
        const size_t removeCount = alive.size() / 3;
        std::vector<uint32_t> survivors(alive.begin() + long(removeCount), alive.end());
        for (size_t r = 0; r < removeCount; ++r) {
            const uint32_t v = alive[r];
            m.removedAtLevel[v] = uint16_t(level);
            m.parent[v] = survivors[rng() % survivors.size()];
        }
        alive = survivors;
        m.levels.push_back({});
        for (size_t i = 0; i < alive.size(); ++i)
            m.removedAtLevel[alive[i]] = uint16_t(level + 1);
        const Level& above = m.levels[size_t(level - 1)];
        EdgeList e = contractEdges(above.edgeA, above.edgeB, m.removedAtLevel, m.parent, level);
        Level& l = m.levels.back();
        l.edgeA = e.a;
        l.edgeB = e.b;
        if (perturb) {
            if (!l.edgeA.empty()) { // drop one edge, add one new one (reversed order)
                l.edgeA.erase(l.edgeA.begin());
                l.edgeB.erase(l.edgeB.begin());
            }
            l.edgeA.push_back(alive[0]);
            l.edgeB.push_back(alive[1]);
        }
        l.stats.primitives = uint32_t(alive.size());
    }
    return m;
}

std::string tmpPath(const char* name) {
    return "/tmp/k10_test_edges_" + std::to_string(getpid()) + name;
}

} // namespace

TEST_CASE("canonical edges: oriented, sorted, no loops or duplicates") {
    EdgeList e = canonicalEdges({3, 1, 2, 5, 1}, {1, 3, 2, 4, 3});
    CHECK(e.a == std::vector<uint32_t>{1, 4});
    CHECK(e.b == std::vector<uint32_t>{3, 5});
}

TEST_CASE("contraction replaces the balls removed at the level by their parents") {
    // Path 0-1-2-3; ball 1 removed at level 1 onto 2, ball 3 removed at level 2 (ignored here).
    std::vector<uint16_t> removedAt{3, 1, 3, 2};
    std::vector<uint32_t> parent{0, 2, 2, 2};
    EdgeList e = contractEdges({0, 1, 2}, {1, 2, 3}, removedAt, parent, 1);
    CHECK(e.a == std::vector<uint32_t>{0, 2});
    CHECK(e.b == std::vector<uint32_t>{2, 3});
}

TEST_CASE("edge differences apply back to the same edges") {
    for (uint32_t seed = 1; seed <= 20; ++seed) {
        std::mt19937 rng(seed);
        std::vector<uint32_t> a1, b1, a2, b2;
        for (int i = 0; i < 30; ++i) {
            a1.push_back(rng() % 12);
            b1.push_back(rng() % 12);
            a2.push_back(rng() % 12);
            b2.push_back(rng() % 12);
        }
        const EdgeList from = canonicalEdges(a1, b1), to = canonicalEdges(a2, b2);
        EdgeList added, dropped;
        edgeDifference(from, to, added, dropped);
        CHECK(applyEdgeDifference(from, added, dropped) == to);
        CHECK(added.size() + from.size() - dropped.size() == to.size());
    }
}

TEST_CASE("every level's edges survive the file, stored as differences from the contraction") {
    for (bool perturb : {false, true})
        for (uint32_t seed = 1; seed <= 5; ++seed) {
            Model m = randomPyramid(seed, perturb);
            const std::string path = tmpPath("_rt.k10");
            writeModel(m, path);
            Model r = readModel(path);
            REQUIRE(r.levels.size() == m.levels.size());
            CHECK(r.contentHash == m.contentHash);
            for (size_t l = 0; l < m.levels.size(); ++l) {
                CHECK(asSet(r.levels[l].edgeA, r.levels[l].edgeB) ==
                      asSet(m.levels[l].edgeA, m.levels[l].edgeB));
                CHECK(r.levels[l].edgeA.size() == m.levels[l].edgeA.size());
            }
            CHECK(r.levels[0].edgeA == m.levels[0].edgeA); // level 0 is stored as it is
            std::remove(path.c_str());
        }
}

TEST_CASE("a pure contraction costs no edges in the file") {
    Model m = randomPyramid(7, false), p = randomPyramid(7, true);
    const std::string a = tmpPath("_a.k10"), b = tmpPath("_b.k10");
    writeModel(m, a);
    writeModel(p, b);
    auto edgesStored = [](const std::string& path) {
        const int fd = ::open(path.c_str(), O_RDONLY);
        REQUIRE(fd >= 0);
        capnp::StreamFdMessageReader reader(fd);
        size_t stored = 0;
        auto levels = reader.getRoot<proto::Model>().getLevels();
        for (unsigned l = 1; l < levels.size(); ++l)
            stored += levels[l].getEdgeA().size() + levels[l].getDroppedA().size();
        ::close(fd);
        return stored;
    };
    CHECK(edgesStored(a) == 0);
    // One edge dropped and one added per level, unless the added one was already there.
    CHECK(edgesStored(b) >= p.levels.size() - 1);
    CHECK(edgesStored(b) <= 2 * (p.levels.size() - 1));
    std::remove(a.c_str());
    std::remove(b.c_str());
}

TEST_CASE("version 1 files (every level's full edge list) are still read") {
    Model m = randomPyramid(3, true);
    const std::string path = tmpPath("_v1.k10");
    writeModel(m, path); // version 2, levels >= 1 canonical in m now
    // Rewrite it as version 1 would have: the same content with every level's full edges.
    capnp::MallocMessageBuilder message;
    {
        const int fd = ::open(path.c_str(), O_RDONLY);
        REQUIRE(fd >= 0);
        capnp::StreamFdMessageReader reader(fd);
        message.setRoot(reader.getRoot<proto::Model>());
        ::close(fd);
    }
    auto root = message.getRoot<proto::Model>();
    root.setFormatVersion(1);
    for (unsigned l = 1; l < m.levels.size(); ++l) {
        auto level = root.getLevels()[l];
        auto ea = level.initEdgeA(unsigned(m.levels[l].edgeA.size()));
        auto eb = level.initEdgeB(unsigned(m.levels[l].edgeB.size()));
        for (unsigned e = 0; e < ea.size(); ++e) {
            ea.set(e, m.levels[l].edgeA[e]);
            eb.set(e, m.levels[l].edgeB[e]);
        }
        level.initDroppedA(0);
        level.initDroppedB(0);
    }
    auto rewrite = [&] {
        const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC);
        REQUIRE(fd >= 0);
        capnp::writeMessageToFd(fd, message);
        ::close(fd);
    };
    rewrite();
    Model read = readModel(path);
    CHECK(read.contentHash == m.contentHash);
    for (size_t l = 0; l < m.levels.size(); ++l)
        CHECK(read.levels[l].edgeA == m.levels[l].edgeA);
    // The same file claiming version 2 now means differences: its hash no longer matches.
    root.setFormatVersion(2);
    rewrite();
    CHECK_THROWS_AS(readModel(path), InputError);
    std::remove(path.c_str());
}
