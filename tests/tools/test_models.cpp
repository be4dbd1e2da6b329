#include "test_models.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace k10::test {
namespace {

GridGeometry cubeGrid(double lo, double hi, int n) {
    GridGeometry g;
    const double s = (hi - lo) / n;
    g.dims = {n, n, n};
    g.spacing = {s, s, s};
    g.origin = {lo + 0.5 * s, lo + 0.5 * s, lo + 0.5 * s};
    return g;
}

} // namespace

Model randomBallsModel(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), rr(0.6, 1.2);
    const double scale = 40.0 / std::cbrt(double(n));
    BallSet b;
    while (b.size() < n) {
        const double x = u(rng), y = u(rng), z = u(rng);
        if (x * x + y * y + z * z > 1)
            continue;
        b.push(float(40 * x), float(40 * y), float(40 * z), float(scale * rr(rng)));
    }
    return Model::singleLevel("bench:random" + std::to_string(n), cubeGrid(-50, 50, 100), b);
}

Model ringModel(size_t n) {
    BallSet b;
    for (size_t i = 0; i < n; ++i) {
        const double a = 2 * M_PI * double(i) / double(n);
        b.push(float(30 * std::cos(a)), float(30 * std::sin(a)), 0.0f,
               float(std::max(10.0, 30 * 2 * M_PI / double(n))));
    }
    return Model::singleLevel("bench:ring" + std::to_string(n), cubeGrid(-50, 50, 100), b);
}

} // namespace k10::test
