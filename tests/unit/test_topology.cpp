#include <doctest/doctest.h>

#include "k10/preprocess/topology.hpp"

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
