#include <doctest/doctest.h>

#include <cmath>
#include <set>

#include "k10/render/frame_renderer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/view/look_parse.hpp"
#include "k10/view/palette.hpp"
#include "k10/view/sample_pass.hpp"

using namespace k10;

namespace {

Model ringModel() {
    BallSet b;
    for (int i = 0; i < 24; ++i) {
        const double a = 2 * M_PI * i / 24;
        b.push(float(2.0 * std::cos(a)), float(2.0 * std::sin(a)), 0.0f, 0.5f);
    }
    GridGeometry g;
    const double s = 6.0 / 32;
    g.dims = {32, 32, 32};
    g.spacing = {s, s, s};
    g.origin = {-3 + 0.5 * s, -3 + 0.5 * s, -3 + 0.5 * s};
    return Model::singleLevel("test:ring", g, b);
}

FrameSettings smallFrame() {
    FrameSettings fs;
    fs.width = 61;
    fs.height = 37;
    fs.view = ViewSpec{40, 35, 2.2};
    return fs;
}

size_t differingBytes(const Pixels& a, const Pixels& b) {
    size_t n = 0;
    for (size_t i = 0; i < a.size(); ++i)
        n += a[i] != b[i];
    return n;
}

} // namespace

TEST_CASE("sample offsets: pass 0 is the centre, others jittered inside the pixel") {
    double ox, oy;
    sampleOffset(0, 5, 9, ox, oy);
    CHECK(ox == 0.5);
    CHECK(oy == 0.5);
    std::set<std::pair<double, double>> seen;
    for (int pass = 1; pass < 64; ++pass)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                sampleOffset(pass, x, y, ox, oy);
                CHECK(ox >= 0.0);
                CHECK(ox < 1.0);
                CHECK(oy >= 0.0);
                CHECK(oy < 1.0);
                seen.insert({ox, oy});
                double ox2, oy2;
                sampleOffset(pass, x, y, ox2, oy2); // deterministic
                CHECK(ox2 == ox);
                CHECK(oy2 == oy);
            }
    CHECK(seen.size() == 63 * 16); // no two pixels or passes share a point
    // The passes of one pixel cover it evenly: every quarter of the pixel gets 16 of 64 points
    // (give or take the Halton sequence's discrepancy).
    int quarter[4] = {0, 0, 0, 0};
    for (int pass = 1; pass <= 64; ++pass) {
        sampleOffset(pass, 3, 7, ox, oy);
        ++quarter[(ox >= 0.5) + 2 * (oy >= 0.5)];
    }
    for (int q : quarter) {
        CHECK(q >= 12);
        CHECK(q <= 20);
    }
}

TEST_CASE("one pass resolves to its own bytes, and the mean is taken in linear light") {
    SampleSum sum(256, 1);
    Pixels row(256 * 3);
    for (int i = 0; i < 256 * 3; ++i)
        row[size_t(i)] = uint8_t(i / 3);
    sum.addFrame(row);
    CHECK(sum.resolve(1) == row);
    // Black and white average to mid-grey in linear light: 0.5^(1/2.2) * 255 = 186.
    SampleSum bw(1, 1);
    bw.addFrame(Pixels{0, 0, 0});
    bw.addFrame(Pixels{255, 255, 255});
    CHECK(bw.resolve(2) == Pixels{186, 186, 186});
    // The same value added N times gives it back.
    SampleSum same(1, 1);
    for (int i = 0; i < kMaxSamples; ++i)
        same.addFrame(Pixels{7, 100, 254});
    CHECK(same.resolve(kMaxSamples) == Pixels{7, 100, 254});
}

TEST_CASE("N accumulated passes are exactly the --samples N frame, on any thread count") {
    const Model m = ringModel();
    const auto L = prepareLevel(m, 0);
    for (RenderMode mode : {RenderMode::Blend, RenderMode::Union}) {
        FrameSettings fs = smallFrame();
        fs.mode = mode;
        const int N = 5;
        setThreadCount(1);
        const Pixels one = renderFrameSamples(*L, fs, N);
        setThreadCount(2);
        const Pixels two = renderFrameSamples(*L, fs, N);
        setThreadCount(0);
        CHECK(one == two);
        // Passes sent one at a time, tile by tile in a scattered order (as the cluster's
        // display would get them), summed by the display's accumulator.
        SampleSum sum(fs.width, fs.height);
        for (int pass = N - 1; pass >= 0; --pass) {
            FrameSettings s = fs;
            s.samplePass = pass;
            for (const TileRect& r :
                 {TileRect{0, 0, 61, 20}, TileRect{20, 20, 41, 17}, TileRect{0, 20, 20, 17}}) {
                Pixels tile;
                renderTile(*L, s, r, tile);
                sum.addTile(r, tile);
            }
        }
        CHECK(sum.resolve(N) == one);
        // One sample is the frame without antialiasing; more samples change the silhouette
        // pixels only (the antialiasing is not a no-op).
        const Pixels plain = renderFrame(*L, fs);
        CHECK(renderFrameSamples(*L, fs, 1) == plain);
        const size_t changed = differingBytes(one, plain);
        CHECK(changed > 30);
        CHECK(changed < plain.size() / 2);
    }
    FrameSettings fs = smallFrame();
    CHECK_THROWS_AS(renderFrameSamples(*L, fs, 0), InputError);
    CHECK_THROWS_AS(renderFrameSamples(*L, fs, kMaxSamples + 1), InputError);
    fs.samplePass = -1;
    Pixels tile;
    CHECK_THROWS_AS(renderTile(*L, fs, TileRect{0, 0, 4, 4}, tile), InputError);
}

TEST_CASE("look options: defaults are today's image, each option changes it") {
    const Model m = ringModel();
    const auto L = prepareLevel(m, 0);
    FrameSettings fs = smallFrame();
    const Pixels base = renderFrame(*L, fs);
    // The default look is the palette's background and the clay colour.
    CHECK(base[0] == kBackground[0]);
    CHECK(base[1] == kBackground[1]);
    CHECK(base[2] == kBackground[2]);
    FrameSettings clay = fs;
    clay.look.albedo = parseObjectColour("clay");
    parseBackground("slate", clay.look);
    clay.look.light = parseLight("camera");
    CHECK(renderFrame(*L, clay) == base);

    FrameSettings red = fs;
    red.look.albedo = parseObjectColour("#ff0000");
    const Pixels redPx = renderFrame(*L, red);
    size_t object = 0, redder = 0;
    for (size_t i = 0; i < base.size(); i += 3)
        if (base[i] != kBackground[0] || base[i + 1] != kBackground[1]) {
            ++object;
            redder += redPx[i + 1] <= base[i + 1] && redPx[i + 2] <= base[i + 2];
        }
    CHECK(object > 100);
    CHECK(redder == object);

    FrameSettings grad = fs;
    parseBackground("white:black", grad.look);
    const Pixels g = renderFrame(*L, grad);
    CHECK(g[0] == 255);          // top-left: the top colour
    CHECK(g[g.size() - 3] == 0); // bottom-right: the bottom colour
    for (const char* light : {"headlight", "120,45"}) {
        FrameSettings lit = fs;
        lit.look.light = parseLight(light);
        CHECK(differingBytes(renderFrame(*L, lit), base) > 100);
    }
    // Masks ignore the look.
    FrameSettings mask = fs, maskLook = red;
    mask.mask = maskLook.mask = true;
    CHECK(renderFrame(*L, mask) == renderFrame(*L, maskLook));
}

TEST_CASE("look flags: bad names are input errors") {
    CHECK_THROWS_AS(parseObjectColour("mauve-ish"), InputError);
    CHECK_THROWS_AS(parseObjectColour("#12345"), InputError);
    CHECK_THROWS_AS(parseObjectColour("#12345g"), InputError);
    CHECK_THROWS_AS(parseLight("sun"), InputError);
    CHECK_THROWS_AS(parseLight("10,100"), InputError);
    CHECK_THROWS_AS(parseLight("10,nan"), InputError);
    LookSpec look;
    CHECK_THROWS_AS(parseBackground("white:nothing", look), InputError);
    CHECK_THROWS_AS(parseSamples(0), InputError);
    CHECK_THROWS_AS(parseSamples(kMaxSamples + 1), InputError);
    CHECK(parseSamples(4) == 4);
    const LinearRgb grey = parseObjectColour("GREY");
    CHECK(grey.r == grey.g);
    CHECK(grey.r > 0.3);
    CHECK(grey.r < 0.4);
}
