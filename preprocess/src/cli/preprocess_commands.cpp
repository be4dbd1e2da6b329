#include "k10/preprocess/cli/preprocess_commands.hpp"

#include "commands.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {

struct PreprocessCommands::State {
    int threads = 0;
    LogFlags log;
    BuildCommand build;
    InfoCommand info;
    ExportCommand exportLevel;
    SelectCommand select;
    PlotCommand plot;
};

PreprocessCommands::PreprocessCommands(CLI::App& app) : state_(std::make_unique<State>()) {
    State& s = *state_;
    app.require_subcommand(1);
    app.add_option("--threads", s.threads, "worker threads (default: all cores)")
        ->check(CLI::Range(1, 256));
    s.build.add(app, s.threads);
    s.info.add(app);
    s.exportLevel.add(app);
    s.select.add(app);
    s.plot.add(app);
    app.callback([&s] { s.log.quiet = s.build.quiet; });
}

PreprocessCommands::~PreprocessCommands() = default;

const LogFlags& PreprocessCommands::logFlags() const {
    return state_->log;
}

int PreprocessCommands::run() {
    State& s = *state_;
    if (s.threads > 0)
        setThreadCount(s.threads);
    if (*s.build.command)
        return s.build.run();
    if (*s.info.command)
        return s.info.run();
    if (*s.exportLevel.command)
        return s.exportLevel.run();
    if (*s.select.command)
        return s.select.run();
    if (*s.plot.command)
        return s.plot.run();
    return 2;
}

} // namespace k10
