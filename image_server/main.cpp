// k10-image-server: cuts the display's frames into tiles for the ray-tracer clients.
#include "k10/cli/run_main.hpp"
#include "k10/server/image_server.hpp"
#include "k10/util/input_error.hpp"

int main(int argc, char** argv) {
    CLI::App app{"K10 image server: tiles frames out to ray-tracer clients, streams them to the "
                 "display"};
    k10::ImageServerOptions opt;
    k10::LogFlags log;
    app.add_option("--clients", opt.clientsEndpoint,
                   "endpoint the ray-tracer clients connect to (or a bare PORT: all interfaces)")
        ->required();
    app.add_option("--display", opt.displayEndpoint, "endpoint the display connects to (or PORT)")
        ->required();
    app.add_option("--model", opt.modelPath, "model to serve to clients started without --model");
    app.add_option("--tile", opt.tileSize, "tile side in pixels")->capture_default_str();
    app.add_option("--max-in-flight", opt.maxInFlight,
                   "credits per client (each carries one tile or several quick ones)")
        ->capture_default_str();
    app.add_option("--tiles-per-credit", opt.maxTilesPerCredit,
                   "most tiles one credit carries (1: one tile per credit)")
        ->capture_default_str();
    app.add_option("--heartbeat-ms", opt.heartbeatMs, "heartbeat interval")->capture_default_str();
    app.add_option("--display-hold-ms", opt.displayHoldMs,
                   "longest a finished tile may wait to share a message to the display (0: "
                   "until the server's input is drained)")
        ->capture_default_str();
    app.add_flag("--insecure", opt.insecure,
                 "allow endpoints beyond loopback (a bare port, tcp://*:PORT) without CURVE "
                 "keys, unencrypted");
    app.add_option("--key", opt.keyFile,
                   "CURVE: this server's key pair (k10-keygen BASE writes BASE.key)");
    app.add_option("--client-keys", opt.clientKeys,
                   "CURVE: allowlist of client public keys (a file of keys or a folder of .pub)");
    app.add_option("--display-keys", opt.displayKeys,
                   "CURVE: allowlist of display public keys (a file of keys or a folder of .pub)");
    app.add_option("--job-deadline-ms", opt.jobDeadlineMs,
                   "shortest time a client gets for a job before it is re-issued")
        ->capture_default_str();
    app.add_option("--spot-check", opt.spotCheckShare,
                   "share of tiles rendered by two clients and compared")
        ->capture_default_str();
    app.add_option("--probation-tiles", opt.probationTiles,
                   "tiles of each new client that are all checked")
        ->capture_default_str();
    k10::addLogFlags(app, log);
    return k10::runMain("k10-image-server", app, argc, argv, log, [&] {
        k10::keepFreedMessageMemory();
        const auto& stop = k10::stopOnSignals();
        if (opt.heartbeatMs < 10 || opt.heartbeatMs > 60000)
            throw k10::InputError("--heartbeat-ms", "must be in [10, 60000]");
        if (!(opt.displayHoldMs >= 0 && opt.displayHoldMs <= 100))
            throw k10::InputError("--display-hold-ms", "must be in [0, 100]");
        zmq::context_t context(1);
        k10::ImageServer server(context, opt);
        server.run(stop);
        return 0;
    });
}
