#pragma once
#include <string>
#include <vector>

#include "k10/net/tile_codec.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

struct DisplayOptions {
    std::string server;
    int width = 512, height = 512;
    double level = 0; // t in [0, L] (a real level between two stored ones is a geomorph)
    // --fps: frames per second held while the camera moves (the frame-budget level of detail,
    // level_budget.hpp). The window uses 30 when it is not given; the headless run then drives
    // its orbit through the budget, as a moving camera, and refines at the end.
    double fps = 0;
    RenderMode mode = RenderMode::Blend;
    ViewSpec home; // the first view (and the orbit's start)
    bool headless = false;
    int frames = 8;            // headless orbit length
    std::string outDir;        // headless output folder; window screenshots (P) go here too
    int supersedeAfter = -1;   // headless test aid: supersede a decoy view after this many tiles
    double frameTimeoutS = 60; // headless: a frame that takes longer is an error
    double refineDelayS = 0.2; // window: full quality this long after the motion stops
    // Tile encodings asked of the server, preferred first (--encoding).
    std::vector<TileEncoding> encodings{TileEncoding::Lz4, TileEncoding::Rgb8};
};

// Both return the process exit code.
int runHeadless(const DisplayOptions& options);
int runWindow(const DisplayOptions& options);

} // namespace k10
