// The build pipeline as a library function, and the report schema the contract fixes.
#include <doctest/doctest.h>

#include "k10/preprocess/pipeline/build_pipeline.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

TEST_CASE("buildModel: synth:torus gives an exact skeleton, one loop and a report per DESIGN.md") {
    BuildRequest request;
    request.input = "synth:torus";
    request.inputOptions.resolution = 40;
    request.showProgress = false;
    request.pyramid.quiet = true;
    request.createdBy = "test";
    const BuildOutcome outcome = buildModel(request);

    CHECK(outcome.reconstructionMismatchVoxels == 0);
    CHECK(outcome.topology.b0 == 1);
    CHECK(outcome.topology.b1 == 1);
    CHECK(outcome.minimal > 0);
    CHECK(outcome.minimal <= outcome.cmb);
    CHECK(outcome.graph.nodes == outcome.model.balls.size());
    CHECK(outcome.graph.cycleRank == 1); // the spanning tree plus one loop for the hole
    CHECK(outcome.model.levelCount() >= 2);
    CHECK(outcome.model.createdBy == "test");

    const nlohmann::json report = buildReport(outcome, "synth:torus", "torus.k10", 12.5);
    for (const char* key :
         {"input", "topology", "skeleton", "graph", "levels", "timings_ms", "peak_rss_mb"})
        CHECK_MESSAGE(report.contains(key), key);
    for (const char* key : {"path", "dims", "spacing", "voxels_inside"})
        CHECK_MESSAGE(report["input"].contains(key), key);
    for (const char* key : {"dt_voxels", "cmb", "minimal", "reconstruction_mismatch_voxels"})
        CHECK_MESSAGE(report["skeleton"].contains(key), key);
    for (const char* key : {"nodes", "edges", "cycle_rank"})
        CHECK_MESSAGE(report["graph"].contains(key), key);
    for (const char* key :
         {"load", "voxelize", "edt", "skeleton", "minimality", "graph", "pyramid", "relax"})
        CHECK_MESSAGE(report["timings_ms"].contains(key), key);
    REQUIRE(report["levels"].size() == size_t(outcome.model.levelCount()));
    for (const char* key : {"level", "primitives", "coverage", "iou", "hausdorff_vox",
                            "hausdorff_rel", "b0", "b1", "iou_before_relax"})
        CHECK_MESSAGE(report["levels"][0].contains(key), key);
    CHECK(report["skeleton"]["reconstruction_mismatch_voxels"] == 0);
    CHECK(report["topology"]["b1"] == 1);
    CHECK(report["input"]["path"] == "synth:torus");
    CHECK(report["peak_rss_mb"] == 12.5);

    const std::string summary = buildSummary(outcome, "synth:torus", "torus.k10", 10, 12.5);
    CHECK(summary.find("reconstruction mismatch 0 voxels") != std::string::npos);
}

TEST_CASE("buildModel: bad input is an InputError naming it") {
    BuildRequest request;
    request.input = "synth:no-such-shape";
    request.showProgress = false;
    CHECK_THROWS_AS(buildModel(request), InputError);
}
