#pragma once
// Parsing the --size WxH and --view AZ,EL,DIST flags shared by k10-render, k10-preprocess export,
// the display and the benchmarks. Bad text throws InputError naming the flag.
#include <optional>
#include <string>

#include "k10/util/vec3.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

void parseSize(const std::string& text, int& width, int& height); // "WxH", both in 1..32768
ViewSpec parseView(const std::string& text); // "AZ,EL,DIST[,PANX,PANY[,ROLL]]", validated
UpAxis parseUp(const std::string& text);     // --up x|y|z|-x|-y|-z

// What --view and --up ask for, before the model is known: DIST may be `fit` (also the default
// when --view is absent: 30,20,fit), and without --up the model's convention applies.
struct ViewRequest {
    ViewSpec view; // its distance is unused when fit
    bool fit = true;
    std::optional<UpAxis> up; // --up given
};
// Empty texts give the defaults.
ViewRequest parseViewRequest(const std::string& viewText, const std::string& upText);
// The camera the tools render: the model's up unless --up, the distance fitted to the bounding
// box [lo, hi] (the model grid's) at width x height when asked.
ViewSpec resolveView(const ViewRequest& request, UpAxis modelUp, const Vec3& lo, const Vec3& hi,
                     int width, int height);
RenderMode parseMode(const std::string& text); // "blend" | "union"

} // namespace k10
