// k10-preprocess plot: the levels' errors against their primitive counts.
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/preprocess/export/error_plot.hpp"

namespace k10 {

void PlotCommand::add(CLI::App& app) {
    command = app.add_subcommand("plot", "plot IoU and Hausdorff against primitives");
    command->add_option("MODEL", model, "model file")->required();
    command->add_option("-o,--output", output, "errors.png or errors.svg")->required();
}

int PlotCommand::run() const {
    plotErrors(readModel(model), output);
    spdlog::info("wrote {}", output);
    return 0;
}

} // namespace k10
