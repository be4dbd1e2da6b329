#pragma once
// A set of balls as structure of arrays (physical units), the geometry every stage works on.
#include <cstddef>
#include <vector>

namespace k10 {

struct BallSet {
    std::vector<float> x, y, z, radius;
    std::vector<float> strength; // blob strength s_i; same length as x

    size_t size() const { return x.size(); }
    bool empty() const { return x.empty(); }
    void reserve(size_t n) {
        x.reserve(n);
        y.reserve(n);
        z.reserve(n);
        radius.reserve(n);
        strength.reserve(n);
    }
    void push(float cx, float cy, float cz, float r, float s = 1.0f) {
        x.push_back(cx);
        y.push_back(cy);
        z.push_back(cz);
        radius.push_back(r);
        strength.push_back(s);
    }
};

} // namespace k10
