// The display's frame-budget level of detail (k10/display/level_budget.hpp), driven by a
// simulated cluster whose frame time follows pixels and primitives.
#include <doctest/doctest.h>

#include <cmath>

#include "k10/display/level_budget.hpp"

using namespace k10;

namespace {

// A bunny-like pyramid: each level keeps 70 % of the previous one.
std::vector<uint32_t> pyramid() {
    std::vector<uint32_t> p{12000};
    while (p.back() > 40)
        p.push_back(uint32_t(p.back() * 0.7));
    return p;
}

struct Cluster {
    std::vector<uint32_t> primitives;
    double msPerPixel = 1e-4, overheadMs = 0;
    double noise = 0; // relative, alternating sign frame to frame
    int frame = 0;
    double ms(const BudgetChoice& c, double fullPixels) {
        const double n = primitives[size_t(std::floor(c.level))];
        const double sign = (frame++ % 2) ? 1.0 : -1.0;
        return (overheadMs +
                msPerPixel * fullPixels * c.scale * c.scale * std::log2(2 + n) / 14.0) *
               (1.0 + sign * noise);
    }
};

// Drives `frames` moving frames; returns the choices made.
std::vector<BudgetChoice> drive(LevelBudget& b, Cluster& c, double pixels, int frames) {
    std::vector<BudgetChoice> out;
    for (int i = 0; i < frames; ++i) {
        const BudgetChoice ch = b.moving(pixels);
        b.observe(ch, pixels, c.ms(ch, pixels));
        out.push_back(ch);
    }
    return out;
}

int changes(const std::vector<BudgetChoice>& v, size_t from) {
    int n = 0;
    for (size_t i = from + 1; i < v.size(); ++i)
        n += !(v[i] == v[i - 1]);
    return n;
}

} // namespace

TEST_CASE("level budget: the quality path runs from full to coarsest and smallest") {
    LevelBudget b({}, pyramid());
    b.setUserLevel(1.5);
    CHECK(b.choiceAt(1.0) == BudgetChoice{1.5, 1.0});
    CHECK(b.choiceAt(0.0).level == b.maxLevel());
    CHECK(b.choiceAt(0.0).scale == doctest::Approx(0.125));
    BudgetChoice prev = b.choiceAt(1.0);
    for (int i = 99; i >= 0; --i) {
        const BudgetChoice c = b.choiceAt(i / 100.0);
        CHECK(c.level >= prev.level);
        CHECK(c.scale <= prev.scale);
        prev = c;
    }
    CHECK(b.still() == BudgetChoice{1.5, 1.0});
    b.setUserLevel(1e9);
    CHECK(b.userLevel() == b.maxLevel());
}

TEST_CASE("level budget: a slow cluster settles within the budget and stays there") {
    Cluster c{pyramid()};
    const double pixels = 1920.0 * 1080.0;
    LevelBudget b({.fps = 30}, c.primitives);
    const auto v = drive(b, c, pixels, 60);
    // Full quality would take far more than 33 ms.
    CHECK(c.ms(b.still(), pixels) > 100);
    const BudgetChoice last = v.back();
    const double ms = c.ms(last, pixels);
    CHECK(ms <= 1000.0 / 30 * 1.05);
    CHECK(ms >= 1000.0 / 30 * 0.5); // and it does not give away most of the budget
    CHECK(changes(v, 30) == 0);     // settled: the same choice frame after frame
}

TEST_CASE("level budget: a fast cluster keeps full quality while moving") {
    Cluster c{pyramid(), 1e-7};
    LevelBudget b({.fps = 30}, c.primitives);
    const auto v = drive(b, c, 512.0 * 512.0, 30);
    CHECK(v.back() == b.still());
}

TEST_CASE("level budget: noisy frame times and a fixed overhead do not make it oscillate") {
    Cluster c{pyramid(), 1e-4, 6.0, 0.15};
    LevelBudget b({.fps = 20}, c.primitives);
    const auto v = drive(b, c, 1024.0 * 768.0, 80);
    CHECK(changes(v, 40) <= 2);
    for (size_t i = 40; i < v.size(); ++i)
        CHECK(c.ms(v[i], 1024.0 * 768.0) < 1000.0 / 20 * 1.3);
}

TEST_CASE("level budget: a slowdown is answered within a few frames, a speed-up gradually") {
    Cluster c{pyramid()};
    const double pixels = 1280.0 * 720.0;
    LevelBudget b({.fps = 30}, c.primitives);
    drive(b, c, pixels, 40);
    const double before = b.quality();
    c.msPerPixel *= 4; // another user joined the cluster
    drive(b, c, pixels, 4);
    CHECK(b.quality() < before);
    CHECK(c.ms(b.moving(pixels), pixels) < 1000.0 / 30 * 1.5);
    c.msPerPixel /= 4;
    const auto up = drive(b, c, pixels, 40);
    CHECK(b.quality() == doctest::Approx(before).epsilon(0.1));
    // Each step back up closes at most the gain's share of the gap (no jump to full quality).
    for (size_t i = 1; i < up.size(); ++i)
        CHECK(up[i].scale <= up[i - 1].scale + 0.5 * 1.0);
}
