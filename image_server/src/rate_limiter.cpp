#include "k10/server/rate_limiter.hpp"

#include <algorithm>

namespace k10 {

RateLimiter::RateLimiter(double perSecond, double burst)
    : perSecond_(perSecond), burst_(burst), tokens_(burst) {}

bool RateLimiter::allow(Clock::time_point now) {
    if (started_) {
        const double dt = std::chrono::duration<double>(now - last_).count();
        tokens_ = std::min(burst_, tokens_ + std::max(0.0, dt) * perSecond_);
    }
    started_ = true;
    last_ = now;
    if (tokens_ >= 1.0) {
        tokens_ -= 1.0;
        return true;
    }
    ++suppressed_;
    ++suppressedTotal_;
    return false;
}

uint64_t RateLimiter::takeSuppressed() {
    const uint64_t s = suppressed_;
    suppressed_ = 0;
    return s;
}

} // namespace k10
