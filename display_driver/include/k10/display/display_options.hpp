#pragma once
#include <string>
#include <vector>

#include "k10/net/curve_security.hpp"
#include "k10/net/tile_codec.hpp"
#include "k10/view/render_types.hpp"
#include "k10/view/view_parse.hpp"

namespace k10 {

struct DisplayOptions {
    std::string server;
    CurvePeerKeys keys; // CURVE: own pair and the server's public key
    int width = 512, height = 512;
    double level = 0; // t in [0, L] (a real level between two stored ones is a geomorph)
    // --fps: frames per second held while the camera moves (the frame-budget level of detail,
    // level_budget.hpp). The window uses 30 when it is not given; the headless run then drives
    // its orbit through the budget, as a moving camera, and refines at the end.
    double fps = 0;
    RenderMode mode = RenderMode::Blend;
    // --samples: jittered sample passes the cluster adds while the camera is still (1: no
    // antialiasing); the window uses 8 when it is not given, the headless run 1. Every headless
    // frame (the refined one after a driven orbit) is written once all its passes arrived.
    int samples = 0;
    LookSpec look; // --colour, --background, --light (as k10-render)
    // The first view (and the orbit's start) as --view and --up gave it; framed (DIST fit, the
    // default) and given the model's up once the server has told its box and convention.
    ViewRequest homeRequest;
    bool headless = false;
    int frames = 8;           // headless orbit length
    bool framesGiven = false; // --frames on the command line: the window plays and writes it too
    std::string recordPath;   // --record FILE.mp4: the window as shown, or the headless orbit
    int recordFps = 30;
    std::string outDir;        // headless output folder; window screenshots (P) go here too
    int supersedeAfter = -1;   // headless test aid: supersede a decoy view after this many tiles
    double frameTimeoutS = 60; // headless: a frame that takes longer is an error
    double refineDelayS = 0.2; // window: full quality this long after the motion stops
    // Tile encodings asked of the server, preferred first (--encoding).
    std::vector<TileEncoding> encodings{TileEncoding::Lz4, TileEncoding::Rgb8};
};

// Why --record PATH cannot work (not *.mp4, folder missing or read-only, no ffmpeg), or empty;
// the --out folder counts as existing (it is created with the frames).
std::string recordingProblem(const std::string& path, const std::string& outDir);

// Both return the process exit code.
int runHeadless(const DisplayOptions& options);
int runWindow(const DisplayOptions& options);

} // namespace k10
