// --headless: an orbit of N views rendered by the cluster, written as PNGs plus frames.json, for
// tests and machines without a display. Each frame is compared by tests with k10-render.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "k10/display/display_link.hpp"
#include "k10/display/display_options.hpp"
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
    if (!link.levels().empty() && opt.level >= int(link.levels().size()))
        throw InputError("--level", "level " + std::to_string(opt.level) +
                                        " out of range (model has " +
                                        std::to_string(link.levels().size()) + ")");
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
    const ModelFrame& space = link.modelFrame();
    const ViewSpec home = resolveView(opt.homeRequest, space.up, space.boundsMin, space.boundsMax,
                                      opt.width, opt.height);
    size_t entryCount = 0;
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
        const FrameResult& r = link.lastCompleted();
        char name[32];
        std::snprintf(name, sizeof(name), "frame_%04d.png", i);
        writePng((std::filesystem::path(opt.outDir) / name).string(), link.canvas().width(),
                 link.canvas().height(), link.canvas().pixels());
        const nlohmann::json entry = {
            {"file", name},
            {"view",
             {s.view.azimuthDeg, s.view.elevationDeg, s.view.distance, s.view.panX, s.view.panY,
              s.view.rollDeg}},
            {"up", upAxisName(s.view.up)},
            {"level", s.level},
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
            {"client_bytes", r.clientBytes}};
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
                          {"undecodable_tiles", link.undecodableTiles()},
                          {"total_ms", total.elapsedMs()}};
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
