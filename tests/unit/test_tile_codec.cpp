// Tile encodings (k10/tile_codec.hpp): lossless round trips of every shape of tile, real
// compression on flat content, and hostile encoded tiles refused without a crash.
#include <doctest/doctest.h>

#include <random>

#include "k10/net/tile_codec.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/log_limiter.hpp"

using namespace k10;

namespace {

std::vector<uint8_t> shadedTile(int w, int h) {
    std::vector<uint8_t> px(size_t(3) * w * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            bool inside = (x - w / 2) * (x - w / 2) + (y - h / 2) * (y - h / 2) < w * h / 5;
            uint8_t* p = &px[(size_t(y) * w + x) * 3];
            p[0] = inside ? uint8_t(60 + x + y / 2) : 30;
            p[1] = inside ? uint8_t(50 + x / 2 + y) : 30;
            p[2] = inside ? uint8_t(90 + (x + y) / 3) : 40;
        }
    return px;
}

std::vector<uint8_t> noiseTile(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> px(size_t(3) * w * h);
    for (auto& b : px)
        b = uint8_t(rng());
    return px;
}

} // namespace

TEST_CASE("tile codec: every encoding round-trips exactly, whatever the tile") {
    for (TileEncoding e : {TileEncoding::Rgb8, TileEncoding::Lz4})
        for (auto [w, h] : {std::pair{1, 1}, {32, 32}, {64, 64}, {17, 5}, {1, 40}, {40, 1}})
            for (int kind = 0; kind < 2; ++kind) {
                auto raw = kind == 0 ? shadedTile(w, h) : noiseTile(w, h, uint32_t(w * h));
                std::vector<uint8_t> packed, back;
                encodeTile(e, raw.data(), w, h, packed);
                CHECK(packed.size() <= maxEncodedBytes(e, w, h));
                std::string problem;
                REQUIRE_MESSAGE(decodeTile(e, packed.data(), packed.size(), w, h, back, problem),
                                problem);
                CHECK(back == raw);
            }
}

TEST_CASE("tile codec: lz4 shrinks a tile of background and flat shading below a third") {
    auto raw = shadedTile(64, 64);
    for (size_t i = 0; i < raw.size(); i += 3) // flat-shaded object on a flat background
        if (raw[i] != 30)
            raw[i] = raw[i + 1] = raw[i + 2] = 200;
    std::vector<uint8_t> packed;
    encodeTile(TileEncoding::Lz4, raw.data(), 64, 64, packed);
    CHECK(packed.size() * 3 < raw.size());
    auto noise = noiseTile(64, 64, 1);
    encodeTile(TileEncoding::Lz4, noise.data(), 64, 64, packed);
    CHECK(packed.size() <= maxEncodedBytes(TileEncoding::Lz4, 64, 64));
}

TEST_CASE("tile codec: hostile encoded tiles are refused with a reason, never a crash") {
    auto raw = shadedTile(32, 32);
    std::vector<uint8_t> packed, out;
    encodeTile(TileEncoding::Lz4, raw.data(), 32, 32, packed);
    std::string problem;
    SUBCASE("wrong rectangle for a valid stream") {
        CHECK_FALSE(
            decodeTile(TileEncoding::Lz4, packed.data(), packed.size(), 32, 31, out, problem));
        CHECK_FALSE(
            decodeTile(TileEncoding::Lz4, packed.data(), packed.size(), 32, 33, out, problem));
        CHECK(!problem.empty());
    }
    SUBCASE("truncated at every length") {
        for (size_t n = 0; n < packed.size(); ++n) {
            problem.clear();
            bool ok = decodeTile(TileEncoding::Lz4, packed.data(), n, 32, 32, out, problem);
            CHECK_FALSE(ok);
            CHECK(!problem.empty());
        }
    }
    SUBCASE("bit flips and random garbage") {
        std::mt19937 rng(5);
        for (int i = 0; i < 3000; ++i) {
            std::vector<uint8_t> bad = packed;
            if (i % 2 == 0)
                bad[rng() % bad.size()] ^= uint8_t(1u << (rng() % 8));
            else
                bad = noiseTile(int(1 + rng() % 200), 1, uint32_t(i));
            problem.clear();
            bool ok = decodeTile(TileEncoding::Lz4, bad.data(), bad.size(), 32, 32, out, problem);
            // A flipped literal still decodes to 32x32 bytes (wrong pixels, same size): LZ4 has
            // no checksum, the size check is what guards the canvas.
            if (ok)
                CHECK(out.size() == raw.size());
            else
                CHECK(!problem.empty());
        }
    }
    SUBCASE("raw tiles of the wrong size and absurd rectangles") {
        CHECK_FALSE(
            decodeTile(TileEncoding::Rgb8, raw.data(), raw.size() - 1, 32, 32, out, problem));
        CHECK_FALSE(
            decodeTile(TileEncoding::Lz4, packed.data(), packed.size(), 0, 32, out, problem));
        CHECK_FALSE(decodeTile(TileEncoding::Lz4, packed.data(), packed.size(), 1 << 20, 1 << 20,
                               out, problem));
        CHECK_FALSE(
            decodeTile(TileEncoding(7), packed.data(), packed.size(), 32, 32, out, problem));
    }
}

TEST_CASE("tile codec: encoding lists for flags") {
    CHECK(parseEncodingList("lz4", "--encoding") ==
          std::vector{TileEncoding::Lz4, TileEncoding::Rgb8});
    CHECK(parseEncodingList("rgb8", "--encoding") == std::vector{TileEncoding::Rgb8});
    CHECK(parseEncodingList("rgb8,lz4", "--encodings") ==
          std::vector{TileEncoding::Rgb8, TileEncoding::Lz4});
    CHECK_THROWS_AS(parseEncodingList("zip", "--encoding"), InputError);
    CHECK_THROWS_AS(parseEncodingList("", "--encoding"), InputError);
}

TEST_CASE("log limiter: a burst, then one line per interval, counting what it held back") {
    LogLimiter limit(3, std::chrono::milliseconds(50));
    auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
    int allowed = 0;
    for (int i = 0; i < 100; ++i)
        allowed += limit.allow(t0 + std::chrono::milliseconds(i / 10)); // 10 ms in all
    CHECK(allowed == 3);
    CHECK_FALSE(limit.allow(t0 + std::chrono::milliseconds(49)));
    CHECK(limit.allow(t0 + std::chrono::milliseconds(51)));
    CHECK(limit.suppressed() == 98);
    CHECK_FALSE(limit.allow(t0 + std::chrono::milliseconds(60)));
    CHECK(limit.allow(t0 + std::chrono::milliseconds(200)));
    CHECK(limit.suppressed() == 1);
}
