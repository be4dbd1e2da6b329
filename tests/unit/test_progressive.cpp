// Progressive antialiasing in the display (FrameCanvas::startPass) and the look on the wire
// (writeLook / readLook): the canvas fed sample passes tile by tile, in any order, ends on the
// bytes of renderFrameSamples; a look survives the wire and a hostile one is refused.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "k10/display/frame_canvas.hpp"
#include "k10/net/message_codec.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/server/tile_plan.hpp"
#include "k10/view/look_parse.hpp"
#include "k10/view/sample_pass.hpp"

using namespace k10;

namespace {

Model ringModel() {
    BallSet b;
    for (int i = 0; i < 16; ++i) {
        const double a = 2 * M_PI * i / 16;
        b.push(float(2.0 * std::cos(a)), float(2.0 * std::sin(a)), 0.3f * float(i % 3), 0.55f);
    }
    GridGeometry g;
    const double s = 6.0 / 32;
    g.dims = {32, 32, 32};
    g.spacing = {s, s, s};
    g.origin = {-3 + 0.5 * s, -3 + 0.5 * s, -3 + 0.5 * s};
    return Model::singleLevel("test:ring", g, b);
}

} // namespace

TEST_CASE("the canvas summing sample passes tile by tile converges to renderFrameSamples") {
    const Model model = ringModel();
    auto level = prepareLevel(model, 0);
    FrameSettings fs;
    fs.width = 70;
    fs.height = 45;
    fs.view = ViewSpec{35, 25, 2.4};
    parseBackground("sky:navy", fs.look);
    fs.look.light = parseLight("50,20");
    const int samples = 5;
    const std::vector<TileRect> tiles = planTiles(fs.width, fs.height, 16);
    FrameCanvas canvas;
    std::mt19937 rng(7);
    for (int pass = 0; pass < samples; ++pass) {
        if (pass == 0)
            REQUIRE(canvas.start(fs.width, fs.height, uint32_t(tiles.size())));
        else
            REQUIRE(canvas.startPass(pass, uint32_t(tiles.size())));
        CHECK(canvas.pass() == pass);
        std::vector<size_t> order(tiles.size());
        for (size_t i = 0; i < order.size(); ++i)
            order[i] = i;
        std::shuffle(order.begin(), order.end(), rng); // tiles arrive in any order
        FrameSettings s = fs;
        s.samplePass = pass;
        for (size_t i : order) {
            Pixels px(size_t(3) * tiles[i].width * tiles[i].height);
            renderTile(*level, s, tiles[i], px);
            REQUIRE(canvas.paste(tiles[i], px.data(), px.size()));
        }
        REQUIRE(canvas.complete());
        CHECK(canvas.pixels() == renderFrameSamples(*level, fs, pass + 1));
    }
}

TEST_CASE("a later sample pass needs the complete pass before it") {
    FrameCanvas canvas;
    CHECK_FALSE(canvas.startPass(1, 4)); // nothing on the canvas
    REQUIRE(canvas.start(8, 8, 2));
    CHECK_FALSE(canvas.startPass(1, 2)); // pass 0 not complete
    Pixels half(size_t(3) * 8 * 4, 200);
    REQUIRE(canvas.paste(TileRect{0, 0, 8, 4}, half.data(), half.size()));
    REQUIRE(canvas.paste(TileRect{0, 4, 8, 4}, half.data(), half.size()));
    CHECK_FALSE(canvas.startPass(2, 2)); // passes come in order
    REQUIRE(canvas.startPass(1, 2));
    CHECK_FALSE(canvas.paste(TileRect{4, 4, 8, 4}, half.data(), half.size())); // outside
    Pixels dark(size_t(3) * 8 * 4, 0);
    REQUIRE(canvas.paste(TileRect{0, 0, 8, 4}, dark.data(), dark.size()));
    // The mean of 200 and 0 in linear light, gamma-encoded: brighter than the byte mean.
    CHECK(canvas.pixels()[0] > 100);
    CHECK(canvas.pixels()[0] < 200);
    CHECK(canvas.pixels()[3 * 8 * 4] == 200); // the lower half still shows pass 0
    // A new frame starts over at pass 0.
    REQUIRE(canvas.start(8, 8, 1));
    CHECK(canvas.pass() == 0);
}

TEST_CASE("the look travels the wire and a hostile one is refused") {
    LookSpec look;
    look.albedo = parseObjectColour("#3366cc");
    parseBackground("white:navy", look);
    look.light = parseLight("-120,45");
    OutgoingMessage m;
    auto job = m.body().initTileJobs().initJobs(1)[0];
    writeLook(job.initLook(), look);
    zmq::message_t wire = m.toZmq();
    IncomingMessage in(wire);
    auto read = in.envelope().getBody().getTileJobs().getJobs()[0];
    REQUIRE(read.hasLook());
    CHECK(readLook(read.getLook()) == look);

    auto hostile = [](auto edit) {
        OutgoingMessage out;
        auto l = out.body().initTileJobs().initJobs(1)[0].initLook();
        writeLook(l, LookSpec{});
        edit(l);
        zmq::message_t w = out.toZmq();
        IncomingMessage msg(w);
        return readLook(msg.envelope().getBody().getTileJobs().getJobs()[0].getLook());
    };
    CHECK_NOTHROW(hostile([](proto::Look::Builder) {}));
    CHECK_THROWS_AS(hostile([](proto::Look::Builder l) { l.setAlbedoG(1.5); }), DecodeError);
    CHECK_THROWS_AS(hostile([](proto::Look::Builder l) { l.setAlbedoR(std::nan("")); }),
                    DecodeError);
    CHECK_THROWS_AS(hostile([](proto::Look::Builder l) { l.setBackgroundTop(0x1000000u); }),
                    DecodeError);
    CHECK_THROWS_AS(hostile([](proto::Look::Builder l) { l.setLight(3); }), DecodeError);
    CHECK_THROWS_AS(hostile([](proto::Look::Builder l) {
                        l.setLight(2);
                        l.setLightElevationDeg(91);
                    }),
                    DecodeError);
    CHECK_THROWS_AS(hostile([](proto::Look::Builder l) { l.setLightAzimuthDeg(INFINITY); }),
                    DecodeError);
}
