// k10-bench-tile-codec: lossless tile compression on rendered tiles. Renders views of a model
// tile by tile (one thread, the way a client renders a tile) and, for every tile, compresses and
// decompresses it with each candidate: LZ4 and zstd, on the raw RGB8 bytes and after a
// left-neighbour delta (PNG's "sub" filter), and with k10's own tile codec (the wire's lz4).
// Prints, per candidate, the ratio (encoded over raw bytes), bytes per frame, and the codec's cost
// (compress + decompress) as a share of the tiles' render time. Targets (issue 17): encoded <= 1/3
// of raw, codec <= 5 % of render.
//   k10-bench-tile-codec MODEL.k10 [--level L | --max-balls N] [--size 1920x1080] [--tile 32]
//                        [--views AZ,EL,DIST;AZ,EL,DIST...] [--repeats R]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <lz4.h>
#include <string>
#include <vector>
#include <zstd.h>

#include "k10/model/model_reader.hpp"
#include "k10/net/tile_codec.hpp"
#include "k10/render/tile_renderer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/timer.hpp"
#include "k10/view/view_parse.hpp"

using namespace k10;

namespace {

// Each byte minus the same channel of the pixel on its left, row by row (and its inverse).
void deltaFilterRows(const uint8_t* rgb, uint8_t* out, int width, int height) {
    const size_t stride = size_t(3) * size_t(width);
    for (int y = 0; y < height; ++y) {
        const uint8_t* in = rgb + stride * size_t(y);
        uint8_t* o = out + stride * size_t(y);
        for (size_t i = 0; i < stride; ++i)
            o[i] = i < 3 ? in[i] : uint8_t(in[i] - in[i - 3]);
    }
}
void undoDeltaFilterRows(uint8_t* data, int width, int height) {
    const size_t stride = size_t(3) * size_t(width);
    for (int y = 0; y < height; ++y)
        for (size_t i = 3; i < stride; ++i)
            data[stride * size_t(y) + i] =
                uint8_t(data[stride * size_t(y) + i] + data[stride * size_t(y) + i - 3]);
}

struct Candidate {
    std::string name;
    bool delta;
    int zstdLevel; // 0: LZ4, -1: k10's tile codec
    size_t encoded = 0;
    double codecMs = 0;
};

// Compresses and decompresses one tile; returns the encoded size and adds the time to codecMs.
size_t runCandidate(Candidate& c, const Pixels& raw, int width, std::vector<uint8_t>& work,
                    std::vector<uint8_t>& packed, std::vector<uint8_t>& back) {
    Timer t;
    if (c.zstdLevel < 0) {
        int h = int(raw.size() / (3 * size_t(width)));
        encodeTile(TileEncoding::Lz4, raw.data(), width, h, packed);
        std::string problem;
        if (!decodeTile(TileEncoding::Lz4, packed.data(), packed.size(), width, h, back, problem))
            throw std::runtime_error("tile codec: " + problem);
        c.codecMs += t.elapsedMs();
        if (back != raw)
            throw std::runtime_error(c.name + " did not round-trip a tile");
        return packed.size();
    }
    const uint8_t* src = raw.data();
    if (c.delta) {
        work.resize(raw.size());
        deltaFilterRows(raw.data(), work.data(), width, int(raw.size() / (3 * size_t(width))));
        src = work.data();
    }
    size_t n = 0;
    if (c.zstdLevel == 0) {
        packed.resize(size_t(LZ4_compressBound(int(raw.size()))));
        n = size_t(LZ4_compress_default(reinterpret_cast<const char*>(src),
                                        reinterpret_cast<char*>(packed.data()), int(raw.size()),
                                        int(packed.size())));
        back.resize(raw.size());
        LZ4_decompress_safe(reinterpret_cast<const char*>(packed.data()),
                            reinterpret_cast<char*>(back.data()), int(n), int(back.size()));
    } else {
        packed.resize(ZSTD_compressBound(raw.size()));
        n = ZSTD_compress(packed.data(), packed.size(), src, raw.size(), c.zstdLevel);
        back.resize(raw.size());
        ZSTD_decompress(back.data(), back.size(), packed.data(), n);
    }
    if (c.delta)
        undoDeltaFilterRows(back.data(), width, int(raw.size() / (3 * size_t(width))));
    c.codecMs += t.elapsedMs();
    if (back != raw)
        throw std::runtime_error(c.name + " did not round-trip a tile");
    return n;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Lossless compression of rendered tiles: ratio and cost against render time"};
    std::string modelPath, sizeText = "1920x1080",
                           viewsText = "0,20,3;90,20,3;180,20,3;270,20,3;30,10,1.8";
    int level = -1, maxBalls = 1000, tile = 32, repeats = 1;
    app.add_option("model", modelPath, "model file (e.g. the bunny at 256)")->required();
    app.add_option("--level", level, "level to render (default: the first with <= --max-balls)");
    app.add_option("--max-balls", maxBalls)->capture_default_str();
    app.add_option("--size", sizeText)->capture_default_str();
    app.add_option("--tile", tile)->capture_default_str();
    app.add_option("--views", viewsText, "views separated by ';'")->capture_default_str();
    app.add_option("--repeats", repeats, "codec passes per tile (timing)")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    setupLogging("k10-bench-tile-codec", true);
    try {
        Model model = readModel(modelPath);
        if (level < 0) {
            level = model.levelCount() - 1;
            for (int l = 0; l < model.levelCount(); ++l)
                if (model.levels[size_t(l)].stats.primitives <= uint32_t(maxBalls)) {
                    level = l;
                    break;
                }
        }
        auto prepared = prepareLevel(model, level);
        FrameSettings s;
        parseSize(sizeText, s.width, s.height);
        s.level = level;
        std::vector<ViewSpec> views;
        for (size_t p = 0; p <= viewsText.size();) {
            size_t q = viewsText.find(';', p);
            if (q == std::string::npos)
                q = viewsText.size();
            views.push_back(parseView(viewsText.substr(p, q - p)));
            p = q + 1;
        }
        std::vector<Candidate> cands = {
            {"k10 tile codec", false, -1}, {"lz4", false, 0},
            {"lz4 + delta", true, 0},      {"zstd -1", false, 1},
            {"zstd -1 + delta", true, 1},  {"zstd -3 + delta", true, 3}};
        std::vector<uint8_t> work, packed, back;
        double renderMs = 0;
        size_t rawBytes = 0, tiles = 0;
        for (const ViewSpec& v : views) {
            s.view = v;
            for (int y = 0; y < s.height; y += tile)
                for (int x = 0; x < s.width; x += tile) {
                    TileRect r{x, y, std::min(tile, s.width - x), std::min(tile, s.height - y)};
                    Pixels px;
                    Timer t;
                    renderTile(*prepared, s, r, px);
                    renderMs += t.elapsedMs();
                    rawBytes += px.size();
                    ++tiles;
                    for (Candidate& c : cands)
                        for (int k = 0; k < repeats; ++k) {
                            size_t n = runCandidate(c, px, r.width, work, packed, back);
                            if (k == 0)
                                c.encoded += n;
                        }
                }
        }
        std::printf("%s level %d (%u balls), %dx%d, %d views, %zu tiles of %dx%d: render %.3f ms "
                    "per tile (1 thread), raw %.0f bytes per frame\n",
                    modelPath.c_str(), level, model.levels[size_t(level)].stats.primitives, s.width,
                    s.height, int(views.size()), tiles, tile, tile, renderMs / tiles,
                    double(rawBytes) / views.size());
        for (const Candidate& c : cands) {
            double codec = c.codecMs / repeats;
            std::printf("  %-16s ratio %.3f (1/%.1f), %9.0f bytes per frame, compress + "
                        "decompress %.4f ms per tile = %.2f %% of render time\n",
                        c.name.c_str(), double(c.encoded) / rawBytes,
                        double(rawBytes) / double(c.encoded), double(c.encoded) / views.size(),
                        codec / tiles, 100.0 * codec / renderMs);
        }
        return 0;
    } catch (const InputError& e) {
        std::fprintf(stderr, "k10-bench-tile-codec: %s\n", e.what());
        return 2;
    }
}
