// --headless: an orbit of N views rendered by the cluster, written as PNGs plus frames.json, for
// tests and machines without a display. Each frame is compared by tests with k10-render.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <spdlog/spdlog.h>

#include "k10/display/display_link.hpp"
#include "k10/display/display_options.hpp"
#include "k10/display/level_budget.hpp"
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
    if (!link.levels().empty() && opt.level > double(link.levels().size() - 1))
        throw InputError(fmt::format("--level {}", opt.level),
                         fmt::format("out of range: the model has levels 0 to {} (any real in "
                                     "between)",
                                     link.levels().size() - 1));
    const ModelFrame& space = link.modelFrame();
    const ViewSpec home = resolveView(opt.homeRequest, space.up, space.boundsMin, space.boundsMax,
                                      opt.width, opt.height);
    OrbitLog orbit(opt.outDir, opt.recordPath, opt.recordFps);
    // --fps: the orbit is a moving camera whose level and size the frame budget chooses; at the
    // end the camera stops and the full-quality frame follows (time from the last motion).
    std::optional<LevelBudget> budget;
    if (opt.fps > 0) {
        std::vector<uint32_t> primitives;
        for (const LevelInfo& l : link.levels())
            primitives.push_back(l.primitives);
        if (primitives.empty())
            primitives.push_back(1);
        budget.emplace(LevelBudget::Config{.fps = opt.fps}, primitives);
        budget->setUserLevel(opt.level);
    }
    const double fullPixels = double(opt.width) * double(opt.height);
    // The orbit's PNG writing (writeMs, lastWriteMs the last frame's) is left out of its figures.
    double refineMs = 0, orbitMs = 0, writeMs = 0, lastWriteMs = 0;
    uint64_t superseded = 0;
    Timer total;
    Timer lastMotion;
    BudgetChoice choice;
    for (int i = 0; i <= opt.frames; ++i) {
        const bool refine = i == opt.frames; // after a driven orbit: the camera stopped
        if (refine && !budget)
            break;
        FrameSettings s;
        s.width = opt.width;
        s.height = opt.height;
        s.level = opt.level;
        s.mode = opt.mode;
        s.look = opt.look;
        s.view = home;
        s.view.azimuthDeg = home.azimuthDeg + 360.0 * std::min(i, opt.frames - 1) / opt.frames;
        if (budget && !refine) {
            choice = budget->moving(fullPixels);
            budgetedSettings(s, choice);
            lastMotion = Timer();
        } else if (refine) {
            // The window refines once the camera has been still for a quarter of its delay
            // (this mode's PNG writing left out: the window has none).
            while (lastMotion.elapsedMs() - lastWriteMs < opt.refineDelayS * 250.0)
                link.poll(1);
        }
        if (opt.supersedeAfter >= 0) {
            // A decoy camera from the other side, replaced while its tiles are still coming.
            FrameSettings decoy = s;
            decoy.view.azimuthDeg += 180.0;
            decoy.view.elevationDeg = -s.view.elevationDeg;
            // With --samples the decoy is replaced in its second pass: the new camera must
            // cancel the passes, and none of the decoy's may reach the new view's sums.
            const int decoyPass = opt.samples > 1 ? 1 : 0;
            uint64_t decoyId = link.request(decoy, opt.samples);
            pollUntil(link, opt.frameTimeoutS * (decoyPass + 1), "the decoy's first tiles", [&] {
                const bool converged =
                    link.lastCompleted().requestId == decoyId && link.lastCompleted().converged();
                return converged ||
                       (link.currentRequest() == decoyId && link.canvas().pass() >= decoyPass &&
                        (link.tilesOfCurrentFrame() >= uint64_t(opt.supersedeAfter) ||
                         (decoyPass == 0 && link.canvas().complete())));
            });
            if (!link.canvas().complete())
                ++superseded;
        }
        // A moving frame of the driven orbit is one pass; a still one gets them all, and the
        // frame written is the converged one (every pass the request asked for).
        const bool moving = budget && !refine;
        uint64_t id = link.request(s, moving ? 1 : opt.samples);
        pollUntil(link, opt.frameTimeoutS * (moving ? 1 : opt.samples),
                  "frame " + std::to_string(i), [&] {
                      return link.lastCompleted().requestId == id &&
                             link.lastCompleted().converged();
                  });
        const FrameResult& r = link.lastCompleted();
        if (budget && !refine)
            budget->observe(choice, fullPixels, r.displayMs);
        if (refine)
            refineMs = lastMotion.elapsedMs() - lastWriteMs;
        const double pngMs =
            orbit.add(i, s, r, link.completedImage(), refine ? "frame_still.png" : nullptr);
        lastWriteMs = refine ? 0.0 : pngMs;
        writeMs += lastWriteMs;
        if (i == opt.frames - 1)
            orbitMs = total.elapsedMs();
    }
    nlohmann::json doc = {{"superseded_frames", superseded},
                          {"stale_tiles_after_start", link.staleTilesAfterStart()},
                          {"server_dropped_tiles", link.lastCompleted().droppedTotal},
                          {"server_cancelled_jobs", link.lastCompleted().cancelledJobsTotal},
                          {"undecodable_tiles", link.undecodableTiles()},
                          {"server_liars_dropped", link.lastCompleted().liarsDropped},
                          {"server_last_liar", link.lastCompleted().lastLiar},
                          {"server_jobs_expired", link.lastCompleted().jobsExpired},
                          {"total_ms", total.elapsedMs()}};
    if (budget) {
        // The driven orbit: frames/s held while moving, and the time from the last motion to
        // the full-quality frame (frame_still.png, the last entry of "frames").
        // The PNG files are this mode's own work, not the display's: left out of fps_held.
        const double movingMs = orbitMs - writeMs;
        doc["budget"] = {{"fps_target", opt.fps},
                         {"fps_held", movingMs > 0 ? 1000.0 * opt.frames / movingMs : 0.0},
                         {"png_write_ms", writeMs},
                         {"still_after_motion_ms", refineMs}};
        spdlog::info("driven orbit: {:.1f} frames/s for a target of {}, full quality {:.0f} ms "
                     "after the last motion",
                     doc["budget"]["fps_held"].get<double>(), opt.fps, refineMs);
    }
    orbit.finish(doc);
    if (link.staleTilesAfterStart() != 0)
        spdlog::error("{} tiles of superseded frames arrived after their successor started",
                      link.staleTilesAfterStart());
    link.sayBye();
    link.poll(0);
    return 0;
}

} // namespace k10
