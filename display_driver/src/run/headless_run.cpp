// --headless: an orbit of N views rendered by the cluster, written as PNGs plus frames.json, for
// tests and machines without a display. Each frame is compared by tests with k10-render.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "k10/display/display_link.hpp"
#include "k10/display/display_options.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/timer.hpp"
#include "orbit_log.hpp"

namespace k10 {

namespace {

// Polls until `done` holds; throws std::runtime_error after timeoutS.
template <class Pred>
void pollUntil(DisplayLink& link, double timeoutS, const std::string& what, Pred done) {
    Timer t;
    while (!done()) {
        link.poll(20);
        if (auto r = link.takeRejection())
            throw InputError("frame request", *r);
        if (t.elapsedMs() > timeoutS * 1000)
            throw std::runtime_error(what + " did not happen within " +
                                     std::to_string(int(timeoutS)) + " s");
    }
}

} // namespace

int runHeadless(const DisplayOptions& opt) {
    if (opt.outDir.empty())
        throw InputError("--out", "headless mode needs an output folder");
    if (opt.frames < 1 || opt.frames > 100000)
        throw InputError("--frames", "must be >= 1");
    std::filesystem::create_directories(opt.outDir);
    DisplayLink link(opt.server, opt.encodings, opt.keys);
    pollUntil(link, opt.frameTimeoutS, "contact with the image server",
              [&] { return link.hasServerInfo(); });
    if (!link.levels().empty() && opt.level >= int(link.levels().size()))
        throw InputError("--level", "level " + std::to_string(opt.level) +
                                        " out of range (model has " +
                                        std::to_string(link.levels().size()) + ")");
    const ModelFrame& space = link.modelFrame();
    const ViewSpec home = resolveView(opt.homeRequest, space.up, space.boundsMin, space.boundsMax,
                                      opt.width, opt.height);
    OrbitLog orbit(opt.outDir, opt.recordPath, opt.recordFps);
    uint64_t superseded = 0;
    Timer total;
    for (int i = 0; i < opt.frames; ++i) {
        FrameSettings s;
        s.width = opt.width;
        s.height = opt.height;
        s.level = opt.level;
        s.mode = opt.mode;
        s.view = home;
        s.view.azimuthDeg = home.azimuthDeg + 360.0 * i / opt.frames;
        if (opt.supersedeAfter >= 0) {
            // A decoy camera from the other side, replaced while its tiles are still coming.
            FrameSettings decoy = s;
            decoy.view.azimuthDeg += 180.0;
            decoy.view.elevationDeg = -s.view.elevationDeg;
            uint64_t decoyId = link.request(decoy);
            pollUntil(link, opt.frameTimeoutS, "the decoy's first tiles", [&] {
                return link.currentRequest() == decoyId &&
                       (link.tilesOfCurrentFrame() >= uint64_t(opt.supersedeAfter) ||
                        link.canvas().complete());
            });
            if (!link.canvas().complete())
                ++superseded;
        }
        uint64_t id = link.request(s);
        pollUntil(link, opt.frameTimeoutS, "frame " + std::to_string(i),
                  [&] { return link.lastCompleted().requestId == id; });
        orbit.add(i, s, link.lastCompleted(), link.completedImage());
    }
    nlohmann::json doc = {{"superseded_frames", superseded},
                          {"stale_tiles_after_start", link.staleTilesAfterStart()},
                          {"server_dropped_tiles", link.lastCompleted().droppedTotal},
                          {"undecodable_tiles", link.undecodableTiles()},
                          {"server_liars_dropped", link.lastCompleted().liarsDropped},
                          {"server_last_liar", link.lastCompleted().lastLiar},
                          {"server_jobs_expired", link.lastCompleted().jobsExpired},
                          {"total_ms", total.elapsedMs()}};
    orbit.finish(doc);
    if (link.staleTilesAfterStart() != 0)
        spdlog::error("{} tiles of superseded frames arrived after their successor started",
                      link.staleTilesAfterStart());
    link.sayBye();
    link.poll(0);
    return 0;
}

} // namespace k10
