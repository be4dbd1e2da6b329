#include <doctest/doctest.h>

#include <random>

#include "k10/preprocess/skeleton/topology.hpp"
#include "volume_topology_counts.hpp"

using namespace k10;

namespace {
BinaryVolume box(int64_t n) {
    GridGeometry g;
    g.dims = {n, n, n};
    return BinaryVolume(g);
}
void fill(BinaryVolume& v, int64_t x0, int64_t x1, int64_t y0, int64_t y1, int64_t z0, int64_t z1,
          uint8_t value = 1) {
    for (int64_t k = z0; k < z1; ++k)
        for (int64_t j = y0; j < y1; ++j)
            for (int64_t i = x0; i < x1; ++i)
                v.at(i, j, k) = value;
}
} // namespace

TEST_CASE("Betti numbers of simple objects") {
    BinaryVolume v = box(12);
    fill(v, 2, 9, 2, 9, 2, 9);
    Topology t = bettiNumbers(v);
    CHECK(t.b0 == 1);
    CHECK(t.b1 == 0);
    CHECK(t.b2 == 0);
    // Drill a tunnel along z: a solid torus.
    fill(v, 4, 7, 4, 7, 0, 12, 0);
    t = bettiNumbers(v);
    CHECK(t.b0 == 1);
    CHECK(t.b1 == 1);
    CHECK(t.b2 == 0);
    // A second tunnel along x: genus 2... a cross of tunnels meeting makes b1 = 3 in a cube.
    BinaryVolume h = box(12);
    fill(h, 1, 11, 1, 11, 1, 11);
    fill(h, 4, 7, 4, 7, 4, 7, 0); // cavity
    t = bettiNumbers(h);
    CHECK(t.b0 == 1);
    CHECK(t.b1 == 0);
    CHECK(t.b2 == 1);
}

TEST_CASE("26-adjacency joins diagonal voxels, 6-adjacency separates background") {
    BinaryVolume v = box(4);
    v.at(1, 1, 1) = 1;
    v.at(2, 2, 2) = 1;
    Topology t = bettiNumbers(v);
    CHECK(t.b0 == 1);
    CHECK(t.b1 == 0);
    CHECK(t.b2 == 0);
    CHECK(countObjectComponents(v) == 1);
    BinaryVolume two = box(6);
    two.at(1, 1, 1) = 1;
    two.at(4, 4, 4) = 1;
    CHECK(bettiNumbers(two).b0 == 2);
    CHECK(eulerCharacteristic(two) == 2);
}

TEST_CASE("a ring of voxels in a plane has one tunnel") {
    BinaryVolume v = box(8);
    fill(v, 1, 6, 1, 6, 3, 4);
    fill(v, 2, 5, 2, 5, 3, 4, 0);
    const Topology t = bettiNumbers(v);
    CHECK(t.b0 == 1);
    CHECK(t.b1 == 1);
    CHECK(t.b2 == 0);
}

TEST_CASE("run-based component counts agree with a voxel flood fill on random volumes") {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 60; ++trial) {
        GridGeometry g;
        g.dims = {int64_t(3 + rng() % 14), int64_t(3 + rng() % 14), int64_t(3 + rng() % 14)};
        BinaryVolume v(g);
        const unsigned density = 25 + rng() % 50; // percent inside
        for (auto& c : v.inside)
            c = uint8_t(rng() % 100 < density);
        CAPTURE(trial);
        CHECK(countObjectComponents(v) == testing::objectComponents(v));
        // Reference b2: flood fill of the background of the volume grown by one background
        // layer, so the outside of the grid is one component.
        GridGeometry pg;
        pg.dims = {g.dims[0] + 2, g.dims[1] + 2, g.dims[2] + 2};
        BinaryVolume padded(pg);
        for (int64_t k = 0; k < g.dims[2]; ++k)
            for (int64_t j = 0; j < g.dims[1]; ++j)
                for (int64_t i = 0; i < g.dims[0]; ++i)
                    padded.at(i + 1, j + 1, k + 1) = v.at(i, j, k);
        const int b0 = testing::objectComponents(v);
        const int b2 = testing::backgroundComponents(padded) - 1;
        const int64_t chi = testing::eulerCharacteristic(v);
        CHECK(countBackgroundComponents(v) == b2 + 1);
        const Topology got = bettiNumbers(v);
        CHECK(got.b0 == b0);
        CHECK(got.b2 == b2);
        CHECK(got.b1 == int(b0 + b2 - chi));
        CHECK(eulerCharacteristic(v) == testing::eulerCharacteristic(v));
    }
}
