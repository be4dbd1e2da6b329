// Level errors: coverage, IoU and the exact grid Hausdorff distance on hand-made masks; select.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "k10/preprocess/export/error_plot.hpp"
#include "k10/preprocess/pyramid/level_error.hpp"
#include "k10/preprocess/pyramid/level_select.hpp"
#include "k10/util/input_error.hpp"
#include "pyramid_test_shapes.hpp"

using namespace k10;

TEST_CASE("level errors of a shifted and a truncated box") {
    const BinaryVolume obj =
        testshapes::fromPredicate(40, 30, 20, [](double x, double y, double z) {
            return x >= 5 && x < 25 && y >= 5 && y < 25 && z >= 5 && z < 15;
        });
    const LevelErrorMeter meter(obj);
    SUBCASE("identical") {
        const LevelStats s = meter.measure(obj.inside);
        CHECK(s.iou == 1.0);
        CHECK(s.coverage == 1.0);
        CHECK(s.hausdorffVox == 0.0);
        CHECK(s.b0 == 1);
        CHECK(s.b1 == 0);
    }
    SUBCASE("level sticks out by 7 voxels along x") {
        std::vector<uint8_t> level = obj.inside;
        for (int k = 5; k < 15; ++k)
            for (int j = 5; j < 25; ++j)
                for (int i = 25; i < 32; ++i)
                    level[obj.grid.index(i, j, k)] = 1;
        const LevelStats s = meter.measure(level);
        CHECK(s.coverage == 1.0);
        CHECK(s.iou == doctest::Approx(20.0 / 27.0));
        CHECK(s.hausdorffVox == doctest::Approx(7.0));
        CHECK(s.hausdorffRel == doctest::Approx(7.0 / obj.grid.diagonal()));
    }
    SUBCASE("level misses a corner block of 4 x 4 x 4") {
        std::vector<uint8_t> level = obj.inside;
        for (int k = 11; k < 15; ++k)
            for (int j = 21; j < 25; ++j)
                for (int i = 21; i < 25; ++i)
                    level[obj.grid.index(i, j, k)] = 0;
        const LevelStats s = meter.measure(level);
        CHECK(s.coverage == doctest::Approx(1.0 - 64.0 / 4000.0));
        // The farthest missed voxel (24,24,14) is 4 voxels from the nearest kept one (24,24,10).
        CHECK(s.hausdorffVox == doctest::Approx(4.0));
    }
    SUBCASE("a level with a tunnel has b1 = 1") {
        std::vector<uint8_t> level = obj.inside;
        for (int k = 5; k < 15; ++k)
            for (int j = 12; j < 16; ++j)
                for (int i = 12; i < 16; ++i)
                    level[obj.grid.index(i, j, k)] = 0;
        const LevelStats s = meter.measure(level);
        CHECK(s.b1 == 1);
    }
}

TEST_CASE("Hausdorff distance equals brute force on random objects and levels") {
    // Random unions of boxes; the level drops whole boxes (far misses, beyond the local search)
    // and adds others, on anisotropic grids whose objects touch the border.
    std::mt19937 rng(11);
    for (int trial = 0; trial < 12; ++trial) {
        GridGeometry g;
        g.dims = {int64_t(14 + rng() % 18), int64_t(14 + rng() % 18), int64_t(10 + rng() % 14)};
        g.spacing = {1.0, 0.5 + 0.25 * double(rng() % 4), 1.0 + 0.5 * double(rng() % 3)};
        BinaryVolume obj(g);
        std::vector<uint8_t> level(g.voxelCount(), 0);
        auto box = [&](std::vector<uint8_t>& m, uint8_t value) {
            int64_t lo[3], hi[3];
            for (int a = 0; a < 3; ++a) {
                lo[a] = int64_t(rng() % uint64_t(g.dims[a]));
                hi[a] = std::min<int64_t>(g.dims[a], lo[a] + 1 + int64_t(rng() % 12));
            }
            for (int64_t k = lo[2]; k < hi[2]; ++k)
                for (int64_t j = lo[1]; j < hi[1]; ++j)
                    for (int64_t i = lo[0]; i < hi[0]; ++i)
                        m[g.index(i, j, k)] = value;
        };
        for (int b = 0; b < 6; ++b)
            box(obj.inside, 1);
        level = obj.inside;
        for (int b = 0; b < 2; ++b)
            box(level, 0);
        box(level, 1);
        const LevelErrorMeter meter(obj);
        const LevelStats s = meter.measure(level, false);
        // Brute force: max over each set's voxels of the distance to the nearest voxel of the
        // other set.
        auto directed = [&](const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
            double worst = 0;
            for (int64_t k = 0; k < g.dims[2]; ++k)
                for (int64_t j = 0; j < g.dims[1]; ++j)
                    for (int64_t i = 0; i < g.dims[0]; ++i) {
                        if (!a[g.index(i, j, k)])
                            continue;
                        double best = 1e300;
                        for (int64_t z = 0; z < g.dims[2]; ++z)
                            for (int64_t y = 0; y < g.dims[1]; ++y)
                                for (int64_t x = 0; x < g.dims[0]; ++x)
                                    if (b[g.index(x, y, z)]) {
                                        const double dx = double(x - i) * g.spacing[0],
                                                     dy = double(y - j) * g.spacing[1],
                                                     dz = double(z - k) * g.spacing[2];
                                        best = std::min(best, dx * dx + dy * dy + dz * dz);
                                    }
                        worst = std::max(worst, best);
                    }
            return std::sqrt(worst);
        };
        bool anyLevel = false;
        for (uint8_t c : level)
            anyLevel = anyLevel || c;
        if (!anyLevel)
            continue;
        const double expected = std::max(directed(obj.inside, level), directed(level, obj.inside));
        CAPTURE(trial);
        CHECK(s.hausdorffRel * g.diagonal() == doctest::Approx(expected).epsilon(1e-5));
    }
}

TEST_CASE("select the coarsest level meeting a bound") {
    Model m;
    m.levels.resize(4);
    const double iou[4] = {0.99, 0.97, 0.95, 0.80}, hd[4] = {0.002, 0.006, 0.02, 0.05};
    for (int l = 0; l < 4; ++l) {
        m.levels[size_t(l)].stats.iou = iou[l];
        m.levels[size_t(l)].stats.hausdorffRel = hd[l];
        m.levels[size_t(l)].stats.measured = true;
    }
    CHECK(selectLevel(m, 0.96, std::nullopt) == 1);
    CHECK(selectLevel(m, 0.5, std::nullopt) == 3);
    CHECK(selectLevel(m, std::nullopt, 0.03) == 2);
    CHECK(selectLevel(m, 0.96, 0.004) == 0);
    CHECK(selectLevel(m, 0.999, std::nullopt) == -1);
    CHECK_THROWS_AS(selectLevel(m, 1.5, std::nullopt), InputError);
    CHECK_THROWS_AS(selectLevel(m, std::nullopt, -0.1), InputError);
    CHECK_THROWS_AS(selectLevel(m, std::nullopt, std::nullopt), InputError);
    const std::string json = levelFiguresJson(m);
    CHECK(json.find("\"iou_before_relax\"") != std::string::npos);
    CHECK_THROWS_AS(plotErrors(m, "/tmp/k10_plot.gif"), InputError);
}
