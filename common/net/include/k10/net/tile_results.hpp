#pragma once
// Finished tiles gathered into one TileResults message (proto/messages.capnp). One message per
// tile made routing cost wake-ups and system calls, not bytes (issue 5): k10-raytracer sends the
// tiles it rendered back to back together, and the image server forwards to the display every
// tile it validated since its input was last idle.
#include <cstddef>
#include <cstdint>
#include <vector>
#include <zmq.hpp>

#include "k10/view/render_types.hpp"

namespace k10 {

// When a ray-tracer client (and the routing bench's scripted clients) sends the results it has
// rendered back to back. A result is held for the next one only while tiles render faster than
// a message costs to route (so holding it delays it by about one more quick tile), while the
// batch is young, and while the client still has jobs in hand and the batch is below its credits.
constexpr double kQuickTileMs = 0.25, kMaxResultHoldMs = 0.5;
inline bool holdResult(bool moreJobsInHand, double lastTileMs, double batchAgeMs, size_t batchSize,
                       size_t credits) {
    return moreJobsInHand && lastTileMs < kQuickTileMs && batchAgeMs < kMaxResultHoldMs &&
           batchSize < credits;
}

class TileResultsBuilder {
  public:
    // The pixels are referenced, not copied: they must stay valid until take() or clear().
    void add(uint64_t frameId, uint32_t tileId, const TileRect& rect, const uint8_t* pixels,
             size_t bytes, double renderMs);
    bool empty() const { return tiles_.empty(); }
    size_t size() const { return tiles_.size(); }
    size_t pixelBytes() const { return pixelBytes_; }
    // One Envelope holding every tile added since the last take(); leaves the builder empty.
    zmq::message_t take();
    void clear();

  private:
    struct Tile {
        uint64_t frameId;
        uint32_t tileId;
        TileRect rect;
        const uint8_t* pixels;
        size_t bytes;
        double renderMs;
    };
    std::vector<Tile> tiles_;
    size_t pixelBytes_ = 0;
};

} // namespace k10
