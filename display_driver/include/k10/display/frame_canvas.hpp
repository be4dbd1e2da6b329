#pragma once
// The picture the display is assembling: an RGB8 frame into which tiles are pasted as they
// arrive, with the bookkeeping to know when a frame is complete.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "k10/view/render_types.hpp"
#include "k10/view/sample_pass.hpp"

namespace k10 {

class FrameCanvas {
  public:
    // Largest side of a frame (as --size allows).
    static constexpr int kMaxSide = 32768;
    // Starts a new frame. When the size changes the old picture is resampled (nearest) so the
    // window shows something sensible until the new tiles arrive. False (and nothing changed)
    // when a side is outside [1, kMaxSide].
    bool start(int width, int height, uint32_t tiles);
    // Starts sample pass `pass` (>= 1) of the frame just completed (pass - 1 of the same view):
    // from now on a pasted tile is added to the passes' sums and the canvas shows their running
    // mean (sample_pass.hpp), so after passes 0..N-1 it holds the --samples N image. False (and
    // nothing changed) unless the canvas is complete at pass - 1.
    bool startPass(int pass, uint32_t tiles);
    // Pastes a tile (in a later pass: adds it, shows the mean); false when it does not fit the
    // frame or has the wrong byte count.
    bool paste(const TileRect& rect, const uint8_t* rgb, size_t bytes);
    int pass() const { return passes_ - 1; } // the sample pass being assembled
    bool complete() const { return received_ >= expected_ && expected_ > 0; }
    int width() const { return width_; }
    int height() const { return height_; }
    uint32_t received() const { return received_; }
    const std::vector<uint8_t>& pixels() const { return pixels_; }

  private:
    int width_ = 0, height_ = 0;
    uint32_t expected_ = 0, received_ = 0;
    std::vector<uint8_t> pixels_;
    int passes_ = 1;                // passes in the sums once the current one is complete
    std::optional<SampleSum> sums_; // from pass 1 on
};

} // namespace k10
