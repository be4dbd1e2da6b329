// Writes the committed seeds of fuzz_message and fuzz_tile_paste (corpus/message/,
// corpus/tile_paste/): one Envelope of each common kind, as the peers send them. Built on
// demand only (target make_seeds, not part of the CI run): the seeds are committed.
#include <cstdio>
#include <string>

#include "k10/net/message_codec.hpp"

namespace {

void put(const std::string& path, const void* data, size_t size, const std::string& prefix = "") {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) {
        std::perror(path.c_str());
        std::exit(1);
    }
    std::fwrite(prefix.data(), 1, prefix.size(), f);
    std::fwrite(data, 1, size, f);
    std::fclose(f);
}

void put(const std::string& path, k10::OutgoingMessage& m, const std::string& prefix = "") {
    zmq::message_t z = m.toZmq();
    put(path, z.data(), z.size(), prefix);
}

} // namespace

int main(int argc, char** argv) {
    const std::string dir = argc > 1 ? argv[1] : "corpus";
    k10::ViewSpec view;
    {
        k10::OutgoingMessage m;
        auto h = m.body().initClientHello();
        h.setThreads(2);
        h.setMaxInFlight(2);
        h.setModelHash("0123456789abcdef");
        auto caps = h.initCapabilities(2);
        caps.set(0, "blend");
        caps.set(1, "rgb8");
        h.setName("host:1");
        put(dir + "/message/client_hello", m);
    }
    {
        k10::OutgoingMessage m;
        auto jobs = m.body().initTileJobs().initJobs(2);
        for (unsigned i = 0; i < 2; ++i) {
            jobs[i].setFrameId(7);
            jobs[i].setTileId(i);
            k10::writeView(jobs[i].initView(), view);
            jobs[i].setWidth(64);
            jobs[i].setHeight(64);
            k10::writeRect(jobs[i].initRect(), k10::TileRect{int(i) * 32, 0, 32, 32});
        }
        put(dir + "/message/tile_jobs", m);
    }
    {
        k10::OutgoingMessage m;
        auto r = m.body().initFrameRequest();
        r.setRequestId(3);
        k10::writeView(r.initView(), view);
        r.setWidth(64);
        r.setHeight(48);
        put(dir + "/message/frame_request", m);
    }
    {
        k10::OutgoingMessage m;
        auto c = m.body().initModelChunk();
        c.setHash("0123456789abcdef");
        c.setOffset(0);
        c.setTotalSize(16);
        c.initData(16);
        put(dir + "/message/model_chunk", m);
    }
    // Tile results: the same message for both targets; the paste target reads a frame size
    // (64x48: 63 and 47 as little-endian 16-bit values) before it.
    for (const char* target : {"message", "tile_paste"}) {
        k10::OutgoingMessage m;
        auto results = m.body().initTileResults().initResults(2);
        for (unsigned i = 0; i < 2; ++i) {
            results[i].setFrameId(7);
            results[i].setTileId(i);
            k10::writeRect(results[i].initRect(), k10::TileRect{int(i) * 32, 16, 32, 32});
            auto px = results[i].initPixels(3 * 32 * 32);
            for (size_t b = 0; b < px.size(); ++b)
                px[b] = uint8_t(b * 31);
        }
        const std::string prefix = std::string(target) == "tile_paste"
                                       ? std::string("\x3f\x00\x2f\x00", 4)
                                       : std::string();
        put(dir + "/" + target + "/tile_results", m, prefix);
    }
    // A raw rectangle for the paste target's fallback: x0 16, y0 8, 8x4 pixels.
    {
        std::string raw("\x3f\x00\x2f\x00", 4);
        for (int v : {16, 8, 8, 4})
            raw.append(reinterpret_cast<const char*>(&v), 4);
        raw.append(3 * 8 * 4, '\x7f');
        put(dir + "/tile_paste/raw_rect", raw.data(), raw.size());
    }
    return 0;
}
