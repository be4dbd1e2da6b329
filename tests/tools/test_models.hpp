#pragma once
// Generated models for tests and benchmarks: no preprocess run, just balls in a cube grid.
#include <cstddef>
#include <cstdint>

#include "k10/model/model.hpp"

namespace k10::test {

// N balls in a sphere of radius 40 (grid [-50, 50]^3), radii scaled with N^(-1/3) so the
// overlap between neighbours stays the same whatever N.
Model randomBallsModel(size_t n, uint32_t seed);

// A ring (torus) of N balls: ring radius 30, tube radius 10, in the xy plane.
Model ringModel(size_t n);

} // namespace k10::test
