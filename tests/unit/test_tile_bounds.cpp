// Tile rectangles from the network are checked in 64 bits: x0 near INT_MAX must not pass a bounds
// check by overflow (regression: the display's paste and the client's job check both did).
#include <doctest/doctest.h>

#include <climits>

#include "k10/display/frame_canvas.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/render/tile_renderer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/view/render_types.hpp"

using namespace k10;

TEST_CASE("TileRect::fitsIn refuses rectangles whose end overflows an int") {
    CHECK(TileRect{0, 0, 64, 64}.fitsIn(64, 64));
    CHECK(TileRect{32, 16, 32, 48}.fitsIn(64, 64));
    CHECK_FALSE(TileRect{33, 0, 32, 64}.fitsIn(64, 64));
    CHECK_FALSE(TileRect{INT_MAX - 10, 0, 64, 8}.fitsIn(64, 64));
    CHECK_FALSE(TileRect{0, INT_MAX, 8, INT_MAX}.fitsIn(64, 64));
    CHECK_FALSE(TileRect{-1, 0, 8, 8}.fitsIn(64, 64));
    CHECK_FALSE(TileRect{0, 0, 0, 8}.fitsIn(64, 64));
    CHECK_FALSE(TileRect{0, 0, INT_MIN, 8}.fitsIn(64, 64));
}

TEST_CASE("the display's canvas refuses a tile whose x0 is near INT_MAX") {
    FrameCanvas canvas;
    REQUIRE(canvas.start(64, 32, 2));
    const std::vector<uint8_t> rgb(size_t(3) * 16 * 16, 200);
    CHECK_FALSE(canvas.paste(TileRect{INT_MAX - 8, 0, 16, 16}, rgb.data(), rgb.size()));
    CHECK_FALSE(canvas.paste(TileRect{0, INT_MAX - 8, 16, 16}, rgb.data(), rgb.size()));
    CHECK_FALSE(canvas.paste(TileRect{0, 0, 16, 16}, rgb.data(), rgb.size() - 1));
    CHECK(canvas.received() == 0);
    CHECK(canvas.paste(TileRect{48, 16, 16, 16}, rgb.data(), rgb.size()));
    CHECK(canvas.pixels()[(size_t(31) * 64 + 63) * 3] == 200);
    CHECK(canvas.received() == 1);
}

TEST_CASE("the display's canvas refuses absurd frame sizes without allocating") {
    FrameCanvas canvas;
    CHECK_FALSE(canvas.start(100000, 100000, 1));
    CHECK_FALSE(canvas.start(0, 10, 1));
    CHECK_FALSE(canvas.start(-5, 10, 1));
    CHECK(canvas.width() == 0);
    CHECK(canvas.start(16, 8, 1));
    CHECK(canvas.pixels().size() == size_t(3) * 16 * 8);
}

TEST_CASE("renderTile refuses a job rectangle whose end overflows an int") {
    BallSet balls;
    balls.x = {0};
    balls.y = {0};
    balls.z = {0};
    balls.radius = {1};
    balls.strength = {1};
    GridGeometry g;
    g.dims = {8, 8, 8};
    g.spacing = {0.5, 0.5, 0.5};
    g.origin = {-2, -2, -2};
    BlendKernel kernel;
    kernel.radiusFactor = 1.3;
    kernel.threshold = 0.5;
    const auto level = prepareBalls(balls, kernel, g);
    FrameSettings s;
    s.width = 64;
    s.height = 64;
    Pixels out;
    CHECK_THROWS_AS(renderTile(*level, s, TileRect{INT_MAX - 4, 0, 16, 16}, out), InputError);
    CHECK_THROWS_AS(renderTile(*level, s, TileRect{0, INT_MAX - 4, 16, 16}, out), InputError);
    renderTile(*level, s, TileRect{48, 48, 16, 16}, out);
    CHECK(out.size() == size_t(3) * 16 * 16);
}
