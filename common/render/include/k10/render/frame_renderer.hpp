#pragma once
// A whole frame rendered as 32x32 tiles spread over the worker threads (k10/parallel_for.hpp),
// through the same renderTile the network clients call. Tiles write disjoint pixels, so the
// bytes do not depend on the thread count.
#include "k10/render/tile_renderer.hpp"

namespace k10 {

inline constexpr int kTileSize = 32;

// RGB8, 3 * width * height bytes, rows top to bottom.
// Renders sample pass settings.samplePass (0: the pixel centres).
Pixels renderFrame(const PreparedLevel& level, const FrameSettings& settings);

// The antialiased frame: the mean of sample passes 0..samples-1 (sample_pass.hpp), the same
// bytes as SampleSum over renderFrame's passes. samples in 1..kMaxSamples (else InputError);
// 1 gives renderFrame's pass 0.
Pixels renderFrameSamples(const PreparedLevel& level, const FrameSettings& settings, int samples);

} // namespace k10
