#include "orbit_log.hpp"

#include <filesystem>
#include <spdlog/spdlog.h>
#include <stdexcept>

#include "../record/video_recorder.hpp"
#include "k10/util/atomic_file.hpp"
#include "k10/util/image_io.hpp"
#include "k10/util/timer.hpp"

namespace k10 {

OrbitLog::OrbitLog(const std::string& outDir, const std::string& recordPath, int fps)
    : outDir_(outDir), recordPath_(recordPath), fps_(fps) {
    std::filesystem::create_directories(outDir_);
    // The frames' entries go to a scratch file as they are made (a JSON array in memory grew
    // the display by about 3 KB a frame: 20 MB over 7,000 frames); frames.json is assembled
    // from it at the end, atomically.
    entries_ = std::tmpfile();
    if (!entries_)
        throw std::runtime_error("cannot create a scratch file for frames.json");
}

OrbitLog::~OrbitLog() {
    if (entries_)
        std::fclose(entries_);
}

namespace {

// A stored level as an integer (frames.json as before), a geomorph as its real t.
nlohmann::json levelJson(double t) {
    if (t == double(int64_t(t)))
        return int64_t(t);
    return t;
}

} // namespace

double OrbitLog::add(int i, const FrameSettings& s, const FrameResult& r,
                     const CompletedImage& image, const char* fileName) {
    char numbered[32];
    std::snprintf(numbered, sizeof(numbered), "frame_%04d.png", i);
    const char* name = fileName ? fileName : numbered;
    Timer writing;
    writePng((std::filesystem::path(outDir_) / name).string(), image.width, image.height,
             image.pixels);
    const double writeMs = writing.elapsedMs();
    if (!recordPath_.empty()) {
        if (!video_) {
            video_ = std::make_unique<VideoRecorder>();
            video_->start(recordPath_, image.width, image.height, fps_, "--record");
        }
        if (image.width == video_->width() && image.height == video_->height())
            video_->add(image.pixels);
    }
    const nlohmann::json entry = {{"file", name},
                                  {"view",
                                   {s.view.azimuthDeg, s.view.elevationDeg, s.view.distance,
                                    s.view.panX, s.view.panY, s.view.rollDeg}},
                                  {"up", upAxisName(s.view.up)},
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
                                  {"samples", r.settings.samplePass + 1},
                                  {"samples_requested", r.samples},
                                  {"first_pass_display_ms", r.firstPassDisplayMs},
                                  {"wire_bytes", r.wireBytes},
                                  {"pixel_bytes", r.pixelBytes},
                                  {"client_bytes", r.clientBytes},
                                  {"liars_dropped", r.liarsDropped},
                                  {"jobs_expired", r.jobsExpired},
                                  {"cancelled_jobs_total", r.cancelledJobsTotal}};
    const std::string line = (count_++ ? ",\n    " : "\n    ") + entry.dump();
    if (std::fwrite(line.data(), 1, line.size(), entries_) != line.size())
        throw std::runtime_error("cannot write the scratch file for frames.json");
    spdlog::info("frame {}: {} tiles from {} clients, {:.1f} ms (first tile {:.1f} ms), {} "
                 "bytes on the wire for {} of pixels",
                 i, r.tiles, r.clients, r.displayMs, r.displayFirstTileMs, r.wireBytes,
                 r.pixelBytes);
    return writeMs;
}

void OrbitLog::finish(const nlohmann::json& summary) {
    writeFileAtomically((std::filesystem::path(outDir_) / "frames.json").string(),
                        [&](std::ostream& os) {
                            os << "{\n  \"frames\": [";
                            std::rewind(entries_);
                            char buffer[65536];
                            size_t n;
                            while ((n = std::fread(buffer, 1, sizeof buffer, entries_)) > 0)
                                os.write(buffer, std::streamsize(n));
                            os << "\n  ]";
                            for (const auto& [key, value] : summary.items())
                                os << ",\n  \"" << key << "\": " << value.dump();
                            os << "\n}\n";
                        });
    if (video_) {
        const std::string what = video_->stop();
        spdlog::info("{}", what);
        video_.reset();
    }
}

} // namespace k10
