#include "k10/preprocess/support/progress.hpp"

#include <cstdio>
#include <mutex>
#include <spdlog/spdlog.h>
#include <unistd.h>

namespace k10 {

namespace {
std::mutex drawMutex;
}

Progress::Progress(std::string stage, size_t total, bool enabled)
    : stage_(std::move(stage)), total_(total ? total : 1),
      enabled_(enabled && spdlog::default_logger()->level() <= spdlog::level::info),
      terminal_(::isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
    finish();
}

void Progress::advance(size_t n) {
    size_t done = done_.fetch_add(n) + n;
    if (!enabled_)
        return;
    // A bar redraws at every percent; plain logs only every quarter, to stay readable.
    int step = terminal_ ? int(100 * done / total_) : int(4 * done / total_) * 25;
    int last = lastShown_.load();
    if (step > last && lastShown_.compare_exchange_strong(last, step))
        draw(done);
}

void Progress::draw(size_t done) {
    std::lock_guard lock(drawMutex);
    double pct = 100.0 * double(std::min(done, total_)) / double(total_);
    if (terminal_) {
        const int width = 30;
        int filled = int(pct / 100.0 * width);
        std::fprintf(stderr, "\r%-12s [%.*s%*s] %5.1f%%", stage_.c_str(), filled,
                     "##############################", width - filled, "", pct);
        std::fflush(stderr);
    } else if (pct < 100.0) {
        spdlog::info("{}: {:.0f}%", stage_, pct);
    }
}

void Progress::finish() {
    if (finished_)
        return;
    finished_ = true;
    if (!enabled_)
        return;
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
                    .count();
    if (terminal_) {
        std::lock_guard lock(drawMutex);
        std::fprintf(stderr, "\r%*s\r", 60, "");
        std::fflush(stderr);
    }
    spdlog::info("{}: done in {:.0f} ms", stage_, ms);
}

} // namespace k10
