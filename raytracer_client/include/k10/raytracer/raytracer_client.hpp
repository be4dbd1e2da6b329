#pragma once
// The ray-tracer client of the cluster (paper §5, "n raytracer clients"): connects to the image
// server, takes tile jobs with credits, renders them and returns the pixels; reconnects with a
// bounded back-off when the server goes away. Stateless between jobs, so any client can render
// any tile.
#include <atomic>
#include <memory>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "k10/net/curve_security.hpp"
#include "k10/net/messaging.hpp"
#include "k10/net/tile_codec.hpp"

namespace k10 {

struct RaytracerClientOptions {
    std::string server;    // the image server's client endpoint
    std::string modelPath; // empty: fetch the model from the server
    int threads = 1;       // render threads inside this client
    int inFlight = 2;      // tiles to hold at once
    int heartbeatMs = kHeartbeatMs;
    std::string cacheDir; // fetched models by hash; empty: $XDG_CACHE_HOME/k10 or ~/.cache/k10
    std::vector<TileEncoding> encodings{TileEncoding::Lz4, TileEncoding::Rgb8}; // offered
    CurvePeerKeys keys; // CURVE: own pair and the server's public key (none: local endpoints)
};

class RaytracerClient {
  public:
    // Throws InputError when --model cannot be read. Sockets come from `context`, so a test can
    // run a client and a server in one process over inproc.
    RaytracerClient(zmq::context_t& context, RaytracerClientOptions options,
                    const std::atomic<bool>& stop);
    ~RaytracerClient();
    // Serves until `stop` becomes true (exit code 0) or the server refuses it (2).
    int run();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace k10
