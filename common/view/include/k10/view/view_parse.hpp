#pragma once
// Parsing the --size WxH and --view AZ,EL,DIST flags shared by k10-render, k10-preprocess export,
// the display and the benchmarks. Bad text throws InputError naming the flag.
#include <string>

#include "k10/view/render_types.hpp"

namespace k10 {

void parseSize(const std::string& text, int& width, int& height); // "WxH", both in 1..32768
ViewSpec parseView(const std::string& text);   // "AZ,EL,DIST[,PANX,PANY]", validated
RenderMode parseMode(const std::string& text); // "blend" | "union"

} // namespace k10
