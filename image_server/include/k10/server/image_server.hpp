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

class ZapHandler;

struct ImageServerOptions {
    std::string clientsEndpoint;
    std::string displayEndpoint;
    std::string modelPath; // empty: adopt the hash of the first (authenticated) client
    // CURVE: the server's key pair and the allowlists of client and display public keys (a file
    // of keys or a folder of *.pub files). All three or none; with them, endpoints beyond
    // loopback are allowed (encrypted) and every connection is authenticated by the ZAP handler.
    std::string keyFile, clientKeys, displayKeys;
    bool insecure = false; // --insecure: endpoints beyond loopback without keys, unencrypted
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
    uint64_t jobsCancelled = 0;    // jobs of superseded frames clients dropped unrendered
    uint64_t rejected = 0;         // messages refused (undecodable, out of range, ...)
    uint64_t rejectLogsSuppressed = 0, rejectRepliesSuppressed = 0; // over the rate limits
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
        std::vector<TileEncoding> encodings{TileEncoding::Rgb8}; // what it offered
        TileEncoding jobEncoding = TileEncoding::Rgb8; // asked for in its jobs (set per frame)
        std::vector<Job> inFlight;
        double renderEwmaMs = -1; // recent render time per tile (-1: none reported yet)
        Clock::time_point lastSeen;
        uint64_t tiles = 0, tilesSinceLog = 0;
        double renderMs = 0, renderMsSinceLog = 0;
        uint64_t modelServedEnd = 0; // model bytes sent so far: only the next chunk is served
    };
    // One tile of the current frame. A checked tile collects copies until two agree.
    struct TileState {
        uint8_t wanted = 1; // agreeing copies needed: 1, 2 (spot check), 3+ (dispute)
        bool decided = false, forwarded = false;
        std::vector<std::string> holders; // clients with a live job for it
        std::vector<std::string> tried;   // clients that gave a copy or let a job expire
        std::vector<std::pair<std::string, std::vector<uint8_t>>> copies; // (client, RGB8)
        std::string uncheckedFrom; // forwarded unchecked: the client that rendered it
    };
    struct Frame {
        uint64_t id = 0, requestId = 0;
        bool active = false;
        int samples = 1; // passes of the request; settings.samplePass is this frame's
        std::string display;
        FrameSettings settings;
        std::vector<TileRect> tiles;
        std::deque<uint32_t> queue; // one entry per copy still to hand out
        std::vector<TileState> state;
        uint32_t doneCount = 0, requeued = 0;
        std::set<std::string> contributors;
        std::map<std::string, uint32_t> tilesByClient; // client name -> tiles of this frame
        Clock::time_point start;
        double firstTileMs = -1;
        std::vector<TileEncoding> displayEncodings{TileEncoding::Rgb8}; // preferred first
        uint64_t wireBytes = 0, pixelBytes = 0, clientBytes = 0;        // FrameStats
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
    void handleModelRequest(Client* client, const std::string& peer,
                            proto::ModelRequest::Reader request);
    // True when the request was valid and started a frame.
    bool handleFrameRequest(const std::string& peer, proto::FrameRequest::Reader request);
    // Starts frame `s` (one sample pass of a request) for the display `peer`: tells it, cancels
    // the jobs of older frames; dispatch() hands the tiles out.
    void beginFrame(const std::string& peer, uint64_t requestId, const FrameSettings& s,
                    int samples);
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
    // Queues copies of a tile of the current frame until enough are held or received.
    void requeueIfNeeded(uint32_t tileId);
    // A copy of a checked tile arrived (decoded to RGB8, so clients that encode differently
    // agree): forwards it once copies agree, names the liar otherwise.
    bool onCheckedCopy(Client& client, uint32_t tileId, const TileRect& rect,
                       std::vector<uint8_t>&& rgb, size_t clientBytes, double renderMs);
    void forwardTile(uint32_t tileId, const TileRect& rect, TileEncoding encoding,
                     const uint8_t* pixels, size_t size, size_t clientBytes, double renderMs);
    void expireJobs();
    // A liar was caught: its unchecked tiles of the current frame are rendered again (checked),
    // and their new pixels paint over the old ones on the display.
    void redoTilesOf(const std::string& liar);
    // The next tile from the queue this client may take (not holding or having given a copy),
    // if it fits the work the client may hold (mayTake); its expected time in `ms`.
    bool takeTileFor(size_t rrIndex, uint32_t& tileId, double& ms);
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
    uint8_t modelUp_ = 0;        // the model's UpAxis code, told to displays
    Vec3 boundsMin_, boundsMax_; // the model grid's box, told to displays
    std::vector<char> modelBytes_;
    std::vector<LevelStats> levelStats_;
    bool modelHasReference_ = false; // the model stores a reference distance field
    std::map<std::string, Client> clientMap_;
    std::vector<std::string> roundRobin_;
    size_t rrCursor_ = 0;
    Frame frame_;
    uint64_t nextFrameId_ = 1;
    std::string displayPeer_, displayUserId_; // the display that owns the frame stream
    std::string helloPeer_; // the display that sent the last accepted hello, and what it accepts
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
    bool curve_ = false;
    std::unique_ptr<ZapHandler> zap_;
    std::set<std::string> banned_;  // user ids (CURVE) or routing ids of clients caught lying
    double slowestRoundTripMs_ = 0; // decaying maximum of timely jobs' round trips
    std::string lastLiar_;
};

} // namespace k10
