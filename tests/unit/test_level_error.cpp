// Level errors: coverage, IoU and the exact grid Hausdorff distance on hand-made masks; select.
#include <doctest/doctest.h>

#include "k10/input_error.hpp"
#include "k10/preprocess/error_plot.hpp"
#include "k10/preprocess/level_error.hpp"
#include "k10/preprocess/level_select.hpp"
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
