#pragma once
// Process-wide spdlog set-up shared by every K10 executable (logs go to stderr).
#include <spdlog/spdlog.h>

namespace k10 {

// quiet: only warnings and errors; verbose: debug. Honours K10_LOG_LEVEL when set.
void setupLogging(const char* programName, bool quiet = false, bool verbose = false);

} // namespace k10
