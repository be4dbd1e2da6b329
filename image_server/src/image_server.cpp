#include "k10/server/image_server.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <spdlog/spdlog.h>

#include "k10/model/model_reader.hpp"
#include "k10/net/endpoint.hpp"
#include "k10/server/tile_plan.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {

namespace {

using Body = proto::Envelope::Body;

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

std::string shortPeer(const std::string& peer) {
    static const char* hex = "0123456789abcdef";
    std::string s;
    for (unsigned char c : peer) {
        s += hex[c >> 4];
        s += hex[c & 15];
    }
    return s;
}

std::vector<char> readAllBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path, "cannot open model file");
    return std::vector<char>((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
}

} // namespace

ImageServer::ImageServer(zmq::context_t& context, ImageServerOptions options)
    : options_(std::move(options)), clients_(context, zmq::socket_type::router),
      display_(context, zmq::socket_type::router) {
    if (options_.tileSize < 4 || options_.tileSize > 512)
        throw InputError("--tile", "tile size must be in [4, 512]");
    if (options_.maxInFlight < 1 || options_.maxInFlight > int(kMaxTilesInFlight))
        throw InputError("--max-in-flight", "must be in [1, 64]");
    if (options_.maxTilesPerCredit < 1 || options_.maxTilesPerCredit > int(kMaxTilesInFlight))
        throw InputError("--tiles-per-credit", "must be in [1, 64]");
    EndpointPolicy policy{.bind = true, .allowRemote = options_.insecure};
    Endpoint clientsAt = checkEndpoint(options_.clientsEndpoint, "--clients", policy);
    Endpoint displayAt = checkEndpoint(options_.displayEndpoint, "--display", policy);
    options_.clientsEndpoint = clientsAt.zmq; // what is bound (a bare port is tcp://*:PORT)
    options_.displayEndpoint = displayAt.zmq;
    if (!options_.modelPath.empty()) {
        Model model = readModel(options_.modelPath);
        modelHash_ = model.contentHash;
        for (const Level& l : model.levels)
            levelStats_.push_back(l.stats);
        modelBytes_ = readAllBytes(options_.modelPath);
        spdlog::info("model {} ({} levels, {} bytes, hash {})", options_.modelPath,
                     levelStats_.size(), modelBytes_.size(), modelHash_);
    }
    // A client's results hold at most one tile of tile^2 RGB8 pixels per credit; allow headroom
    // for the envelope.
    size_t tileBytes =
        std::max(maxEncodedBytes(TileEncoding::Rgb8, options_.tileSize, options_.tileSize),
                 maxEncodedBytes(TileEncoding::Lz4, options_.tileSize, options_.tileSize));
    // A client's results hold at most the tiles it was given: kMaxTilesInFlight.
    size_t maxTiles = std::min<size_t>(kMaxTilesInFlight, size_t(options_.maxInFlight) *
                                                              size_t(options_.maxTilesPerCredit));
    clientLimits_.maxBytes = std::max<size_t>(maxTiles * (tileBytes + 256) + 4096, 64 * 1024);
    displayLimits_.maxBytes = 16 * 1024; // frame requests and hellos are tiny
    configureSocket(clients_, true);
    configureSocket(display_, true);
    bindEndpoint(clients_, clientsAt, "--clients");
    bindEndpoint(display_, displayAt, "--display");
    waiter_.add(clients_, true); // kClientPort
    waiter_.add(display_, true); // kDisplayPort
    spdlog::info("serving clients on {} and the display on {} (tile {}, {} in flight per client)",
                 options_.clientsEndpoint, options_.displayEndpoint, options_.tileSize,
                 options_.maxInFlight);
}

ImageServer::~ImageServer() = default;

bool ImageServer::post(zmq::socket_t& socket, const std::string& peer, zmq::message_t&& body) {
    bool toClient = &socket == &clients_;
    waiter_.touched(toClient ? kClientPort : kDisplayPort);
    ++(toClient ? counters_.clientMessagesOut : counters_.displayMessagesOut);
    return sendMessage(socket, peer, std::move(body));
}

void ImageServer::run(const std::atomic<bool>& stop) {
    nextHeartbeat_ = Clock::now();
    nextThroughputLog_ =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.throughputLogSeconds));
    while (!stop.load()) {
        // Drain in bounded batches so neither port can starve the other or the timers. What a
        // drain freed goes out once it ends, each client's new jobs in one message: messages, not
        // bytes, are what routing costs, and a drain ends as soon as the input is idle.
        if (waiter_.shouldRead(kClientPort)) {
            for (int i = 0; i < 256; ++i) {
                auto m = waiter_.receive(kClientPort);
                if (!m)
                    break;
                ++counters_.clientMessagesIn;
                onClientMessage(*m);
            }
            dispatch();
        }
        if (waiter_.shouldRead(kDisplayPort)) {
            for (int i = 0; i < 64; ++i) {
                auto m = waiter_.receive(kDisplayPort);
                if (!m)
                    break;
                ++counters_.displayMessagesIn;
                onDisplayMessage(*m);
            }
        }
        dispatch();
        tick();
        // Validated tiles go to the display together once the oldest has waited displayHoldMs
        // (and always before the frame's stats or its successor's start).
        auto held = Clock::now() - toDisplaySince_;
        auto hold = std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double, std::milli>(options_.displayHoldMs));
        if (!toDisplay_.empty() && held >= hold)
            flushToDisplay();
        if (toDisplay_.empty()) {
            heldInputs_.clear(); // no tile refers to them any more
            decoded_.clear();
        }
        auto timeout = std::chrono::microseconds(50000);
        if (!toDisplay_.empty())
            timeout = std::min(timeout, std::chrono::ceil<std::chrono::microseconds>(hold - held));
        waiter_.wait(timeout); // returns at once while a port may still hold input
    }
    // Tell the clients we are going so they start reconnecting at once.
    for (auto& [peer, c] : clientMap_) {
        OutgoingMessage bye;
        bye.body().initBye().setReason("server shutting down");
        post(clients_, peer, bye.toZmq());
    }
    spdlog::info("stopped: {} frames completed, {} tiles, {} late tiles dropped, {} jobs of "
                 "superseded frames cancelled unrendered, {} rejected ({} log lines and {} "
                 "replies held back by the rate limits)",
                 counters_.framesCompleted, counters_.tilesCompleted, counters_.lateTilesDropped,
                 counters_.jobsCancelled, counters_.rejected, counters_.rejectLogsSuppressed,
                 counters_.rejectRepliesSuppressed);
}

void ImageServer::reject(zmq::socket_t& socket, const std::string& peer, const std::string& port,
                         const std::string& reason) {
    ++counters_.rejected;
    // A hostile or broken peer can send bad messages as fast as it likes: the log is limited,
    // and so are the replies (each one costs a send), the held back ones counted.
    if (rejectLog_.allow()) {
        if (rejectLog_.suppressed() > 0)
            spdlog::warn("({} more rejections not logged)", rejectLog_.suppressed());
        spdlog::warn("rejected message from {} peer {}: {}", port, shortPeer(peer), reason);
    } else {
        ++counters_.rejectLogsSuppressed;
    }
    if (!rejectReply_.allow(Clock::now())) {
        ++counters_.rejectRepliesSuppressed;
        return;
    }
    OutgoingMessage out;
    out.body().initReject().setReason(reason);
    post(socket, peer, out.toZmq());
}

void ImageServer::onClientMessage(Received& msg) {
    if (msg.extraFrames > 0) {
        reject(clients_, msg.peer, "client", "unexpected multipart message");
        return;
    }
    try {
        // Kept while the tiles waiting for the display may point into it (see run()).
        const IncomingMessage& in = heldInputs_.emplace_back(std::move(msg.body), clientLimits_);
        auto it = clientMap_.find(msg.peer);
        Client* client = it == clientMap_.end() ? nullptr : &it->second;
        if (client)
            client->lastSeen = Clock::now();
        guardDecode([&] {
            auto body = in.envelope().getBody();
            switch (body.which()) {
            case Body::CLIENT_HELLO:
                handleHello(client, msg.peer, body.getClientHello());
                break;
            case Body::MODEL_REQUEST:
                handleModelRequest(client, msg.peer, body.getModelRequest());
                break;
            case Body::HEARTBEAT:
                if (!client)
                    throw DecodeError("unknown client: send a hello first");
                break;
            case Body::CLIENT_READY: {
                if (!client)
                    throw DecodeError("unknown client: send a hello first");
                std::string hash = body.getClientReady().getModelHash();
                if (hash != modelHash_) {
                    dropClient(msg.peer, "ready with model hash " + hash);
                    OutgoingMessage w;
                    auto wb = w.body().initWelcome();
                    wb.setAccepted(false);
                    wb.setReason("model hash " + hash + " differs from the server's " + modelHash_);
                    wb.setModelHash(modelHash_);
                    post(clients_, msg.peer, w.toZmq());
                    break;
                }
                client->ready = true;
                spdlog::info("client {} ready", client->name);
                break;
            }
            case Body::TILE_RESULTS:
                if (!client)
                    throw DecodeError("unknown client: send a hello first");
                handleTileResults(*client, body.getTileResults());
                break;
            case Body::JOBS_DROPPED:
                if (!client)
                    throw DecodeError("unknown client: send a hello first");
                handleJobsDropped(*client, body.getJobsDropped());
                break;
            case Body::BYE:
                if (client)
                    dropClient(msg.peer,
                               std::string("said bye: ") + body.getBye().getReason().cStr());
                break;
            default:
                throw DecodeError(std::string("unexpected ") + bodyName(body.which()) +
                                  " on the client port");
            }
            return 0;
        });
    } catch (const DecodeError& e) {
        reject(clients_, msg.peer, "client", e.what());
    }
}

void ImageServer::handleHello(Client* existing, const std::string& peer,
                              proto::ClientHello::Reader hello) {
    // A hello again on the same connection keeps what the model window has sent (a client
    // starts a new fetch on a new connection): saying hello cannot reopen the window.
    const uint64_t modelServedEnd = existing ? existing->modelServedEnd : 0;
    if (existing)
        dropClient(peer, "said hello again");
    std::string hash = hello.getModelHash();
    OutgoingMessage out;
    auto w = out.body().initWelcome();
    w.setHeartbeatMs(uint32_t(options_.heartbeatMs));
    if (modelHash_.empty() && !hash.empty()) {
        modelHash_ = hash; // no --model: the first client defines what the cluster renders
        spdlog::info("adopted model hash {} from the first client", hash);
    }
    w.setModelHash(modelHash_);
    w.setModelSize(modelBytes_.size());
    std::string refusal;
    if (hash.empty() && modelBytes_.empty())
        refusal = "the server has no model to serve: start the client with --model";
    else if (!hash.empty() && hash != modelHash_)
        refusal = "model hash " + hash + " differs from the server's " + modelHash_;
    if (!refusal.empty()) {
        w.setAccepted(false);
        w.setReason(refusal);
        spdlog::warn("refused client {} ({}): {}", hello.getName().cStr(), shortPeer(peer),
                     refusal);
        post(clients_, peer, out.toZmq());
        return;
    }
    Client c;
    c.peer = peer;
    c.name = std::string(hello.getName().cStr()) + "/" + shortPeer(peer).substr(0, 8);
    c.threads = std::max<uint32_t>(1, hello.getThreads());
    c.credits = std::clamp<uint32_t>(hello.getMaxInFlight(), 1, uint32_t(options_.maxInFlight));
    c.ready = !hash.empty();
    c.modelServedEnd = modelServedEnd;
    c.encodings = readEncodings(hello.getEncodings());
    c.jobEncoding = chooseEncoding(c);
    c.lastSeen = Clock::now();
    w.setAccepted(true);
    w.setMaxInFlight(c.credits);
    spdlog::info("client {} joined ({} threads, {} credits{})", c.name, c.threads, c.credits,
                 c.ready ? "" : ", will fetch the model");
    clientMap_[peer] = std::move(c);
    roundRobin_.push_back(peer);
    post(clients_, peer, out.toZmq());
}

void ImageServer::handleModelRequest(Client* client, const std::string& peer,
                                     proto::ModelRequest::Reader request) {
    // Chunks go only to a welcomed client that is fetching, one per request and only the one
    // after the last it was sent (each byte once per session): a peer that sends requests and
    // never reads can make the server queue at most one copy of the model for it, where it
    // used to grow the server without bound (8.5 to 575 MB in one probe).
    if (!client)
        throw DecodeError("unknown client: send a hello first");
    if (client->ready)
        throw DecodeError("model request from a client that holds the model");
    std::string hash = request.getHash();
    if (modelBytes_.empty())
        throw DecodeError("model requested but the server has no model file");
    if (hash != modelHash_)
        throw DecodeError("model request for unknown hash " + hash);
    uint64_t offset = request.getOffset();
    if (offset >= modelBytes_.size())
        throw DecodeError("model request offset " + std::to_string(offset) + " beyond the end");
    if (offset != client->modelServedEnd)
        throw DecodeError("model request for offset " + std::to_string(offset) +
                          ", the next chunk starts at " + std::to_string(client->modelServedEnd));
    size_t n = std::min<size_t>(options_.modelChunkBytes, modelBytes_.size() - offset);
    client->modelServedEnd = offset + n;
    OutgoingMessage out;
    auto chunk = out.body().initModelChunk();
    chunk.setHash(modelHash_);
    chunk.setOffset(offset);
    chunk.setTotalSize(modelBytes_.size());
    chunk.setData(kj::arrayPtr(reinterpret_cast<const kj::byte*>(modelBytes_.data()) + offset, n));
    post(clients_, peer, out.toZmq());
}

void ImageServer::releaseTile(Client& client, uint64_t frameId, uint32_t tileId, bool requeue) {
    auto it =
        std::find(client.inFlight.begin(), client.inFlight.end(), std::make_pair(frameId, tileId));
    if (it != client.inFlight.end())
        client.inFlight.erase(it);
    if (requeue && frame_.active && frameId == frame_.id && !frame_.done[tileId]) {
        frame_.queue.push_front(tileId); // it was central: keep it early
        ++frame_.requeued;
        ++counters_.tilesRequeued;
    }
}

void ImageServer::cancelStaleJobs() {
    for (auto& [peer, c] : clientMap_) {
        bool holdsStale = false;
        for (auto [f, t] : c.inFlight)
            holdsStale = holdsStale || f < frame_.id;
        if (!holdsStale)
            continue;
        OutgoingMessage out;
        out.body().initCancelJobs().setFrameId(frame_.id);
        post(clients_, peer, out.toZmq());
    }
}

void ImageServer::handleJobsDropped(Client& client, proto::JobsDropped::Reader dropped) {
    auto list = dropped.getJobs();
    if (list.size() == 0 || list.size() > kMaxTilesInFlight)
        throw DecodeError(std::to_string(list.size()) + " dropped jobs in one message");
    for (auto job : list) {
        const uint64_t frameId = job.getFrameId();
        const uint32_t tileId = job.getTileId();
        // Only jobs of superseded frames may be dropped: the current frame's must come back
        // as tiles (a client that drops them would leave holes).
        if (frameId >= frame_.id)
            throw DecodeError("dropped job " + std::to_string(tileId) + " of the current frame " +
                              std::to_string(frameId));
        auto it = std::find(client.inFlight.begin(), client.inFlight.end(),
                            std::make_pair(frameId, tileId));
        if (it == client.inFlight.end())
            continue; // released already (the client was dropped and came back, say): no credit
        releaseTile(client, frameId, tileId, false);
        ++counters_.jobsCancelled;
    }
    dispatch(); // the credits are free again
}

void ImageServer::noteRenderTime(Client& client, double renderMs) {
    if (!std::isfinite(renderMs) || renderMs < 0)
        return;
    renderMs = std::min(renderMs, 1e4);
    client.renderEwmaMs =
        client.renderEwmaMs < 0 ? renderMs : 0.8 * client.renderEwmaMs + 0.2 * renderMs;
}

double ImageServer::estimateMs(const Client& client, uint64_t frameId, uint32_t tileId) const {
    if (frameId == frame_.id && tileId < tileCostMs_.size() && tileCostMs_[tileId] >= 0)
        return tileCostMs_[tileId];
    return client.renderEwmaMs >= 0 ? client.renderEwmaMs : options_.creditWorkMs;
}

bool ImageServer::mayTake(const Client& client, size_t held, double workMs, double nextMs) const {
    if (held < client.credits)
        return true; // one tile per credit, whatever it costs
    size_t most = std::min<size_t>(kMaxTilesInFlight,
                                   size_t(client.credits) * size_t(options_.maxTilesPerCredit));
    return held < most && workMs + nextMs <= client.credits * options_.creditWorkMs;
}

void ImageServer::handleTileResults(Client& client, proto::TileResults::Reader results) {
    auto list = results.getResults();
    // A client cannot have more results than the tiles it holds (or, holding fewer, than its
    // credits: each result of those is then judged, and refused with its own reason, alone).
    size_t most = std::max<size_t>(client.inFlight.size(), client.credits);
    if (list.size() == 0 || list.size() > most)
        throw DecodeError(std::to_string(list.size()) + " tile results in one message from a " +
                          "client holding " + std::to_string(client.inFlight.size()) +
                          " tiles with " + std::to_string(client.credits) + " credits");
    for (auto result : list) {
        try {
            guardDecode([&] { return acceptTileResult(client, result); });
        } catch (const DecodeError& e) {
            reject(clients_, client.peer, "client", e.what()); // the others still count
        }
    }
    if (frame_.active && frame_.doneCount == frame_.tiles.size())
        finishFrame();
}

bool ImageServer::acceptTileResult(Client& client, proto::TileResult::Reader result) {
    uint64_t frameId = result.getFrameId();
    uint32_t tileId = result.getTileId();
    bool assigned = std::find(client.inFlight.begin(), client.inFlight.end(),
                              std::make_pair(frameId, tileId)) != client.inFlight.end();
    if (frameId == 0 || frameId > frame_.id)
        throw DecodeError("tile result for unknown frame " + std::to_string(frameId));
    if (!assigned)
        throw DecodeError("tile " + std::to_string(tileId) + " of frame " +
                          std::to_string(frameId) + " was not assigned to this client");
    noteRenderTime(client, result.getRenderMs());
    if (frameId != frame_.id || !frame_.active) {
        releaseTile(client, frameId, tileId, false);
        ++counters_.lateTilesDropped; // superseded: never painted over a newer view
        return false;
    }
    const TileRect& expected = frame_.tiles.at(tileId);
    TileRect got = readRect(result.getRect());
    auto pixels = result.getPixels();
    std::string problem;
    TileEncoding encoding = TileEncoding::Rgb8;
    if (got.x0 != expected.x0 || got.y0 != expected.y0 || got.width != expected.width ||
        got.height != expected.height) {
        problem = "rectangle differs from the job's";
    } else {
        try {
            encoding = fromProto(result.getEncoding());
        } catch (const DecodeError& e) {
            problem = e.what();
        }
    }
    // Every tile is checked before it is forwarded: raw ones by size, encoded ones by decoding
    // them (LZ4 decodes at several GB/s), so the display never gets a tile it cannot show.
    if (problem.empty()) {
        if (encoding == TileEncoding::Rgb8) {
            if (pixels.size() != size_t(3) * expected.width * expected.height)
                problem = "pixel data has " + std::to_string(pixels.size()) + " bytes, expected " +
                          std::to_string(3 * expected.width * expected.height);
        } else {
            decodeTile(encoding, pixels.begin(), pixels.size(), got.width, got.height, scratch_,
                       problem);
        }
    }
    if (!problem.empty()) {
        releaseTile(client, frameId, tileId, true); // another client will redo it
        throw DecodeError("tile " + std::to_string(tileId) + ": " + problem);
    }
    releaseTile(client, frameId, tileId, false);
    double renderMs = result.getRenderMs();
    client.tiles++;
    client.tilesSinceLog++;
    if (std::isfinite(renderMs) && renderMs >= 0) {
        client.renderMs += renderMs;
        client.renderMsSinceLog += renderMs;
    }
    if (frame_.done[tileId])
        return false; // a re-queued tile finished twice: keep the first copy
    frame_.done[tileId] = 1;
    frame_.doneCount++;
    frame_.contributors.insert(client.peer);
    counters_.tilesCompleted++;
    frame_.clientBytes += pixels.size();
    if (std::isfinite(renderMs) && renderMs >= 0 && tileId < tileCostMs_.size())
        tileCostMs_[tileId] = float(std::min(renderMs, 1e4));
    frame_.pixelBytes += size_t(3) * got.width * got.height;
    const uint8_t* data = pixels.begin();
    size_t bytes = pixels.size();
    const auto& accepted = frame_.displayEncodings;
    if (std::find(accepted.begin(), accepted.end(), encoding) == accepted.end()) {
        // The display does not take this encoding (every display takes rgb8): send it decoded.
        decoded_.push_back(std::move(scratch_));
        scratch_ = Pixels{};
        encoding = TileEncoding::Rgb8;
        data = decoded_.back().data();
        bytes = decoded_.back().size();
    }
    if (toDisplay_.pixelBytes() + bytes > kDisplayBatchBytes)
        flushToDisplay();
    if (toDisplay_.empty())
        toDisplaySince_ = Clock::now();
    // The pixels stay in heldInputs_ (or decoded_) until the flush copies them into the
    // display's message.
    toDisplay_.add(frameId, tileId, got, encoding, data, bytes,
                   std::isfinite(renderMs) ? renderMs : 0.0);
    return true;
}

void ImageServer::flushToDisplay() {
    if (toDisplay_.empty())
        return;
    if (!frame_.active) { // abandoned (display gone) or superseded after a flush: nobody wants them
        toDisplay_.clear();
        return;
    }
    if (frame_.firstTileMs < 0)
        frame_.firstTileMs = msSince(frame_.start);
    zmq::message_t batch = toDisplay_.take();
    frame_.wireBytes += batch.size();
    if (!post(display_, frame_.display, std::move(batch))) {
        ++counters_.displaySendFailures;
        spdlog::warn("display gone: abandoning frame {}", frame_.id);
        frame_.active = false;
        frame_.queue.clear();
    }
}

void ImageServer::finishFrame() {
    flushToDisplay(); // the frame's last tiles before its stats
    if (!frame_.active)
        return; // the display went away during the flush
    double ms = msSince(frame_.start);
    OutgoingMessage out;
    auto s = out.body().initFrameStats();
    s.setFrameId(frame_.id);
    s.setTiles(uint32_t(frame_.tiles.size()));
    s.setClients(uint32_t(frame_.contributors.size()));
    s.setLiveClients(uint32_t(clientMap_.size()));
    s.setElapsedMs(ms);
    s.setFirstTileMs(frame_.firstTileMs);
    s.setDroppedTiles(counters_.lateTilesDropped);
    s.setRequeuedTiles(frame_.requeued);
    s.setWireBytes(frame_.wireBytes);
    s.setPixelBytes(frame_.pixelBytes);
    s.setClientBytes(frame_.clientBytes);
    s.setCancelledJobs(counters_.jobsCancelled);
    post(display_, frame_.display, out.toZmq());
    frame_.active = false;
    counters_.framesCompleted++;
    spdlog::debug("frame {} complete: {} tiles from {} clients in {:.1f} ms (first tile {:.1f} ms)",
                  frame_.id, frame_.tiles.size(), frame_.contributors.size(), ms,
                  frame_.firstTileMs);
}

void ImageServer::onDisplayMessage(Received& msg) {
    if (msg.extraFrames > 0) {
        reject(display_, msg.peer, "display", "unexpected multipart message");
        return;
    }
    try {
        IncomingMessage in(msg.body, displayLimits_);
        guardDecode([&] {
            auto body = in.envelope().getBody();
            switch (body.which()) {
            case Body::DISPLAY_HELLO: {
                displayPeer_ = msg.peer;
                displayLastSeen_ = Clock::now();
                helloPeer_ = msg.peer;
                helloEncodings_ = readEncodings(body.getDisplayHello().getEncodings());
                // Raw tiles stay for peers that ask for them, so every display takes them.
                if (std::find(helloEncodings_.begin(), helloEncodings_.end(), TileEncoding::Rgb8) ==
                    helloEncodings_.end())
                    helloEncodings_.push_back(TileEncoding::Rgb8);
                std::string names;
                for (TileEncoding e : helloEncodings_)
                    names += std::string(names.empty() ? "" : ",") + encodingName(e);
                spdlog::info("display {} connected (tiles as {})",
                             body.getDisplayHello().getName().cStr(), names);
                sendServerInfo(msg.peer);
                break;
            }
            case Body::HEARTBEAT:
                if (msg.peer == displayPeer_)
                    displayLastSeen_ = Clock::now();
                break;
            case Body::FRAME_REQUEST:
                displayPeer_ = msg.peer;
                displayLastSeen_ = Clock::now();
                handleFrameRequest(msg.peer, body.getFrameRequest());
                break;
            case Body::BYE:
                if (msg.peer == displayPeer_) {
                    spdlog::info("display said bye");
                    displayPeer_.clear();
                    frame_.active = false;
                    frame_.queue.clear();
                    toDisplay_.clear();
                }
                if (msg.peer == helloPeer_)
                    helloPeer_.clear();
                break;
            default:
                throw DecodeError(std::string("unexpected ") + bodyName(body.which()) +
                                  " on the display port");
            }
            return 0;
        });
    } catch (const DecodeError& e) {
        reject(display_, msg.peer, "display", e.what());
    }
}

void ImageServer::handleFrameRequest(const std::string& peer, proto::FrameRequest::Reader request) {
    FrameSettings s;
    s.view = readView(request.getView());
    s.mode = fromProto(request.getMode());
    s.mask = request.getMask();
    uint32_t w = request.getWidth(), h = request.getHeight();
    const double level = request.getLevelT();
    const uint32_t whole = request.getLevel(); // floor(t), checked too
    const size_t levels = levelStats_.size();
    std::string problem;
    if (w < 1 || h < 1 || w > uint32_t(options_.maxImageSide) ||
        h > uint32_t(options_.maxImageSide))
        problem = "image size " + std::to_string(w) + "x" + std::to_string(h) + " out of range";
    else if (whole > 65535 || (levels > 0 && whole >= levels))
        problem = fmt::format("level {} out of range (model has levels 0 to {})", whole,
                              levels > 0 ? levels - 1 : 0);
    else if (!std::isfinite(level) || level < 0 || level > 65535 ||
             (levels > 0 && level > double(levels - 1)))
        problem = fmt::format("level {} out of range (model has levels 0 to {})", level,
                              levels > 0 ? levels - 1 : 0);
    else if (double(whole) != std::floor(level))
        problem = fmt::format("level {} and t = {} disagree (level is floor(t))", whole, level);
    if (!problem.empty()) {
        ++counters_.rejected;
        spdlog::warn("rejected frame request {}: {}", request.getRequestId(), problem);
        OutgoingMessage out;
        auto r = out.body().initFrameRejected();
        r.setRequestId(request.getRequestId());
        r.setReason(problem);
        post(display_, peer, out.toZmq());
        return;
    }
    s.width = int(w);
    s.height = int(h);
    s.level = level;
    flushToDisplay(); // tiles of the old frame that are already validated go before its successor
    if (frame_.active) {
        spdlog::debug("frame {} superseded with {} of {} tiles done", frame_.id, frame_.doneCount,
                      frame_.tiles.size());
    }
    frame_ = Frame{};
    frame_.id = nextFrameId_++;
    frame_.requestId = request.getRequestId();
    frame_.active = true;
    frame_.display = peer;
    frame_.settings = s;
    frame_.tiles = planTiles(s.width, s.height, options_.tileSize);
    frame_.done.assign(frame_.tiles.size(), 0);
    if (s.width != costWidth_ || s.height != costHeight_ ||
        tileCostMs_.size() != frame_.tiles.size()) {
        tileCostMs_.assign(frame_.tiles.size(), -1.0f); // another tiling: costs unknown
        costWidth_ = s.width;
        costHeight_ = s.height;
    }
    for (uint32_t i = 0; i < frame_.tiles.size(); ++i)
        frame_.queue.push_back(i);
    frame_.start = Clock::now();
    // A display that never said hello (it outlived a server restart) is sent rgb8.
    if (peer == helloPeer_)
        frame_.displayEncodings = helloEncodings_;
    for (auto& [p, c] : clientMap_)
        c.jobEncoding = chooseEncoding(c);
    counters_.framesRequested++;
    OutgoingMessage out;
    auto st = out.body().initFrameStarted();
    st.setRequestId(frame_.requestId);
    st.setFrameId(frame_.id);
    st.setTiles(uint32_t(frame_.tiles.size()));
    st.setWidth(w);
    st.setHeight(h);
    st.setLevel(uint32_t(level));
    st.setLevelT(level);
    post(display_, peer, out.toZmq());
    cancelStaleJobs();
    dispatch();
}

TileEncoding ImageServer::chooseEncoding(const Client& client) const {
    for (TileEncoding e : frame_.displayEncodings)
        if (std::find(client.encodings.begin(), client.encodings.end(), e) !=
            client.encodings.end())
            return e;
    return TileEncoding::Rgb8;
}

void ImageServer::fillJob(proto::TileJob::Builder job, uint32_t tileId,
                          TileEncoding encoding) const {
    job.setFrameId(frame_.id);
    job.setTileId(tileId);
    writeView(job.initView(), frame_.settings.view);
    job.setLevel(uint32_t(frame_.settings.level));
    job.setLevelT(frame_.settings.level);
    job.setMode(toProto(frame_.settings.mode));
    job.setMask(frame_.settings.mask);
    job.setWidth(uint32_t(frame_.settings.width));
    job.setHeight(uint32_t(frame_.settings.height));
    writeRect(job.initRect(), frame_.tiles[tileId]);
    job.setEncoding(toProto(encoding));
}

void ImageServer::dispatch() {
    if (!frame_.active || frame_.queue.empty() || roundRobin_.empty())
        return;
    // Deal one tile per client per pass, so credits spread the work (fast clients come back
    // sooner and therefore get more tiles), then send each client its share in one message.
    dealt_.resize(roundRobin_.size());
    dealtWorkMs_.assign(roundRobin_.size(), 0.0);
    for (size_t k = 0; k < roundRobin_.size(); ++k) {
        dealt_[k].clear();
        const Client& c = clientMap_.at(roundRobin_[k]);
        for (auto [f, t] : c.inFlight)
            dealtWorkMs_[k] += estimateMs(c, f, t); // work the client already holds
    }
    bool progress = true;
    while (!frame_.queue.empty() && progress) {
        progress = false;
        for (size_t k = 0; k < roundRobin_.size() && !frame_.queue.empty(); ++k) {
            rrCursor_ = (rrCursor_ + 1) % roundRobin_.size();
            Client& c = clientMap_.at(roundRobin_[rrCursor_]);
            uint32_t tileId = frame_.queue.front();
            double ms = estimateMs(c, frame_.id, tileId);
            if (!c.ready || !mayTake(c, c.inFlight.size() + dealt_[rrCursor_].size(),
                                     dealtWorkMs_[rrCursor_], ms))
                continue;
            frame_.queue.pop_front();
            progress = true;
            if (!frame_.done[tileId]) {
                dealt_[rrCursor_].push_back(tileId);
                dealtWorkMs_[rrCursor_] += ms;
            }
        }
    }
    std::vector<std::string> unreachable;
    for (size_t k = 0; k < roundRobin_.size(); ++k) {
        const std::vector<uint32_t>& tiles = dealt_[k];
        if (tiles.empty())
            continue;
        Client& c = clientMap_.at(roundRobin_[k]);
        OutgoingMessage out{unsigned(32 + 24 * tiles.size())};
        auto jobs = out.body().initTileJobs().initJobs(unsigned(tiles.size()));
        for (unsigned i = 0; i < tiles.size(); ++i)
            fillJob(jobs[i], tiles[i], c.jobEncoding);
        if (!post(clients_, c.peer, out.toZmq())) {
            for (auto t = tiles.rbegin(); t != tiles.rend(); ++t)
                frame_.queue.push_front(*t); // central tiles stay early
            unreachable.push_back(c.peer);
            continue;
        }
        for (uint32_t t : tiles)
            c.inFlight.emplace_back(frame_.id, t);
        counters_.tilesSent += tiles.size();
    }
    for (const std::string& peer : unreachable)
        dropClient(peer, "unreachable");
    if (!unreachable.empty())
        dispatch(); // the others may take the tiles (each call drops a client: it ends)
}

void ImageServer::dropClient(const std::string& peer, const std::string& why) {
    auto it = clientMap_.find(peer);
    if (it == clientMap_.end())
        return;
    Client& c = it->second;
    size_t requeued = 0;
    for (auto [f, t] : std::vector(c.inFlight)) {
        if (frame_.active && f == frame_.id && !frame_.done[t])
            ++requeued;
        releaseTile(c, f, t, true);
    }
    spdlog::info("client {} left ({}): {} tiles rendered, {} re-queued", c.name, why, c.tiles,
                 requeued);
    clientMap_.erase(it);
    roundRobin_.erase(std::remove(roundRobin_.begin(), roundRobin_.end(), peer), roundRobin_.end());
    if (rrCursor_ >= roundRobin_.size())
        rrCursor_ = 0;
}

void ImageServer::sendServerInfo(const std::string& peer) {
    OutgoingMessage out;
    auto info = out.body().initServerInfo();
    info.setModelHash(modelHash_);
    info.setTileSize(uint32_t(options_.tileSize));
    info.setClients(uint32_t(clientMap_.size()));
    auto levels = info.initLevels(uint32_t(levelStats_.size()));
    for (size_t i = 0; i < levelStats_.size(); ++i) {
        auto l = levels[uint32_t(i)];
        l.setLevel(uint32_t(i));
        l.setPrimitives(levelStats_[i].primitives);
        l.setIou(levelStats_[i].iou);
        l.setHausdorffVox(levelStats_[i].hausdorffVox);
        l.setHausdorffRel(levelStats_[i].hausdorffRel);
        l.setMeasured(levelStats_[i].measured);
    }
    post(display_, peer, out.toZmq());
}

void ImageServer::tick() {
    auto now = Clock::now();
    if (now >= nextHeartbeat_) {
        nextHeartbeat_ = now + std::chrono::milliseconds(options_.heartbeatMs);
        auto deadline = std::chrono::milliseconds(options_.heartbeatMs * options_.missedHeartbeats);
        std::vector<std::string> dead;
        for (auto& [peer, c] : clientMap_)
            if (now - c.lastSeen > deadline)
                dead.push_back(peer);
        for (auto& p : dead)
            dropClient(p, "missed heartbeats");
        for (auto& [peer, c] : clientMap_) {
            OutgoingMessage hb;
            hb.body().initHeartbeat().setSentUs(steadyMicros());
            post(clients_, peer, hb.toZmq());
        }
        if (!displayPeer_.empty()) {
            if (now - displayLastSeen_ > deadline) {
                spdlog::info("display missed heartbeats: forgetting it");
                displayPeer_.clear();
            } else {
                OutgoingMessage hb;
                auto h = hb.body().initHeartbeat();
                h.setSentUs(steadyMicros());
                h.setClients(uint32_t(clientMap_.size()));
                post(display_, displayPeer_, hb.toZmq());
            }
        }
        if (!dead.empty())
            dispatch();
    }
    if (now >= nextThroughputLog_) {
        double s = options_.throughputLogSeconds;
        nextThroughputLog_ =
            now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
        for (auto& [peer, c] : clientMap_) {
            if (c.tilesSinceLog == 0)
                continue;
            spdlog::info("client {}: {:.1f} tiles/s, {:.2f} ms render per tile, {} total", c.name,
                         c.tilesSinceLog / s, c.renderMsSinceLog / c.tilesSinceLog, c.tiles);
            c.tilesSinceLog = 0;
            c.renderMsSinceLog = 0;
        }
    }
}

} // namespace k10
