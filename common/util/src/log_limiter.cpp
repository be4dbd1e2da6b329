#include "k10/util/log_limiter.hpp"

namespace k10 {

bool LogLimiter::allow(std::chrono::steady_clock::time_point now) {
    if (tokens_ < 0) {
        tokens_ = burst_;
        refilled_ = now;
    }
    // One token per interval passed, up to the burst.
    while (tokens_ < burst_ && now - refilled_ >= interval_) {
        ++tokens_;
        refilled_ += interval_;
    }
    if (tokens_ >= burst_)
        refilled_ = now;
    if (tokens_ == 0) {
        ++dropped_;
        return false;
    }
    --tokens_;
    reported_ = dropped_;
    dropped_ = 0;
    return true;
}

} // namespace k10
