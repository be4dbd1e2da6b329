#include "k10/cli/run_main.hpp"

#include <csignal>
#include <cstdio>
#include <new>

#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"

namespace k10 {
namespace {

std::atomic<bool> g_stopRequested{false};

void onStopSignal(int) {
    g_stopRequested = true;
}

} // namespace

void addLogFlags(CLI::App& app, LogFlags& flags) {
    app.add_flag("--quiet", flags.quiet, "only warnings and errors on stderr");
    app.add_flag("--verbose", flags.verbose, "debug log");
}

int runMain(const char* program, CLI::App& app, int argc, char** argv, const LogFlags& log,
            const std::function<int()>& body) {
    app.set_version_flag("--version", std::string(program) + " " + k10Version());
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) { // --help, --version
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "%s: %s\n", program, e.what());
        return 2;
    }
    setupLogging(program, log.quiet, log.verbose);
    try {
        return body();
    } catch (const InputError& e) {
        std::fprintf(stderr, "%s: %s\n", program, e.what());
        return 2;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "%s: internal error: out of memory\n", program);
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: internal error: %s\n", program, e.what());
        return 1;
    }
}

const char* k10Version() {
    return K10_VERSION;
}

const std::atomic<bool>& stopOnSignals() {
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
    return g_stopRequested;
}

} // namespace k10
