#pragma once
// The contract every K10 command keeps (DESIGN.md): exit 0 on success; exit 2 with one line
// "PROGRAM: INPUT: PROBLEM" on bad input or usage; exit 1 with "PROGRAM: internal error: ..."
// when K10 itself failed. --help and --version print and exit 0. Logs go through spdlog to
// stderr, set up once here so that every command logs the same way.
#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>

namespace k10 {

struct LogFlags {
    bool quiet = false;   // only warnings and errors
    bool verbose = false; // debug
};

// Adds --quiet and --verbose to `app`, filling `flags`.
void addLogFlags(CLI::App& app, LogFlags& flags);

// Adds --version, parses argv into `app`, sets up logging for `program` from `log` (read after
// parsing), then runs `body` and maps what escapes it to the exit codes above.
int runMain(const char* program, CLI::App& app, int argc, char** argv, const LogFlags& log,
            const std::function<int()>& body);

// This build's version, "MAJOR.MINOR.PATCH" (for tools that parse their own flags).
const char* k10Version();

// For the long-running programs: the returned flag becomes true on SIGINT or SIGTERM.
const std::atomic<bool>& stopOnSignals();

} // namespace k10
