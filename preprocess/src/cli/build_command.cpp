// k10-preprocess build: flags -> BuildRequest -> buildModel -> model file and report.
#include <fmt/format.h>
#include <iostream>
#include <sys/resource.h>

#include "commands.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/preprocess/pipeline/build_pipeline.hpp"
#include "k10/preprocess/pipeline/build_preflight.hpp"
#include "k10/util/atomic_file.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/timer.hpp"
#include "parse_list.hpp"

namespace k10 {
namespace {

double peakRssMb() {
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0; // ru_maxrss is in KiB on Linux
}

// "4096", "4096M", "4G": a size in MiB unless it says G (GiB) or K (KiB).
uint64_t parseMemorySize(const std::string& text) {
    size_t used = 0;
    double v = 0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    const std::string unit = text.substr(used);
    double scale = 0;
    if (unit.empty() || unit == "M" || unit == "MB" || unit == "MiB")
        scale = double(1 << 20);
    else if (unit == "G" || unit == "GB" || unit == "GiB")
        scale = double(1 << 30);
    else if (unit == "K" || unit == "KB" || unit == "KiB")
        scale = 1024.0;
    if (used == 0 || scale == 0 || !(v > 0) || v * scale > 1e18)
        throw InputError("--max-memory", "'" + text + "' is not a size such as 4096M or 4G");
    return uint64_t(v * scale);
}

} // namespace

void BuildCommand::add(CLI::App& app, int& threads) {
    command = app.add_subcommand("build", "build a model file from a volume, a mesh or synth:NAME");
    command
        ->add_option("INPUT", input,
                     "volume (.nrrd .nhdr .nii[.gz] .inr[.gz] .mha .mhd .raw), mesh (.off .ply "
                     ".obj .stl) or synth:sphere|torus|genus2|hollow|tube-knot")
        ->required();
    command->add_option("-o,--output", output, "model file to write (MODEL.k10)")->required();
    command
        ->add_option("--resolution", resolution,
                     "voxels along the longest side, for meshes and synth: shapes")
        ->capture_default_str();
    auto* labelOpt = command->add_option("--label", label, "object = voxels equal to V");
    command->add_option("--threshold", threshold, "object = voxels >= T")->excludes(labelOpt);
    command->add_option("--dims", rawDims, "raw volumes: X,Y,Z");
    command->add_option("--type", rawType, "raw volumes: uint8|int16|uint16|float32");
    command->add_option("--spacing", rawSpacing, "raw volumes: SX,SY,SZ (default 1,1,1)");
    auto* relaxFlag =
        command->add_flag("--relax", relax, "optimise the primitives of each level (default)");
    command->add_flag("--no-relax{false}", relax, "skip relaxation")->excludes(relaxFlag);
    command
        ->add_option("--removals-per-step", removalsPerStep,
                     "primitives removed per decimation step (0 = 30 % of the level)")
        ->check(CLI::Range(0, 1 << 30))
        ->capture_default_str();
    command
        ->add_option("--floor", floorFraction,
                     "stop the pyramid at this share of level 0's primitives (0..1)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    command
        ->add_option("--relax-work", relaxWork,
                     "relaxation budget over all levels, in voxels of the scored moves' support "
                     "boxes (0 = unlimited; the same value gives the same model on any machine)")
        ->check(CLI::Range(0.0, 1e15))
        ->capture_default_str();
    command->add_flag("--level-kernels", levelKernels,
                      "fit each level's own blend kernel and ball strengths against the surface "
                      "figures (smoother levels; frames about twice as slow, build about 3x CPU)");
    command->add_option("--report", report, "write the build report as JSON ('-' = stdout)");
    command->add_option("--max-memory", maxMemory,
                        "refuse a build whose memory estimate exceeds this (MiB, or 8G; default "
                        "3/4 of the RAM or of ulimit -v)");
    command->add_flag("--allow-data-anywhere", dataAnywhere,
                      "read a detached data file a header names outside the header's folder");
    command->add_flag("--quiet", quiet, "only warnings and errors");
    command->add_option("--threads", threads, "worker threads")->check(CLI::Range(1, 256));
}

int BuildCommand::run() const {
    Timer total;
    BuildRequest request;
    request.input = input;
    request.inputOptions.resolution = resolution;
    request.inputOptions.selection.label = label;
    request.inputOptions.selection.threshold = threshold;
    if (!rawDims.empty())
        request.inputOptions.raw.dims = parseList<3, int64_t>(rawDims, "--dims");
    if (!rawSpacing.empty())
        request.inputOptions.raw.spacing = parseList<3, double>(rawSpacing, "--spacing");
    request.inputOptions.raw.type = rawType;
    request.inputOptions.data.anywhere = dataAnywhere;
    if (!maxMemory.empty())
        setMemoryBudget(parseMemorySize(maxMemory));
    if (resolution <= 0 || resolution > 2048)
        throw InputError("--resolution", fmt::format("{} is out of range (1 to 2048)", resolution));
    // Outputs are checked before the work: a bad path must not cost a whole build.
    checkOutputPath(output, "-o");
    if (!report.empty() && report != "-")
        checkOutputPath(report, "--report");
    request.pyramid.relax = relax;
    request.pyramid.quiet = quiet;
    request.pyramid.removalsPerStep = removalsPerStep;
    request.pyramid.floorFraction = floorFraction;
    request.pyramid.relaxWork = relaxWork;
    request.pyramid.levelKernels = levelKernels;
    request.showProgress = !quiet;
    request.createdBy = "k10-preprocess " K10_VERSION;

    BuildOutcome outcome = buildModel(request);
    // The exactness check failed: an internal failure (exit 1), and no model file is left.
    if (outcome.reconstructionMismatchVoxels != 0)
        throw std::runtime_error(fmt::format("{}: the balls miss {} voxels of the object; no "
                                             "model written",
                                             input, outcome.reconstructionMismatchVoxels));
    Timer t;
    writeModel(outcome.model, output);
    outcome.timingsMs["write"] = t.elapsedMs();
    outcome.timingsMs["total"] = total.elapsedMs();

    const nlohmann::json reportJson = buildReport(outcome, input, output, peakRssMb());
    if (!report.empty()) {
        if (report == "-")
            std::cout << reportJson.dump(2) << "\n";
        else
            writeFileAtomically(report,
                                [&](std::ostream& out) { out << reportJson.dump(2) << "\n"; });
    }
    if (!quiet && report != "-")
        std::cout << buildSummary(outcome, input, output, total.elapsedMs(), peakRssMb());
    return outcome.reconstructionMismatchVoxels == 0 ? 0 : 1;
}

} // namespace k10
