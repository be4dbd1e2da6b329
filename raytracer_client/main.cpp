// k10-raytracer: a stateless ray-tracer client of the K10 cluster.
#include "k10/cli/run_main.hpp"
#include "k10/net/curve_security.hpp"
#include "k10/net/endpoint.hpp"
#include "k10/net/messaging.hpp"
#include "k10/net/tile_codec.hpp"
#include "k10/raytracer/raytracer_client.hpp"
#include "k10/util/input_error.hpp"

int main(int argc, char** argv) {
    CLI::App app{"K10 ray-tracer client: renders the tiles the image server hands out"};
    k10::RaytracerClientOptions opt;
    k10::LogFlags log;
    app.add_option("--server", opt.server, "the image server's client endpoint")->required();
    app.add_option("--model", opt.modelPath, "model file (default: fetch it from the server)");
    app.add_option("--threads", opt.threads, "render threads inside this client")
        ->capture_default_str();
    app.add_option("--in-flight", opt.inFlight, "tiles to hold at once (1-3)")
        ->capture_default_str();
    std::string encodings = "lz4,rgb8";
    app.add_option("--encodings", encodings,
                   "tile encodings to offer the server (rgb8 is always among them)")
        ->capture_default_str();
    bool insecure = false;
    app.add_flag("--insecure", insecure, "allow a server beyond loopback, unencrypted");
    std::string keyFile, serverKeyFile;
    app.add_option("--key", keyFile, "CURVE: this client's key pair (k10-keygen BASE: BASE.key)");
    app.add_option("--server-key", serverKeyFile, "CURVE: the server's public key (BASE.pub)");
    k10::addLogFlags(app, log);
    return k10::runMain("k10-raytracer", app, argc, argv, log, [&] {
        k10::keepFreedMessageMemory();
        const auto& stop = k10::stopOnSignals();
        opt.keys = k10::loadPeerKeys(keyFile, serverKeyFile);
        k10::checkEndpoint(opt.server, "--server",
                           {.bind = false,
                            .allowRemote = insecure || opt.keys.enabled(),
                            .encrypted = opt.keys.enabled()});
        if (opt.threads < 1 || opt.threads > 256)
            throw k10::InputError("--threads", "must be in [1, 256]");
        if (opt.inFlight < 1 || opt.inFlight > 3)
            throw k10::InputError("--in-flight", "must be in [1, 3]");
        opt.encodings = k10::parseEncodingList(encodings, "--encodings");
        zmq::context_t context(1);
        k10::RaytracerClient client(context, opt, stop);
        return client.run();
    });
}
