#pragma once
// Antialiasing by sample passes. Pass k of a frame traces one ray per pixel through a
// deterministic sub-pixel point (sampleOffset); pass 0 is the pixel centres, the image of a frame
// without antialiasing. The --samples N image is the mean of passes 0..N-1 in linear light,
// summed in integers (SampleSum), so the passes may be added in any order, tile by tile, by any
// thread or process: the display accumulating passes sent one at a time gets exactly the bytes
// of k10-render --samples N.
#include <cstdint>
#include <vector>

#include "k10/view/render_types.hpp"

namespace k10 {

// Sub-pixel point of pixel (x, y) in pass `pass`, each coordinate in [0, 1) from the pixel's
// top-left corner: (0.5, 0.5) for pass 0; for pass k >= 1 the k-th point of the (2, 3) Halton
// sequence shifted by a per-pixel offset (a hash of x and y), so that neighbouring pixels do not
// share one pattern and any number of passes covers the pixel evenly.
void sampleOffset(int pass, int x, int y, double& ox, double& oy);

// Sums of sample passes of a width x height frame, in fixed-point linear light per channel.
class SampleSum {
  public:
    SampleSum(int width, int height);
    int width() const { return width_; }
    int height() const { return height_; }
    // Adds one pass's pixels of tile `rect` (RGB8, rect.width per row). Tiles of one pass are
    // disjoint, so threads may add different tiles at once.
    void addTile(const TileRect& rect, const Pixels& tile);
    void addTile(const TileRect& rect, const uint8_t* rgb); // 3 * rect.width * rect.height bytes
    void addFrame(const Pixels& frame);                     // one pass of the whole frame
    // The mean of the `passes` passes added to every pixel, gamma-encoded RGB8. One pass gives
    // back its own bytes.
    Pixels resolve(int passes) const;
    // resolve(passes) of tile `rect` only, written into `frame` (RGB8 of width x height).
    void resolveInto(const TileRect& rect, int passes, uint8_t* frame) const;
    void clear();

  private:
    int width_, height_;
    std::vector<uint32_t> sum_; // 3 per pixel; at most kMaxSamples * 2^20 each
};

// A byte as linear light, times 2^20 (rounded): the fixed point of SampleSum.
uint32_t linearOfByte(uint8_t v);

} // namespace k10
