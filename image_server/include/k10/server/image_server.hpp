#pragma once
// The image server (paper §5): cuts each frame the display asks for into tiles, hands them to the
// ray-tracer clients that pull work with credits, streams finished tiles to the display, keeps
// clients alive with heartbeats, re-queues the tiles of dead clients and serves the model.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "k10/model/model.hpp"
#include "k10/net/message_codec.hpp"
#include "k10/net/messaging.hpp"
#include "k10/net/tile_results.hpp"
#include "k10/server/rate_limiter.hpp"
#include "k10/util/log_limiter.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

struct ImageServerOptions {
    std::string clientsEndpoint;
    std::string displayEndpoint;
    bool insecure = false; // --insecure: endpoints beyond loopback without encryption
    std::string modelPath; // empty: adopt the hash of the first client
    int tileSize = 32;
    int maxInFlight = 3; // credits per client (clients may ask for fewer)
    // A credit carries several tiles when they are quick: a client is given tiles while the
    // render time they are expected to take stays within credits * creditWorkMs (each tile's
    // time in the previous frame of the same size, else the client's recent average), always
    // at least one per credit and at most maxTilesPerCredit per credit (1: one tile per credit,
    // as before). Messages, not bytes, are what routing costs; bounding the work a client holds
    // in time keeps a camera change from waiting behind stale tiles.
    int maxTilesPerCredit = 16;
    double creditWorkMs = 1.0;
    int heartbeatMs = 1000;
    int missedHeartbeats = 3;
    size_t modelChunkBytes = size_t(1) << 20;
    int maxImageSide = 8192;
    double throughputLogSeconds = 5.0;
    // Validated tiles are forwarded to the display together: whenever the server's input is
    // drained (0), or once the oldest has waited this long (always at once when the frame is
    // complete). 1 ms cuts the display's messages fourfold in the routing bench, but under the
    // load we could measure at the gain was lost in the noise (its timer wakes the server too),
    // so the default adds no latency.
    double displayHoldMs = 0.0;
};

// Totals since start, for tests, the benchmark and the log.
struct ImageServerCounters {
    uint64_t framesRequested = 0, framesCompleted = 0;
    uint64_t tilesSent = 0, tilesCompleted = 0, tilesRequeued = 0;
    uint64_t lateTilesDropped = 0; // results of superseded frames
    uint64_t jobsCancelled = 0;    // jobs of superseded frames clients dropped unrendered
    uint64_t rejected = 0;         // messages refused (undecodable, out of range, ...)
    uint64_t rejectLogsSuppressed = 0, rejectRepliesSuppressed = 0; // over the rate limits
    uint64_t displaySendFailures = 0;
    // Messages through the ports (what routing costs: wake-ups and system calls per message).
    uint64_t clientMessagesIn = 0, clientMessagesOut = 0, displayMessagesIn = 0,
             displayMessagesOut = 0;
};

class ImageServer {
  public:
    ImageServer(zmq::context_t& context, ImageServerOptions options);
    ~ImageServer();
    // Serves until stop becomes true (checked at least every 100 ms).
    void run(const std::atomic<bool>& stop);
    const ImageServerCounters& counters() const { return counters_; }

  private:
    using Clock = std::chrono::steady_clock;
    struct Client {
        std::string peer, name;
        uint32_t threads = 1, credits = 1;
        bool ready = false;
        std::vector<TileEncoding> encodings{TileEncoding::Rgb8}; // what it offered
        TileEncoding jobEncoding = TileEncoding::Rgb8; // asked for in its jobs (set per frame)
        std::vector<std::pair<uint64_t, uint32_t>> inFlight; // (frame, tile)
        double renderEwmaMs = -1; // recent render time per tile (-1: none reported yet)
        Clock::time_point lastSeen;
        uint64_t tiles = 0, tilesSinceLog = 0;
        double renderMs = 0, renderMsSinceLog = 0;
        uint64_t modelServedEnd = 0; // model bytes sent so far: only the next chunk is served
    };
    struct Frame {
        uint64_t id = 0, requestId = 0;
        bool active = false;
        std::string display;
        FrameSettings settings;
        std::vector<TileRect> tiles;
        std::deque<uint32_t> queue;
        std::vector<uint8_t> done;
        uint32_t doneCount = 0, requeued = 0;
        std::set<std::string> contributors;
        Clock::time_point start;
        double firstTileMs = -1;
        std::vector<TileEncoding> displayEncodings{TileEncoding::Rgb8}; // preferred first
        uint64_t wireBytes = 0, pixelBytes = 0, clientBytes = 0;        // FrameStats
    };

    void onClientMessage(Received& msg);
    void onDisplayMessage(Received& msg);
    void handleHello(Client* existing, const std::string& peer, proto::ClientHello::Reader hello);
    void handleTileResults(Client& client, proto::TileResults::Reader results);
    // Validates one result; true when it is a new tile of the current frame (queued for the
    // display). Throws DecodeError for a result the client should not have sent.
    bool acceptTileResult(Client& client, proto::TileResult::Reader result);
    // Sends the tiles validated so far to the display in one message (before the frame's stats or
    // its successor's start, and once the oldest has waited options_.displayHoldMs).
    void flushToDisplay();
    void handleModelRequest(Client* client, const std::string& peer,
                            proto::ModelRequest::Reader request);
    void handleFrameRequest(const std::string& peer, proto::FrameRequest::Reader request);
    void dispatch();
    void fillJob(proto::TileJob::Builder job, uint32_t tileId, TileEncoding encoding) const;
    // The display's most preferred encoding that the client can produce (rgb8 at worst).
    TileEncoding chooseEncoding(const Client& client) const;
    void tick();
    void dropClient(const std::string& peer, const std::string& why);
    void finishFrame();
    void sendServerInfo(const std::string& peer);
    void reject(zmq::socket_t& socket, const std::string& peer, const std::string& port,
                const std::string& reason);
    void releaseTile(Client& client, uint64_t frameId, uint32_t tileId, bool requeue);
    // A new frame superseded the old ones: clients holding their jobs are told to drop them.
    void cancelStaleJobs();
    void handleJobsDropped(Client& client, proto::JobsDropped::Reader dropped);
    void noteRenderTime(Client& client, double renderMs);
    // Expected render time of a tile for this client (see ImageServerOptions::creditWorkMs).
    double estimateMs(const Client& client, uint64_t frameId, uint32_t tileId) const;
    // Whether a client holding `held` tiles expected to take workMs may take one of nextMs more.
    bool mayTake(const Client& client, size_t held, double workMs, double nextMs) const;
    // Every send goes through here so the waiter knows the port was touched.
    bool post(zmq::socket_t& socket, const std::string& peer, zmq::message_t&& body);

    static constexpr size_t kClientPort = 0, kDisplayPort = 1; // indices in waiter_
    // A flush to the display stays well under the display's 16 MiB message limit.
    static constexpr size_t kDisplayBatchBytes = size_t(4) << 20;

    ImageServerOptions options_;
    zmq::socket_t clients_, display_;
    std::string modelHash_;
    std::vector<char> modelBytes_;
    std::vector<LevelStats> levelStats_;
    std::map<std::string, Client> clientMap_;
    std::vector<std::string> roundRobin_;
    size_t rrCursor_ = 0;
    Frame frame_;
    uint64_t nextFrameId_ = 1;
    std::string displayPeer_;
    std::string helloPeer_; // the display that sent the last hello, and what it accepts
    std::vector<TileEncoding> helloEncodings_{TileEncoding::Rgb8};
    Clock::time_point displayLastSeen_;
    Clock::time_point nextHeartbeat_, nextThroughputLog_;
    DecodeLimits clientLimits_, displayLimits_;
    SocketWaiter waiter_;
    // Client messages of the current drain: accepted tiles' pixels are read from them in place
    // until they are flushed to the display.
    std::deque<IncomingMessage> heldInputs_;
    std::deque<Pixels> decoded_; // tiles decoded for a display that does not take their encoding
    Pixels scratch_;             // where encoded tiles are decoded to be checked
    LogLimiter rejectLog_;
    TileResultsBuilder toDisplay_;
    Clock::time_point toDisplaySince_;         // when the oldest tile in toDisplay_ was validated
    std::vector<std::vector<uint32_t>> dealt_; // dispatch(): tiles per client of roundRobin_
    std::vector<double> dealtWorkMs_;          // dispatch(): expected work per client
    // Render time of each tile of the last frame of this size (-1: not known), for estimateMs.
    std::vector<float> tileCostMs_;
    int costWidth_ = 0, costHeight_ = 0;
    ImageServerCounters counters_;
    // Reject replies: 200 a second at most (bursts of 400), the held back ones counted; the
    // reject log lines have rejectLog_.
    RateLimiter rejectReply_{200, 400};
};

} // namespace k10
