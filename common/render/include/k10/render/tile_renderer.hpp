#pragma once
// The one tile function that k10-render and every ray-tracer client call (issue 4 implements it).
#include <memory>
#include <vector>

#include "k10/model/model.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

// A level prepared for ray tracing (its balls, kernel and acceleration structure). Immutable and
// shareable between threads once built.
class PreparedLevel;

// Builds the ray-tracing structure of one level of the model; throws InputError when level is out
// of range. Cheap enough to call on every level change (target: well under 50 ms for 50k balls).
std::shared_ptr<const PreparedLevel> prepareLevel(const Model& model, int level);

// Renders tile `rect` of the frame described by `settings` into `out` (RGB8, 3 * rect.width per
// row, rect.height rows). Deterministic: the same inputs give the same bytes on any thread.
void renderTile(const PreparedLevel& level, const FrameSettings& settings, const TileRect& rect,
                Pixels& out);

// Sample passes firstPass .. firstPass + passCount - 1 of tile `rect` into out[0 .. passCount-1]
// (each as renderTile with settings.samplePass set to that pass would give, byte for byte): the
// block's candidates are gathered once and later passes start their rays near the first pass's
// depths. Passes must lie in 0..kMaxSamples-1 (else InputError).
void renderTilePasses(const PreparedLevel& level, const FrameSettings& settings,
                      const TileRect& rect, int firstPass, int passCount, std::vector<Pixels>& out);

// Number of primitives of the prepared level.
size_t primitiveCount(const PreparedLevel& level);

} // namespace k10
