// k10-preprocess: the offline pipeline (build) and the tools around model files (info, export,
// select, plot).
#include "k10/cli/run_main.hpp"
#include "k10/preprocess/cli/preprocess_commands.hpp"

int main(int argc, char** argv) {
    CLI::App app{"k10-preprocess: segmented volumes and meshes to multiresolution implicit "
                 "skeletal models"};
    k10::PreprocessCommands commands(app);
    return k10::runMain("k10-preprocess", app, argc, argv, commands.logFlags(),
                        [&] { return commands.run(); });
}
