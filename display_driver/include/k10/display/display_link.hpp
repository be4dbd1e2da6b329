#pragma once
// The display's side of the protocol: one DEALER connection to the image server's display port.
// It sends frame requests (a new camera supersedes the frame in progress), pastes the tiles of
// the current frame into a FrameCanvas as they stream in, and keeps per-frame statistics.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "k10/display/frame_canvas.hpp"
#include "k10/net/curve_security.hpp"
#include "k10/net/messaging.hpp"
#include "k10/util/log_limiter.hpp"
#include "k10/util/vec3.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

struct LevelInfo {
    uint32_t primitives = 0;
    double iou = 0, hausdorffVox = 0, hausdorffRel = 0;
    bool measured = false;
};

// What the display knows of the model's space (ServerInfo): its up convention and its grid's
// bounding box, to frame the camera.
struct ModelFrame {
    UpAxis up = UpAxis::Z;
    Vec3 boundsMin{-1, -1, -1}, boundsMax{1, 1, 1};
};

struct FrameResult {
    uint64_t frameId = 0, requestId = 0;
    FrameSettings settings; // settings.samplePass: the sample pass this frame was
    int samples = 1;        // passes the request asked for: converged after samples - 1
    bool converged() const { return settings.samplePass + 1 >= samples; }
    uint32_t tiles = 0, clients = 0, requeued = 0;
    double elapsedMs = 0, firstTileMs = 0; // server side: request received -> tiles forwarded
    double displayMs = 0, displayFirstTileMs = -1; // display side: request sent -> tiles arrived
    double firstPassDisplayMs = 0; // displayMs of the request's pass 0 (the unsampled image)
    uint64_t droppedTotal = 0;
    uint64_t cancelledJobsTotal = 0; // jobs of superseded frames clients dropped unrendered
    uint64_t wireBytes = 0, pixelBytes = 0, clientBytes = 0; // FrameStats
    uint64_t liarsDropped = 0, jobsExpired = 0;              // server totals
    std::string lastLiar;
    std::vector<std::pair<std::string, uint32_t>> clientTiles; // tiles per client, by name
};

// The latest frame whose every tile arrived: one camera pose, never a mix.
struct CompletedImage {
    int width = 0, height = 0;
    uint64_t requestId = 0;
    int samplePass = 0;          // the mean of passes 0..samplePass (sample_pass.hpp)
    uint64_t serial = 0;         // counts completions: a new picture when it changes
    std::vector<uint8_t> pixels; // RGB8, rows top to bottom
};

class DisplayLink {
  public:
    // encodings: the tile encodings to ask the server for, preferred first (rgb8 is always taken).
    // keys: CURVE (own pair, server's public key), or none for local endpoints.
    DisplayLink(const std::string& endpoint, const std::vector<TileEncoding>& encodings,
                const CurvePeerKeys& keys = {});
    ~DisplayLink();

    // Sends a camera; returns its request id. Tiles of earlier frames are ignored from now on.
    // samples > 1: while no newer request comes the server sends sample passes 1..samples-1 of
    // the same view, and the canvas shows their running mean (converging to k10-render
    // --samples with the same settings).
    uint64_t request(const FrameSettings& settings, int samples = 1);
    // Handles what arrived, waiting at most timeoutMs for the first message. Returns true when
    // a frame (a sample pass) of the latest request completed during this call.
    bool poll(int timeoutMs);

    FrameCanvas& canvas() { return canvas_; }
    const std::vector<LevelInfo>& levels() const { return levels_; }
    const ModelFrame& modelFrame() const { return model_; }
    bool hasServerInfo() const { return hasInfo_; }
    uint32_t liveClients() const { return liveClients_; }
    const FrameResult& lastCompleted() const { return last_; }
    const CompletedImage& completedImage() const { return completed_; }
    uint64_t currentRequest() const { return inProgress_.requestId; } // started by the server
    bool serverSilent() const; // no message for three heartbeats
    // Tiles of an older frame that arrived after the newer frame had started: must stay 0.
    uint64_t staleTilesAfterStart() const { return staleAfterStart_; }
    uint64_t tilesOfCurrentFrame() const { return canvas_.received(); }
    // Tiles refused because they did not decode to their rectangle (a broken or lying server).
    uint64_t undecodableTiles() const { return undecodable_; }
    std::optional<std::string> takeRejection();
    void sayBye();

  private:
    void handle(const Received& msg);

    zmq::context_t context_;
    zmq::socket_t socket_;
    std::optional<KeyRefusalWatch> refusal_; // CURVE only
    SocketWaiter waiter_;                    // one poll(2) per wait
    DecodeLimits limits_;
    uint64_t nextRequest_ = 1, pendingRequest_ = 0;
    uint64_t currentFrame_ = 0; // frame id of the latest request, once the server started it
    FrameSettings currentSettings_;
    struct Requested {
        uint64_t id;
        FrameSettings settings;
        int samples;
    };
    std::vector<Requested> requested_;
    int currentSamples_ = 1;
    std::vector<uint8_t> passTiles_; // tiles of the current later pass received (no double sums)
    uint64_t requestSentUs_ = 0;
    bool completedNow_ = false;
    FrameCanvas canvas_;
    FrameResult inProgress_, last_;
    CompletedImage completed_;
    std::vector<LevelInfo> levels_;
    ModelFrame model_;
    bool hasInfo_ = false;
    uint32_t liveClients_ = 0;
    uint64_t staleAfterStart_ = 0, lastHeardUs_ = 0, nextBeatUs_ = 0;
    uint64_t supersededFrame_ = 0; // the frame the latest start replaced
    std::optional<std::string> rejection_;
    bool byeSent_ = false;
    Pixels decoded_; // a tile is decoded here whole, then pasted: never half a tile on screen
    uint64_t undecodable_ = 0;
    LogLimiter badTileLog_;
};

} // namespace k10
