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
#include "k10/util/atomic_file.hpp"
#include "k10/util/image_io.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/timer.hpp"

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

// A stored level as an integer (frames.json as before), a geomorph as its real t.
nlohmann::json levelJson(double t) {
    if (t == double(int64_t(t)))
        return int64_t(t);
    return t;
}

} // namespace

int runHeadless(const DisplayOptions& opt) {
    if (opt.outDir.empty())
        throw InputError("--out", "headless mode needs an output folder");
    if (opt.frames < 1 || opt.frames > 100000)
        throw InputError("--frames", "must be >= 1");
    std::filesystem::create_directories(opt.outDir);
    DisplayLink link(opt.server, opt.encodings);
    pollUntil(link, opt.frameTimeoutS, "contact with the image server",
              [&] { return link.hasServerInfo(); });
    if (!link.levels().empty() && opt.level > double(link.levels().size() - 1))
        throw InputError(fmt::format("--level {}", opt.level),
                         fmt::format("out of range: the model has levels 0 to {} (any real in "
                                     "between)",
                                     link.levels().size() - 1));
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
    // The frames' entries go to a scratch file as they are made (a JSON array in memory grew
    // the display by about 3 KB a frame: 20 MB over 7,000 frames); frames.json is assembled
    // from it at the end, atomically as before.
    std::FILE* entries = std::tmpfile();
    if (!entries)
        throw std::runtime_error("cannot create a scratch file for frames.json");
    struct CloseFile {
        std::FILE* f;
        ~CloseFile() { std::fclose(f); }
    } closeEntries{entries};
    size_t entryCount = 0;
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
        s.view = opt.home;
        s.view.azimuthDeg = opt.home.azimuthDeg + 360.0 * std::min(i, opt.frames - 1) / opt.frames;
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
        const FrameResult& r = link.lastCompleted();
        if (budget && !refine)
            budget->observe(choice, fullPixels, r.displayMs);
        if (refine)
            refineMs = lastMotion.elapsedMs() - lastWriteMs;
        char name[32];
        std::snprintf(name, sizeof(name), refine ? "frame_still.png" : "frame_%04d.png", i);
        Timer writing;
        writePng((std::filesystem::path(opt.outDir) / name).string(), link.canvas().width(),
                 link.canvas().height(), link.canvas().pixels());
        lastWriteMs = refine ? 0.0 : writing.elapsedMs();
        writeMs += lastWriteMs;
        if (i == opt.frames - 1)
            orbitMs = total.elapsedMs();
        const nlohmann::json entry = {
            {"file", name},
            {"view",
             {s.view.azimuthDeg, s.view.elevationDeg, s.view.distance, s.view.panX, s.view.panY}},
            {"level", levelJson(s.level)},
            {"mode", s.mode == RenderMode::Union ? "union" : "blend"},
            {"size", {s.width, s.height}},
            {"tiles", r.tiles},
            {"clients", r.clients},
            {"requeued_tiles", r.requeued},
            {"server_ms", r.elapsedMs},
            {"server_first_tile_ms", r.firstTileMs},
            {"display_ms", r.displayMs},
            {"display_first_tile_ms", r.displayFirstTileMs},
            {"wire_bytes", r.wireBytes},
            {"pixel_bytes", r.pixelBytes},
            {"client_bytes", r.clientBytes},
            {"cancelled_jobs_total", r.cancelledJobsTotal}};
        const std::string line = (entryCount++ ? ",\n    " : "\n    ") + entry.dump();
        if (std::fwrite(line.data(), 1, line.size(), entries) != line.size())
            throw std::runtime_error("cannot write the scratch file for frames.json");
        spdlog::info("frame {}: {} tiles from {} clients, {:.1f} ms (first tile {:.1f} ms), {} "
                     "bytes on the wire for {} of pixels",
                     i, r.tiles, r.clients, r.displayMs, r.displayFirstTileMs, r.wireBytes,
                     r.pixelBytes);
    }
    nlohmann::json doc = {{"superseded_frames", superseded},
                          {"stale_tiles_after_start", link.staleTilesAfterStart()},
                          {"server_dropped_tiles", link.lastCompleted().droppedTotal},
                          {"server_cancelled_jobs", link.lastCompleted().cancelledJobsTotal},
                          {"undecodable_tiles", link.undecodableTiles()},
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
    writeFileAtomically((std::filesystem::path(opt.outDir) / "frames.json").string(),
                        [&](std::ostream& os) {
                            os << "{\n  \"frames\": [";
                            std::rewind(entries);
                            char buffer[65536];
                            size_t n;
                            while ((n = std::fread(buffer, 1, sizeof buffer, entries)) > 0)
                                os.write(buffer, std::streamsize(n));
                            os << "\n  ]";
                            for (const auto& [key, value] : doc.items())
                                os << ",\n  \"" << key << "\": " << value.dump();
                            os << "\n}\n";
                        });
    if (link.staleTilesAfterStart() != 0)
        spdlog::error("{} tiles of superseded frames arrived after their successor started",
                      link.staleTilesAfterStart());
    link.sayBye();
    link.poll(0);
    return 0;
}

} // namespace k10
