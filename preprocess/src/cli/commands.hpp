#pragma once
// One struct a subcommand: its flags (add) and its work (run).
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "k10/preprocess/pyramid/pyramid_builder.hpp"

namespace k10 {

struct BuildCommand {
    std::string input, output, report;
    int resolution = 128;
    std::optional<double> label, threshold;
    std::string rawDims, rawType, rawSpacing;
    bool relax = true;
    bool levelKernels = false;
    bool quiet = false;
    int removalsPerStep = 0;
    double floorFraction = 0.01;
    double relaxWork = PyramidOptions{}.relaxWork;
    bool dataAnywhere = false;
    std::string maxMemory;
    CLI::App* command = nullptr;

    void add(CLI::App& app, int& threads);
    int run() const;
};

struct InfoCommand {
    std::string model;
    bool json = false;
    CLI::App* command = nullptr;

    void add(CLI::App& app);
    int run() const;
};

struct ExportCommand {
    std::string model, format, output, size = "512x512", view, up, surface = "blend";
    int level = 0;
    std::optional<double> meshResolution;
    CLI::App* command = nullptr;

    void add(CLI::App& app);
    int run() const;
};

struct SelectCommand {
    std::string model;
    std::optional<double> minIou, maxHausdorffRel;
    bool json = false;
    CLI::App* command = nullptr;

    void add(CLI::App& app);
    int run() const;
};

struct PlotCommand {
    std::string model, output;
    CLI::App* command = nullptr;

    void add(CLI::App& app);
    int run() const;
};

} // namespace k10
