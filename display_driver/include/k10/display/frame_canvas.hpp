#pragma once
// The picture the display is assembling: an RGB8 frame into which tiles are pasted as they
// arrive, with the bookkeeping to know when a frame is complete.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "k10/view/render_types.hpp"

namespace k10 {

class FrameCanvas {
  public:
    // Starts a new frame. When the size changes the old picture is resampled (nearest) so the
    // window shows something sensible until the new tiles arrive.
    void start(int width, int height, uint32_t tiles);
    // Pastes a tile; false when it does not fit the frame or has the wrong byte count.
    bool paste(const TileRect& rect, const uint8_t* rgb, size_t bytes);
    bool complete() const { return received_ >= expected_ && expected_ > 0; }
    int width() const { return width_; }
    int height() const { return height_; }
    uint32_t received() const { return received_; }
    const std::vector<uint8_t>& pixels() const { return pixels_; }

  private:
    int width_ = 0, height_ = 0;
    uint32_t expected_ = 0, received_ = 0;
    std::vector<uint8_t> pixels_;
};

} // namespace k10
