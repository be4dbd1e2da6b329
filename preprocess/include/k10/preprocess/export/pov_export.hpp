#pragma once
// Export of one level as a POV-Ray scene with the SAME surface and camera as k10-render, so
// POV-Ray can check K10 and be timed beside it (k10-preprocess export --format pov|pov-mask).
#include <string>

#include "k10/model/model.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

// Blend mode: `blob { threshold eps  sphere { <x,y,z>, R_i, s_i } ... }`; union mode: a union of
// the balls. settings.mask gives the pov-mask variant (flat white object, black background, no
// lights). Throws InputError for a level out of range or a bad view/size; writes atomically.
void writePovScene(const Model& model, int level, const FrameSettings& settings,
                   const std::string& path);

} // namespace k10
