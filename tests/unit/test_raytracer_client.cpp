// The ray-tracer client as a class: a real client and a real image server in this process
// (clients over inproc), a display link over ipc; the frame they make equals k10-render's.
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <unistd.h>

#include "k10/display/display_link.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/preprocess/pipeline/build_pipeline.hpp"
#include "k10/raytracer/raytracer_client.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/render/tile_renderer.hpp"
#include "k10/server/image_server.hpp"

using namespace k10;

namespace {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        path = std::filesystem::temp_directory_path() /
               ("k10-client-test-" + std::to_string(::getpid()));
        std::filesystem::create_directories(path);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
};

Model sphereModel() {
    BuildRequest request;
    request.input = "synth:sphere";
    request.inputOptions.resolution = 24;
    request.showProgress = false;
    request.pyramid.quiet = true;
    return buildModel(request).model;
}

} // namespace

TEST_CASE("RaytracerClient renders a frame through the server, identical to renderFrame") {
    TempDir dir;
    Model model = sphereModel();
    const std::string modelPath = (dir.path / "sphere.k10").string();
    writeModel(model, modelPath);

    zmq::context_t context(1);
    std::atomic<bool> stop{false};
    ImageServerOptions serverOptions;
    serverOptions.clientsEndpoint = "inproc://k10-client-test";
    serverOptions.displayEndpoint = "ipc://" + (dir.path / "display.sock").string();
    serverOptions.modelPath = modelPath;
    serverOptions.tileSize = 16;
    ImageServer server(context, serverOptions);
    std::thread serverThread([&] { server.run(stop); });

    RaytracerClientOptions clientOptions;
    clientOptions.server = serverOptions.clientsEndpoint;
    clientOptions.modelPath = modelPath;
    RaytracerClient client(context, clientOptions, stop);
    int clientExit = -1;
    std::thread clientThread([&] { clientExit = client.run(); });

    FrameSettings settings;
    settings.width = 64;
    settings.height = 48;
    settings.level = model.levelCount() - 1; // the coarsest level: its balls are changed ones too
    bool complete = false;
    {
        DisplayLink display(serverOptions.displayEndpoint);
        display.request(settings);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (!complete && std::chrono::steady_clock::now() < deadline)
            complete = display.poll(100);
        REQUIRE(complete);
        const Pixels expected = renderFrame(*prepareLevel(model, settings.level), settings);
        CHECK(display.canvas().pixels() == expected);
        display.sayBye();
    }
    stop = true;
    clientThread.join();
    serverThread.join();
    CHECK(clientExit == 0);
    CHECK(server.counters().tilesCompleted >= 12); // 64x48 in 16x16 tiles
}
