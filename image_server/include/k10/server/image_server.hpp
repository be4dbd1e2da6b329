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
#include "k10/view/render_types.hpp"

namespace k10 {

class ZapHandler;

struct ImageServerOptions {
    std::string clientsEndpoint;
    std::string displayEndpoint;
    std::string modelPath; // empty: adopt the hash of the first (authenticated) client
    // CURVE: the server's key pair and the allowlists of client and display public keys (a file
    // of keys or a folder of *.pub files). All three or none; with them, tcp:// endpoints
    // beyond loopback are allowed and every connection is authenticated by the ZAP handler.
    std::string keyFile, clientKeys, displayKeys;
    int tileSize = 32;
    int maxInFlight = 3; // credits per client (clients may ask for fewer)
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
    // Trust. A job not returned by its deadline (this floor, or jobDeadlineFactor times the
    // slowest recent round trip, whichever is longer) is handed to another client, and the slow
    // client's credits halve; at 0 it gets no work for benchMs, then one credit again.
    double jobDeadlineMs = 500, jobDeadlineFactor = 4, benchMs = 5000;
    // Spot checks: this share of the tiles (chosen by a hash of frame and tile, so the same run
    // checks the same tiles), and every tile of a client's first probationTiles, is rendered by
    // two clients and forwarded only when they agree; on disagreement a third client decides
    // and the odd one out is dropped as a liar. Needs two ready clients.
    double spotCheckShare = 0.03;
    uint32_t probationTiles = 4;
};

// Totals since start, for tests, the benchmark and the log.
struct ImageServerCounters {
    uint64_t framesRequested = 0, framesCompleted = 0;
    uint64_t tilesSent = 0, tilesCompleted = 0, tilesRequeued = 0;
    uint64_t lateTilesDropped = 0; // results of superseded frames
    uint64_t rejected = 0;         // messages refused (undecodable, out of range, ...)
    uint64_t displaySendFailures = 0;
    uint64_t jobsExpired = 0;     // jobs re-issued after their deadline
    uint64_t tilesChecked = 0;    // tiles rendered twice and compared
    uint64_t liarsDropped = 0;    // clients whose pixels disagreed with two others
    uint64_t tilesRedone = 0;     // unchecked tiles of a liar's, rendered again once it was caught
    uint64_t displaysRefused = 0; // hellos and requests of a display that does not own the stream
    uint64_t wrongRole = 0;       // messages whose CURVE role does not match the port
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
    struct Job {
        uint64_t frame = 0;
        uint32_t tile = 0;
        Clock::time_point sent, deadline;
        bool expired = false; // re-issued elsewhere; a late result is still accepted quietly
    };
    struct Client {
        std::string peer, name, userId;
        uint32_t threads = 1, credits = 1, granted = 1;
        uint32_t timelyStreak = 0, checksPassed = 0;
        Clock::time_point benchedUntil;
        bool ready = false;
        std::vector<Job> inFlight;
        Clock::time_point lastSeen;
        uint64_t tiles = 0, tilesSinceLog = 0;
        double renderMs = 0, renderMsSinceLog = 0;
    };
    // One tile of the current frame. A checked tile collects copies until two agree.
    struct TileState {
        uint8_t wanted = 1; // agreeing copies needed: 1, 2 (spot check), 3+ (dispute)
        bool decided = false, forwarded = false;
        std::vector<std::string> holders; // clients with a live job for it
        std::vector<std::string> tried;   // clients that gave a copy or let a job expire
        std::vector<std::pair<std::string, std::vector<uint8_t>>> copies; // (client, pixels)
        std::string uncheckedFrom; // forwarded unchecked: the client that rendered it
    };
    struct Frame {
        uint64_t id = 0, requestId = 0;
        bool active = false;
        std::string display;
        FrameSettings settings;
        std::vector<TileRect> tiles;
        std::deque<uint32_t> queue; // one entry per copy still to hand out
        std::vector<TileState> state;
        uint32_t doneCount = 0, requeued = 0;
        std::set<std::string> contributors;
        Clock::time_point start;
        double firstTileMs = -1;
    };

    void onClientMessage(Received& msg);
    void onDisplayMessage(Received& msg);
    void handleHello(Client* existing, const std::string& peer, const std::string& userId,
                     proto::ClientHello::Reader hello);
    void handleTileResults(Client& client, proto::TileResults::Reader results);
    // Validates one result; true when it is a new tile of the current frame (queued for the
    // display). Throws DecodeError for a result the client should not have sent.
    bool acceptTileResult(Client& client, proto::TileResult::Reader result);
    // Sends the tiles validated so far to the display in one message (before the frame's stats or
    // its successor's start, and once the oldest has waited options_.displayHoldMs).
    void flushToDisplay();
    void handleModelRequest(const std::string& peer, proto::ModelRequest::Reader request);
    // True when the request was valid and started a frame.
    bool handleFrameRequest(const std::string& peer, proto::FrameRequest::Reader request);
    void dispatch();
    void fillJob(proto::TileJob::Builder job, uint32_t tileId) const;
    void tick();
    void dropClient(const std::string& peer, const std::string& why);
    void finishFrame();
    void sendServerInfo(const std::string& peer);
    void reject(zmq::socket_t& socket, const std::string& peer, const std::string& port,
                const std::string& reason);
    void releaseTile(Client& client, uint64_t frameId, uint32_t tileId, bool requeue);
    // Queues copies of a tile of the current frame until enough are held or received.
    void requeueIfNeeded(uint32_t tileId);
    // A copy of a checked tile arrived: forwards it once copies agree, names the liar otherwise.
    bool onCheckedCopy(Client& client, uint32_t tileId, const TileRect& rect,
                       const kj::ArrayPtr<const kj::byte>& pixels, double renderMs);
    void forwardTile(uint32_t tileId, const TileRect& rect, const uint8_t* pixels, size_t size,
                     double renderMs);
    void expireJobs();
    // A liar was caught: its unchecked tiles of the current frame are rendered again (checked),
    // and their new pixels paint over the old ones on the display.
    void redoTilesOf(const std::string& liar);
    // The next tile from the queue this client may take (not holding or having given a copy).
    bool takeTileFor(size_t rrIndex, uint32_t& tileId);
    // Checked tiles no other client can give a copy of: settled with what there is.
    void settleStarvedTiles();
    Clock::duration jobDeadline() const;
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
    std::string displayPeer_, displayUserId_; // the display that owns the frame stream
    Clock::time_point displayLastSeen_;
    Clock::time_point nextHeartbeat_, nextThroughputLog_;
    DecodeLimits clientLimits_, displayLimits_;
    SocketWaiter waiter_;
    // Client messages of the current drain: accepted tiles' pixels are read from them in place
    // until they are flushed to the display.
    std::deque<IncomingMessage> heldInputs_;
    TileResultsBuilder toDisplay_;
    Clock::time_point toDisplaySince_;         // when the oldest tile in toDisplay_ was validated
    std::vector<std::vector<uint32_t>> dealt_; // dispatch(): tiles per client of roundRobin_
    ImageServerCounters counters_;
    bool curve_ = false;
    std::unique_ptr<ZapHandler> zap_;
    std::set<std::string> banned_;  // user ids (CURVE) or routing ids of clients caught lying
    double slowestRoundTripMs_ = 0; // decaying maximum of timely jobs' round trips
    std::string lastLiar_;
};

} // namespace k10
