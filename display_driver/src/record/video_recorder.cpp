#include "video_recorder.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include "k10/display/display_options.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {

namespace {

bool ffmpegOnPath() {
    const char* path = std::getenv("PATH");
    if (!path)
        return false;
    std::string dirs = path;
    size_t start = 0;
    while (start <= dirs.size()) {
        const size_t colon = dirs.find(':', start);
        const std::string dir =
            dirs.substr(start, colon == std::string::npos ? colon : colon - start);
        const std::string exe = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
        if (::access(exe.c_str(), X_OK) == 0)
            return true;
        if (colon == std::string::npos)
            break;
        start = colon + 1;
    }
    return false;
}

// Single quotes for the shell popen runs.
std::string shellQuoted(const std::string& s) {
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

} // namespace

VideoRecorder::~VideoRecorder() {
    if (pipe_)
        spdlog::info("{}", stop());
}

std::string VideoRecorder::problem(const std::string& path, const std::string& comingFolder) {
    namespace fs = std::filesystem;
    if (path.empty())
        return "no file name";
    if (fs::path(path).extension() != ".mp4")
        return "recordings are MP4 files: name it *.mp4";
    std::error_code ec;
    if (fs::is_directory(path, ec))
        return "is a folder";
    const fs::path parent = fs::absolute(path, ec).parent_path();
    const bool coming =
        !comingFolder.empty() &&
        fs::absolute(comingFolder, ec).lexically_normal() == parent.lexically_normal();
    if (coming && !fs::exists(parent, ec)) {
        // Created with the frames: the nearest existing folder above must be writable.
        fs::path up = parent;
        while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path())
            up = up.parent_path();
        if (::access(up.c_str(), W_OK) != 0)
            return "its folder " + parent.string() + " cannot be created (" + up.string() +
                   " is not writable)";
        return ffmpegOnPath() ? std::string()
                              : "ffmpeg is not installed (apt-get install ffmpeg) or not on PATH";
    }
    if (!fs::is_directory(parent, ec))
        return "its folder " + parent.string() + " does not exist";
    if (::access(parent.c_str(), W_OK) != 0)
        return "its folder " + parent.string() + " is not writable";
    if (!ffmpegOnPath())
        return "ffmpeg is not installed (apt-get install ffmpeg) or not on PATH";
    return {};
}

void VideoRecorder::start(const std::string& path, int width, int height, int fps,
                          const std::string& flag) {
    if (pipe_)
        stop();
    const std::string why = problem(path);
    if (!why.empty())
        throw InputError(flag + " " + path, why);
    if (width < 1 || height < 1 || fps < 1)
        throw InputError(flag + " " + path, "nothing to record (empty frames)");
    // A write to a dead ffmpeg must fail with EPIPE, not kill the display.
    std::signal(SIGPIPE, SIG_IGN);
    path_ = path;
    tempPath_ = path + ".part";
    width_ = width;
    height_ = height;
    frames_ = 0;
    // H.264 in yuv420p wants even sides: pad by one pixel where needed.
    const std::string cmd =
        "ffmpeg -hide_banner -loglevel error -nostdin -y -f rawvideo -pix_fmt rgb24 -s " +
        std::to_string(width) + "x" + std::to_string(height) + " -r " + std::to_string(fps) +
        " -i - -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -preset veryfast -pix_fmt yuv420p "
        "-f mp4 " +
        shellQuoted(tempPath_);
    pipe_ = ::popen(cmd.c_str(), "w");
    if (!pipe_)
        throw InputError(flag + " " + path, "cannot start ffmpeg");
    spdlog::info("recording {}x{} at {} frames/s to {}", width, height, fps, path);
}

bool VideoRecorder::add(const std::vector<uint8_t>& rgb) {
    if (!pipe_)
        return false;
    const size_t bytes = size_t(3) * size_t(width_) * size_t(height_);
    if (rgb.size() != bytes || std::fwrite(rgb.data(), 1, bytes, pipe_) != bytes) {
        spdlog::warn("{}: {}", path_, stop());
        return false;
    }
    ++frames_;
    return true;
}

std::string VideoRecorder::stop() {
    if (!pipe_)
        return "not recording";
    const int status = ::pclose(pipe_);
    pipe_ = nullptr;
    std::error_code ec;
    if (status != 0 || frames_ == 0) {
        std::filesystem::remove(tempPath_, ec);
        return frames_ == 0 ? "recording " + path_ + " abandoned: no frames"
                            : "recording " + path_ + " failed: ffmpeg exited with status " +
                                  std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    }
    std::filesystem::rename(tempPath_, path_, ec);
    if (ec)
        return "recording " + path_ + " failed: " + ec.message();
    return "recording saved to " + path_ + " (" + std::to_string(frames_) + " frames)";
}

std::string recordingProblem(const std::string& path, const std::string& outDir) {
    return VideoRecorder::problem(path, outDir);
}

} // namespace k10
