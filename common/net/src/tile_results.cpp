#include "k10/net/tile_results.hpp"

#include <kj/common.h>

#include "k10/net/message_codec.hpp"

namespace k10 {

void TileResultsBuilder::add(uint64_t frameId, uint32_t tileId, const TileRect& rect,
                             const uint8_t* pixels, size_t bytes, double renderMs) {
    tiles_.push_back({frameId, tileId, rect, pixels, bytes, renderMs});
    pixelBytes_ += bytes;
}

zmq::message_t TileResultsBuilder::take() {
    // One first segment big enough for everything (a result is ~10 words plus its pixels), so
    // the message is a single segment and toZmq copies it once.
    size_t words = 64 + pixelBytes_ / 8 + tiles_.size() * 16;
    OutgoingMessage m{unsigned(words)};
    auto list = m.body().initTileResults().initResults(unsigned(tiles_.size()));
    for (unsigned i = 0; i < tiles_.size(); ++i) {
        const Tile& t = tiles_[i];
        auto r = list[i];
        r.setFrameId(t.frameId);
        r.setTileId(t.tileId);
        writeRect(r.initRect(), t.rect);
        r.setEncoding(proto::PixelEncoding::RGB8);
        r.setPixels(kj::arrayPtr(t.pixels, t.bytes));
        r.setRenderMs(t.renderMs);
    }
    clear();
    return m.toZmq();
}

void TileResultsBuilder::clear() {
    tiles_.clear();
    pixelBytes_ = 0;
}

} // namespace k10
