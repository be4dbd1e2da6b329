#include "k10/util/check.hpp"

#include <cstdio>
#include <cstdlib>
#include <spdlog/spdlog.h>

namespace k10::detail {

void checkFailed(const char* condition, const char* file, int line, const std::string& message) {
    // One line on stderr whatever the logging set-up, then exit 1 (an internal failure).
    std::fprintf(stderr, "internal error: check failed: %s at %s:%d%s%s\n", condition, file, line,
                 message.empty() ? "" : ": ", message.c_str());
    std::fflush(stderr);
    spdlog::shutdown();
    std::_Exit(1);
}

} // namespace k10::detail
