#include "k10/util/logging.hpp"

#include <cstdlib>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace k10 {

void setupLogging(const char* programName, bool quiet, bool verbose) {
    auto logger = spdlog::stderr_color_mt(programName);
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
    spdlog::level::level_enum level =
        quiet ? spdlog::level::warn : (verbose ? spdlog::level::debug : spdlog::level::info);
    if (const char* env = std::getenv("K10_LOG_LEVEL"))
        level = spdlog::level::from_str(env);
    spdlog::set_level(level);
}

} // namespace k10
