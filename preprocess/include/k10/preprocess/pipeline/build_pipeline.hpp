#pragma once
// The whole offline pipeline of `k10-preprocess build` (DESIGN.md's data flow) as one function,
// and the build report whose fields the contract fixes. The command only parses flags, writes
// the model and prints.
#include <nlohmann/json.hpp>
#include <string>

#include "k10/model/model.hpp"
#include "k10/preprocess/io/input_loader.hpp"
#include "k10/preprocess/pyramid/pyramid_builder.hpp"

namespace k10 {

struct BuildRequest {
    std::string input; // a volume or mesh file, or synth:NAME
    InputOptions inputOptions;
    PyramidOptions pyramid;
    bool showProgress = true;
    std::string createdBy; // recorded in the model
};

struct GraphFigures {
    size_t nodes = 0, edges = 0;
    int64_t cycleRank = 0; // E - V + components
};

struct BuildOutcome {
    Model model;           // every level; its content hash is set when it is written
    std::string inputKind; // "volume", "mesh" or "synth"
    GridGeometry grid;
    Topology topology; // of the input object
    uint64_t dtVoxels = 0, cmb = 0, minimal = 0, reconstructionMismatchVoxels = 0;
    GraphFigures graph;
    nlohmann::json timingsMs = nlohmann::json::object(); // stage -> milliseconds
    double edtMs = 0, skeletonMs = 0, minimalityMs = 0;
};

// Input -> binary object -> exact skeleton -> minimal balls -> spanning graph -> pyramid with
// errors and relaxation. Throws InputError for bad input.
BuildOutcome buildModel(const BuildRequest& request);

// The build report (DESIGN.md): input, topology, skeleton, graph, kernel, levels, model,
// timings_ms, peak_rss_mb. `modelPath` is where the model was written.
nlohmann::json buildReport(const BuildOutcome& outcome, const std::string& inputPath,
                           const std::string& modelPath, double peakRssMb);

// The few lines `build` prints when it is not quiet.
std::string buildSummary(const BuildOutcome& outcome, const std::string& inputPath,
                         const std::string& modelPath, double totalMs, double peakRssMb);

// Connected components of a level's graph over `nodes` nodes.
int64_t graphComponents(const Level& level, size_t nodes);

} // namespace k10
