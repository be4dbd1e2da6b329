#pragma once
// A whole frame rendered as 32x32 tiles spread over the worker threads (k10/parallel_for.hpp),
// through the same renderTile the network clients call. Tiles write disjoint pixels, so the
// bytes do not depend on the thread count.
#include "k10/render/tile_renderer.hpp"

namespace k10 {

inline constexpr int kTileSize = 32;

// RGB8, 3 * width * height bytes, rows top to bottom.
Pixels renderFrame(const PreparedLevel& level, const FrameSettings& settings);

} // namespace k10
