#pragma once
// The subcommands of k10-preprocess (build, info, export, select, plot): each adds its flags to
// the application and runs when chosen. The executable's main only hands them to runMain.
#include <CLI/CLI.hpp>
#include <memory>

#include "k10/cli/run_main.hpp"

namespace k10 {

class PreprocessCommands {
  public:
    explicit PreprocessCommands(CLI::App& app);
    ~PreprocessCommands();
    // Runs the chosen subcommand; returns the exit code.
    int run();
    // Filled by parsing: --quiet of `build`.
    const LogFlags& logFlags() const;

  private:
    struct State;
    std::unique_ptr<State> state_;
};

} // namespace k10
