#include "k10/server/image_server.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <spdlog/spdlog.h>

#include "k10/model/model_reader.hpp"
#include "k10/net/curve_security.hpp"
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
    if (!(options_.spotCheckShare >= 0 && options_.spotCheckShare <= 1))
        throw InputError("--spot-check", "must be in [0, 1]");
    if (!(options_.jobDeadlineMs >= 10 && options_.jobDeadlineMs <= 600000))
        throw InputError("--job-deadline-ms", "must be in [10, 600000]");
    const int keyFlags = int(!options_.keyFile.empty()) + int(!options_.clientKeys.empty()) +
                         int(!options_.displayKeys.empty());
    if (keyFlags != 0 && keyFlags != 3)
        throw InputError("--key", "CURVE needs --key, --client-keys and --display-keys together");
    curve_ = keyFlags == 3;
    // Beyond loopback only encrypted (CURVE) or when asked for (--insecure, one warning).
    EndpointPolicy policy{
        .bind = true, .allowRemote = options_.insecure || curve_, .encrypted = curve_};
    Endpoint clientsAt = checkEndpoint(options_.clientsEndpoint, "--clients", policy);
    Endpoint displayAt = checkEndpoint(options_.displayEndpoint, "--display", policy);
    options_.clientsEndpoint = clientsAt.zmq; // what is bound (a bare port is tcp://*:PORT)
    options_.displayEndpoint = displayAt.zmq;
    if (curve_) {
        if (!curveAvailable())
            throw InputError("--key", "this libzmq was built without CURVE");
        CurveKeyPair own = readCurveKeyPair(options_.keyFile);
        std::map<std::string, ZapHandler::Port> allow;
        allow[kClientDomain] = {kClientRole, readCurveKeyList(options_.clientKeys)};
        allow[kDisplayDomain] = {kDisplayRole, readCurveKeyList(options_.displayKeys)};
        spdlog::info("CURVE on: {} client keys, {} display keys, server key {}",
                     allow[kClientDomain].keys.size(), allow[kDisplayDomain].keys.size(),
                     own.publicKey);
        zap_ = std::make_unique<ZapHandler>(context, std::move(allow)); // before any bind
        makeCurveServer(clients_, own, kClientDomain);
        makeCurveServer(display_, own, kDisplayDomain);
    }
    if (!options_.modelPath.empty()) {
        Model model = readModel(options_.modelPath);
        modelHash_ = model.contentHash;
        modelUp_ = model.upAxis;
        modelHasReference_ = !model.reference.empty();
        boundsMin_ = model.grid.boundsMin();
        boundsMax_ = model.grid.boundsMax();
        for (const Level& l : model.levels)
            levelStats_.push_back(l.stats);
        modelBytes_ = readAllBytes(options_.modelPath);
        spdlog::info("model {} ({} levels, {} bytes, hash {})", options_.modelPath,
                     levelStats_.size(), modelBytes_.size(), modelHash_);
    }
    // A client's results hold at most the tiles it was given (kMaxTilesInFlight), each at most
    // its largest encoding; allow headroom for the envelope.
    size_t tileBytes =
        std::max(maxEncodedBytes(TileEncoding::Rgb8, options_.tileSize, options_.tileSize),
                 maxEncodedBytes(TileEncoding::Lz4, options_.tileSize, options_.tileSize));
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
    spdlog::info("stopped: {} frames completed, {} tiles, {} late tiles dropped, {} rejected "
                 "({} log lines and {} replies held back by the rate limits), {} jobs expired, "
                 "{} jobs of superseded frames cancelled unrendered, {} tiles checked, {} liars "
                 "dropped ({} of their tiles redone), {} displays "
                 "refused, {} connections refused",
                 counters_.framesCompleted, counters_.tilesCompleted, counters_.lateTilesDropped,
                 counters_.rejected, counters_.rejectLogsSuppressed,
                 counters_.rejectRepliesSuppressed, counters_.jobsExpired, counters_.jobsCancelled,
                 counters_.tilesChecked, counters_.liarsDropped, counters_.tilesRedone,
                 counters_.displaysRefused, zap_ ? zap_->refused() : 0);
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
    // The ZAP handler admits only listed client keys on this port; the role on every message is
    // checked again so that no code path can act on a message of the wrong role.
    if (curve_ && roleOf(msg.userId) != kClientRole) {
        ++counters_.wrongRole;
        return;
    }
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
        else if (banned_.count(curve_ ? msg.userId : msg.peer))
            return; // caught lying: nothing it says is read again
        guardDecode([&] {
            auto body = in.envelope().getBody();
            switch (body.which()) {
            case Body::CLIENT_HELLO:
                handleHello(client, msg.peer, msg.userId, body.getClientHello());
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

void ImageServer::handleHello(Client* existing, const std::string& peer, const std::string& userId,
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
        // No --model: the first client defines what the cluster renders. Under CURVE only a
        // listed key gets this far; without it every local process is trusted alike.
        modelHash_ = hash;
        spdlog::info("adopted model hash {} from the first {}client", hash,
                     curve_ ? "authenticated " : "");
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
    // The end of the routing id: libzmq's own ids differ in their last bytes.
    std::string id = shortPeer(peer);
    c.name = std::string(hello.getName().cStr()) + "/" +
             id.substr(id.size() - std::min<size_t>(id.size(), 10));
    c.threads = std::max<uint32_t>(1, hello.getThreads());
    c.userId = userId;
    c.credits = std::clamp<uint32_t>(hello.getMaxInFlight(), 1, uint32_t(options_.maxInFlight));
    c.granted = c.credits;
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
    auto it = std::find_if(client.inFlight.begin(), client.inFlight.end(),
                           [&](const Job& j) { return j.frame == frameId && j.tile == tileId; });
    if (it == client.inFlight.end())
        return;
    bool live = !it->expired;
    client.inFlight.erase(it);
    if (!live || !frame_.active || frameId != frame_.id)
        return;
    TileState& st = frame_.state[tileId];
    st.holders.erase(std::remove(st.holders.begin(), st.holders.end(), client.peer),
                     st.holders.end());
    if (requeue && !st.forwarded) {
        st.tried.push_back(client.peer); // the copy must come from someone else
        ++frame_.requeued;
        ++counters_.tilesRequeued;
        requeueIfNeeded(tileId);
    }
}

void ImageServer::requeueIfNeeded(uint32_t tileId) {
    const TileState& st = frame_.state[tileId];
    if (st.forwarded)
        return;
    size_t queued = size_t(std::count(frame_.queue.begin(), frame_.queue.end(), tileId));
    size_t have = queued + st.holders.size() + st.copies.size();
    for (size_t k = have; k < st.wanted; ++k)
        frame_.queue.push_front(tileId); // it was central: keep it early
}

void ImageServer::cancelStaleJobs() {
    for (auto& [peer, c] : clientMap_) {
        bool holdsStale = false;
        for (const Job& j : c.inFlight)
            holdsStale = holdsStale || j.frame < frame_.id;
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
        auto it = std::find_if(client.inFlight.begin(), client.inFlight.end(), [&](const Job& j) {
            return j.frame == frameId && j.tile == tileId;
        });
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
    // A client cannot have more results than the tiles it holds (jobs that expired meanwhile
    // included) or, holding fewer, than the credits it was granted: each result of those is
    // then judged, and refused with its own reason, alone.
    size_t most = std::max<size_t>(client.inFlight.size(), client.granted);
    if (list.size() == 0 || list.size() > most)
        throw DecodeError(std::to_string(list.size()) + " tile results in one message from a " +
                          "client holding " + std::to_string(client.inFlight.size()) +
                          " tiles with " + std::to_string(client.granted) + " credits");
    std::string peer = client.peer; // a liar is dropped while its results are read
    for (auto result : list) {
        auto it = clientMap_.find(peer);
        if (it == clientMap_.end())
            break;
        try {
            guardDecode([&] { return acceptTileResult(it->second, result); });
        } catch (const DecodeError& e) {
            reject(clients_, peer, "client", e.what()); // the others still count
        }
    }
    if (frame_.active && frame_.doneCount == frame_.tiles.size())
        finishFrame();
}

bool ImageServer::acceptTileResult(Client& client, proto::TileResult::Reader result) {
    uint64_t frameId = result.getFrameId();
    uint32_t tileId = result.getTileId();
    auto job = std::find_if(client.inFlight.begin(), client.inFlight.end(),
                            [&](const Job& j) { return j.frame == frameId && j.tile == tileId; });
    if (frameId == 0 || frameId > frame_.id)
        throw DecodeError("tile result for unknown frame " + std::to_string(frameId));
    if (job == client.inFlight.end())
        throw DecodeError("tile " + std::to_string(tileId) + " of frame " +
                          std::to_string(frameId) + " was not assigned to this client");
    noteRenderTime(client, result.getRenderMs());
    if (!job->expired) {
        // In time: the round trip feeds the deadlines, and credits lost earlier grow back.
        double rt = std::chrono::duration<double, std::milli>(Clock::now() - job->sent).count();
        slowestRoundTripMs_ = std::max(rt, slowestRoundTripMs_ * 0.98);
        if (++client.timelyStreak >= 4 && client.credits < client.granted) {
            ++client.credits;
            client.timelyStreak = 0;
        }
    }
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
        if (tileId < tileCostMs_.size())
            tileCostMs_[tileId] = float(std::min(renderMs, 1e4));
    } else {
        renderMs = 0;
    }
    TileState& st = frame_.state[tileId];
    if (st.forwarded)
        return false; // a re-queued tile finished twice: keep the first copy
    if (st.wanted > 1) {
        // Copies are compared as pixels, not as bytes: an LZ4 client and a raw one agree.
        std::vector<uint8_t> rgb;
        if (encoding == TileEncoding::Rgb8)
            rgb.assign(pixels.begin(), pixels.end());
        else
            rgb.swap(scratch_);
        return onCheckedCopy(client, tileId, got, std::move(rgb), pixels.size(), renderMs);
    }
    frame_.contributors.insert(client.peer);
    st.uncheckedFrom = client.peer;
    frame_.tilesByClient[client.name.empty() ? client.peer : client.name]++;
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
    // The pixels stay in heldInputs_ (or decoded_) until the flush copies them into the
    // display's message.
    forwardTile(tileId, got, encoding, data, bytes, pixels.size(), renderMs);
    return true;
}

void ImageServer::forwardTile(uint32_t tileId, const TileRect& rect, TileEncoding encoding,
                              const uint8_t* pixels, size_t size, size_t clientBytes,
                              double renderMs) {
    TileState& st = frame_.state[tileId];
    st.forwarded = true;
    frame_.doneCount++;
    counters_.tilesCompleted++;
    frame_.clientBytes += clientBytes;
    frame_.pixelBytes += size_t(3) * rect.width * rect.height;
    if (toDisplay_.pixelBytes() + size > kDisplayBatchBytes)
        flushToDisplay();
    if (toDisplay_.empty())
        toDisplaySince_ = Clock::now();
    toDisplay_.add(frame_.id, tileId, rect, encoding, pixels, size, renderMs);
    // Copies still queued are no longer wanted; dispatch() skips them.
}

bool ImageServer::onCheckedCopy(Client& client, uint32_t tileId, const TileRect& rect,
                                std::vector<uint8_t>&& rgb, size_t clientBytes, double renderMs) {
    TileState& st = frame_.state[tileId];
    st.tried.push_back(client.peer);
    // Kept in the tile's state (not the input message): the copy may wait for its partner.
    st.copies.emplace_back(client.peer, std::move(rgb));
    // The largest group of identical copies. Rendering is deterministic, so honest clients
    // always agree, and a copy outside the group that reached the quorum came from a liar.
    size_t best = 0, bestCount = 0;
    for (size_t i = 0; i < st.copies.size(); ++i) {
        size_t n = 0;
        for (const auto& c : st.copies)
            n += c.second == st.copies[i].second;
        if (n > bestCount) {
            best = i;
            bestCount = n;
        }
    }
    if (bestCount < 2) {
        if (st.copies.size() >= 2) {
            // Two copies disagree: a further client decides (bounded by the clients there are).
            st.wanted = uint8_t(std::min<size_t>(st.copies.size() + 1, 8));
            if (st.copies.size() == 2)
                spdlog::warn("tile {} of frame {}: clients {} and {} disagree, asking a third",
                             tileId, frame_.id,
                             clientMap_.count(st.copies[0].first)
                                 ? clientMap_.at(st.copies[0].first).name
                                 : shortPeer(st.copies[0].first),
                             client.name);
        }
        requeueIfNeeded(tileId);
        return false;
    }
    ++counters_.tilesChecked;
    const std::vector<uint8_t>& agreed = st.copies[best].second;
    std::vector<std::string> liars;
    for (const auto& [peer, px] : st.copies) {
        if (px != agreed) {
            liars.push_back(peer);
            continue;
        }
        frame_.contributors.insert(peer);
        auto it = clientMap_.find(peer);
        if (it != clientMap_.end())
            it->second.checksPassed++;
    }
    forwardTile(tileId, rect, TileEncoding::Rgb8, agreed.data(), agreed.size(), clientBytes,
                renderMs);
    for (const std::string& peer : liars) {
        auto it = clientMap_.find(peer);
        if (it == clientMap_.end())
            continue;
        ++counters_.liarsDropped;
        lastLiar_ = it->second.name;
        if (banned_.size() >= 4096) // bounded: without CURVE a liar can come back anyway
            banned_.erase(banned_.begin());
        banned_.insert(curve_ ? it->second.userId : peer);
        spdlog::error("client {} returned tile {} of frame {} different from {} other clients' "
                      "identical copies: dropped as a liar ({} so far)",
                      it->second.name, tileId, frame_.id, bestCount, counters_.liarsDropped);
        OutgoingMessage bye;
        bye.body().initBye().setReason("your tiles disagree with other clients': dropped");
        post(clients_, peer, bye.toZmq());
        dropClient(peer, "caught lying");
        redoTilesOf(peer);
    }
    return true;
}

void ImageServer::redoTilesOf(const std::string& liar) {
    if (!frame_.active)
        return;
    if (frame_.settings.samplePass > 0) {
        // The display has summed the liar's tiles of earlier passes: painting over one tile
        // cannot take them out, so the request starts again from its first pass.
        spdlog::warn("frame {}: a liar's tiles are in sample passes 0..{}: starting the passes "
                     "again",
                     frame_.id, frame_.settings.samplePass);
        FrameSettings again = frame_.settings;
        again.samplePass = 0;
        beginFrame(frame_.display, frame_.requestId, again, frame_.samples);
        return;
    }
    size_t n = 0;
    for (uint32_t t = 0; t < frame_.state.size(); ++t) {
        TileState& st = frame_.state[t];
        if (!st.forwarded || st.uncheckedFrom != liar)
            continue;
        st.forwarded = false;
        st.uncheckedFrom.clear();
        st.wanted = 2;
        st.copies.clear();
        st.tried.push_back(liar);
        frame_.doneCount--;
        requeueIfNeeded(t);
        ++n;
    }
    counters_.tilesRedone += n;
    if (n > 0)
        spdlog::warn("frame {}: {} unchecked tiles of the liar rendered again", frame_.id, n);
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
    s.setLiarsDropped(counters_.liarsDropped);
    s.setLastLiar(lastLiar_);
    s.setJobsExpired(counters_.jobsExpired);
    auto names = s.initClientNames(uint32_t(frame_.tilesByClient.size()));
    auto counts = s.initClientTiles(uint32_t(frame_.tilesByClient.size()));
    uint32_t k = 0;
    for (const auto& [name, tiles] : frame_.tilesByClient) {
        names.set(k, name.substr(0, 64));
        counts.set(k++, tiles);
    }
    s.setCancelledJobs(counters_.jobsCancelled);
    s.setSamplePass(uint32_t(frame_.settings.samplePass));
    post(display_, frame_.display, out.toZmq());
    frame_.active = false;
    counters_.framesCompleted++;
    spdlog::debug("frame {} (pass {} of {}) complete: {} tiles from {} clients in {:.1f} ms "
                  "(first tile {:.1f} ms)",
                  frame_.id, frame_.settings.samplePass + 1, frame_.samples, frame_.tiles.size(),
                  frame_.contributors.size(), ms, frame_.firstTileMs);
    if (frame_.settings.samplePass + 1 < frame_.samples) {
        // The camera is still (no newer request came): the next sample pass of the same view.
        FrameSettings next = frame_.settings;
        next.samplePass++;
        beginFrame(frame_.display, frame_.requestId, next, frame_.samples);
    }
}

void ImageServer::onDisplayMessage(Received& msg) {
    if (curve_ && roleOf(msg.userId) != kDisplayRole) {
        ++counters_.wrongRole;
        return;
    }
    if (msg.extraFrames > 0) {
        reject(display_, msg.peer, "display", "unexpected multipart message");
        return;
    }
    try {
        IncomingMessage in(msg.body, displayLimits_);
        guardDecode([&] {
            auto body = in.envelope().getBody();
            // One display owns the frame stream: the first to say hello (or to make a valid
            // request) while there is none. A second is refused and changes nothing; the owner's
            // own key (CURVE) may take over, since that is the same display restarted.
            bool owner = !displayPeer_.empty() && msg.peer == displayPeer_;
            bool mayOwn = owner || displayPeer_.empty() ||
                          (curve_ && !displayUserId_.empty() && msg.userId == displayUserId_);
            auto claim = [&] {
                if (!owner && !displayPeer_.empty())
                    spdlog::info("display key {} reconnected: it owns the frame stream again",
                                 msg.userId);
                displayPeer_ = msg.peer;
                displayUserId_ = msg.userId;
                displayLastSeen_ = Clock::now();
            };
            switch (body.which()) {
            case Body::DISPLAY_HELLO: {
                if (!mayOwn) {
                    ++counters_.displaysRefused;
                    throw DecodeError("another display owns the frame stream");
                }
                claim();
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
                if (owner)
                    displayLastSeen_ = Clock::now();
                break;
            case Body::FRAME_REQUEST:
                if (!mayOwn) {
                    ++counters_.displaysRefused;
                    OutgoingMessage out;
                    auto r = out.body().initFrameRejected();
                    r.setRequestId(body.getFrameRequest().getRequestId());
                    r.setReason("another display owns the frame stream");
                    post(display_, msg.peer, out.toZmq());
                    break;
                }
                // A rejected request changes nothing: the sender becomes (or stays) the owner
                // only once its request is valid.
                if (handleFrameRequest(msg.peer, body.getFrameRequest()))
                    claim();
                break;
            case Body::BYE:
                if (owner) {
                    spdlog::info("display said bye");
                    displayPeer_.clear();
                    displayUserId_.clear();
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

bool ImageServer::handleFrameRequest(const std::string& peer, proto::FrameRequest::Reader request) {
    FrameSettings s;
    s.view = readView(request.getView());
    s.mode = fromProto(request.getMode());
    s.mask = request.getMask();
    if (request.hasLook())
        s.look = readLook(request.getLook());
    const uint32_t samples = request.getSamples();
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
    else if (samples > uint32_t(kMaxSamples))
        problem = fmt::format("{} samples out of range (1 to {})", samples, kMaxSamples);
    else if (s.look.colourBy == ColourBy::LevelError && !modelBytes_.empty() && !modelHasReference_)
        problem = "--colour-by level-error: the model stores no reference distance field of the "
                  "exact object (made before model format 4)";
    if (!problem.empty()) {
        ++counters_.rejected;
        spdlog::warn("rejected frame request {}: {}", request.getRequestId(), problem);
        OutgoingMessage out;
        auto r = out.body().initFrameRejected();
        r.setRequestId(request.getRequestId());
        r.setReason(problem);
        post(display_, peer, out.toZmq());
        return false;
    }
    s.width = int(w);
    s.height = int(h);
    s.level = level;
    if (frame_.active) {
        spdlog::debug("frame {} superseded with {} of {} tiles done", frame_.id, frame_.doneCount,
                      frame_.tiles.size());
    }
    counters_.framesRequested++;
    beginFrame(peer, request.getRequestId(), s, std::max(1, int(samples)));
    dispatch();
    return true;
}

void ImageServer::beginFrame(const std::string& displayPeer, uint64_t requestId,
                             const FrameSettings& settings, int samples) {
    // Copies: the callers may pass the finished frame's own fields, reset below.
    const std::string peer = displayPeer;
    const FrameSettings s = settings;
    flushToDisplay(); // tiles of the old frame that are already validated go before its successor
    frame_ = Frame{};
    frame_.id = nextFrameId_++;
    frame_.requestId = requestId;
    frame_.active = true;
    frame_.display = peer;
    frame_.settings = s;
    frame_.samples = samples;
    frame_.tiles = planTiles(s.width, s.height, options_.tileSize);
    frame_.state.assign(frame_.tiles.size(), TileState{});
    if (s.width != costWidth_ || s.height != costHeight_ ||
        tileCostMs_.size() != frame_.tiles.size()) {
        tileCostMs_.assign(frame_.tiles.size(), -1.0f); // another tiling: costs unknown
        costWidth_ = s.width;
        costHeight_ = s.height;
    }
    for (uint32_t i = 0; i < frame_.tiles.size(); ++i)
        frame_.queue.push_back(i);
    // Jobs that expired on an older frame will never be wanted again.
    for (auto& [p, c] : clientMap_)
        c.inFlight.erase(std::remove_if(c.inFlight.begin(), c.inFlight.end(),
                                        [](const Job& j) { return j.expired; }),
                         c.inFlight.end());
    frame_.start = Clock::now();
    // A display that never said hello (it outlived a server restart) is sent rgb8.
    if (peer == helloPeer_)
        frame_.displayEncodings = helloEncodings_;
    for (auto& [p, c] : clientMap_)
        c.jobEncoding = chooseEncoding(c);
    OutgoingMessage out;
    auto st = out.body().initFrameStarted();
    st.setRequestId(requestId);
    st.setFrameId(frame_.id);
    st.setTiles(uint32_t(frame_.tiles.size()));
    st.setWidth(uint32_t(s.width));
    st.setHeight(uint32_t(s.height));
    st.setLevel(uint32_t(s.level));
    st.setLevelT(s.level);
    st.setSamplePass(uint32_t(s.samplePass));
    st.setSamples(uint32_t(samples));
    post(display_, peer, out.toZmq());
    cancelStaleJobs();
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
    job.setSamplePass(uint32_t(frame_.settings.samplePass));
    writeLook(job.initLook(), frame_.settings.look);
}

namespace {

// The deterministic-random choice of spot-checked tiles: a 64-bit mix (splitmix64) of frame and
// tile, so a run checks the same tiles whatever the timing.
bool spotChosen(uint64_t frameId, uint32_t tileId, double share) {
    uint64_t z = frameId * 0x9E3779B97F4A7C15ull + tileId + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return double(z >> 11) * 0x1.0p-53 < share;
}

bool contains(const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
}

} // namespace

ImageServer::Clock::duration ImageServer::jobDeadline() const {
    double ms = std::max(options_.jobDeadlineMs, options_.jobDeadlineFactor * slowestRoundTripMs_);
    return std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double, std::milli>(ms));
}

bool ImageServer::takeTileFor(size_t rrIndex, uint32_t& tileId, double& ms) {
    const std::string& peer = roundRobin_[rrIndex];
    Client& c = clientMap_.at(peer);
    size_t held =
        dealt_[rrIndex].size() + size_t(std::count_if(c.inFlight.begin(), c.inFlight.end(),
                                                      [](const Job& j) { return !j.expired; }));
    // Look a little way into the queue: the front may be a copy this client already gave.
    for (size_t i = 0; i < frame_.queue.size() && i < 16;) {
        uint32_t t = frame_.queue[i];
        TileState& st = frame_.state[t];
        if (st.forwarded) { // a copy nobody needs any more
            frame_.queue.erase(frame_.queue.begin() + long(i));
            continue;
        }
        const std::vector<uint32_t>& dealt = dealt_[rrIndex];
        bool excluded =
            contains(st.holders, peer) || std::find(dealt.begin(), dealt.end(), t) != dealt.end();
        if (!excluded && contains(st.tried, peer)) {
            // It failed this tile before (bad result, missed deadline) or gave a copy of it: a
            // copy must come from someone else, and so should a retry, unless nobody else can.
            bool copyFromIt = std::any_of(st.copies.begin(), st.copies.end(),
                                          [&](const auto& c) { return c.first == peer; });
            bool someoneElse = false;
            for (const auto& [p, other] : clientMap_)
                someoneElse |=
                    p != peer && other.ready && !contains(st.tried, p) && !contains(st.holders, p);
            excluded = copyFromIt || st.wanted > 1 || someoneElse;
        }
        if (excluded) {
            ++i;
            continue;
        }
        // Routing by expected time: the first tile it may take, if it fits what it holds.
        ms = estimateMs(c, frame_.id, t);
        if (!mayTake(c, held, dealtWorkMs_[rrIndex], ms))
            return false;
        frame_.queue.erase(frame_.queue.begin() + long(i));
        if (!st.decided) {
            st.decided = true;
            size_t ready = 0;
            for (const auto& [p, other] : clientMap_)
                ready += other.ready;
            bool onProbation = c.checksPassed < options_.probationTiles;
            if (ready >= 2 && (onProbation || spotChosen(frame_.id, t, options_.spotCheckShare))) {
                st.wanted = 2;
                frame_.queue.push_front(t); // the second copy, for another client
            }
        }
        st.holders.push_back(peer);
        tileId = t;
        return true;
    }
    return false;
}

void ImageServer::settleStarvedTiles() {
    // A queued tile no ready client may take any more (they all hold it, gave a copy or failed
    // it) cannot wait for ever. A spot check one copy short is forwarded as it is (there is
    // nobody to check against); otherwise the clients that failed it without giving a copy may
    // try again. A dispute between the only two clients waits for a third.
    std::vector<uint32_t> settle;
    for (uint32_t t : frame_.queue) {
        TileState& st = frame_.state[t];
        if (st.forwarded)
            continue;
        bool someone = false;
        for (auto it = clientMap_.begin(); it != clientMap_.end() && !someone; ++it)
            someone = it->second.ready && !contains(st.tried, it->first) &&
                      !contains(st.holders, it->first);
        if (someone)
            continue;
        if (st.wanted == 2 && st.copies.size() == 1 && st.holders.empty()) {
            settle.push_back(t);
            continue;
        }
        st.tried.erase(std::remove_if(st.tried.begin(), st.tried.end(),
                                      [&](const std::string& p) {
                                          return std::none_of(
                                              st.copies.begin(), st.copies.end(),
                                              [&](const auto& c) { return c.first == p; });
                                      }),
                       st.tried.end());
    }
    for (uint32_t t : settle) {
        TileState& st = frame_.state[t];
        if (st.forwarded)
            continue;
        frame_.contributors.insert(st.copies[0].first);
        const std::vector<uint8_t>& rgb = st.copies[0].second;
        forwardTile(t, frame_.tiles[t], TileEncoding::Rgb8, rgb.data(), rgb.size(), rgb.size(), 0);
    }
    if (!settle.empty() && frame_.doneCount == frame_.tiles.size())
        finishFrame();
}

void ImageServer::dispatch() {
    if (!frame_.active || frame_.queue.empty() || roundRobin_.empty())
        return;
    auto now = Clock::now();
    // Benching must not stop the cluster: when every ready client is benched (a loaded machine
    // can make all of them late at once), they all get a credit back.
    bool anyCredit = false;
    for (const auto& [p, c] : clientMap_)
        anyCredit |= c.ready && c.credits > 0;
    if (!anyCredit)
        for (auto& [p, c] : clientMap_)
            c.credits = std::max<uint32_t>(c.credits, 1);
    // Deal one tile per client per pass, so credits spread the work (fast clients come back
    // sooner and therefore get more tiles), then send each client its share in one message.
    dealt_.resize(roundRobin_.size());
    dealtWorkMs_.assign(roundRobin_.size(), 0.0);
    for (size_t k = 0; k < roundRobin_.size(); ++k) {
        dealt_[k].clear();
        const Client& c = clientMap_.at(roundRobin_[k]);
        for (const Job& j : c.inFlight)
            if (!j.expired)
                dealtWorkMs_[k] += estimateMs(c, j.frame, j.tile); // work it already holds
    }
    bool progress = true;
    while (!frame_.queue.empty() && progress) {
        progress = false;
        for (size_t k = 0; k < roundRobin_.size() && !frame_.queue.empty(); ++k) {
            rrCursor_ = (rrCursor_ + 1) % roundRobin_.size();
            Client& c = clientMap_.at(roundRobin_[rrCursor_]);
            if (c.credits == 0 && now >= c.benchedUntil)
                c.credits = 1; // served its time: one credit to show it is back
            if (!c.ready)
                continue;
            uint32_t tileId = 0;
            double ms = 0;
            if (!takeTileFor(rrCursor_, tileId, ms))
                continue;
            progress = true;
            dealt_[rrCursor_].push_back(tileId);
            dealtWorkMs_[rrCursor_] += ms;
        }
    }
    std::vector<std::string> unreachable;
    const Clock::duration base = jobDeadline();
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
            for (uint32_t t : tiles) {
                TileState& st = frame_.state[t];
                st.holders.erase(std::remove(st.holders.begin(), st.holders.end(), c.peer),
                                 st.holders.end());
                requeueIfNeeded(t);
            }
            unreachable.push_back(c.peer);
            continue;
        }
        // Each job's deadline: the floor (or the slowest recent round trip, scaled) plus, scaled
        // alike, the expected render time of the work the client holds ahead of it.
        double aheadMs = 0;
        for (const Job& j : c.inFlight)
            if (!j.expired)
                aheadMs += estimateMs(c, j.frame, j.tile);
        for (uint32_t t : tiles) {
            aheadMs += estimateMs(c, frame_.id, t);
            auto extra = std::chrono::duration_cast<Clock::duration>(
                std::chrono::duration<double, std::milli>(options_.jobDeadlineFactor * aheadMs));
            c.inFlight.push_back({frame_.id, t, now, now + base + extra, false});
        }
        counters_.tilesSent += tiles.size();
    }
    for (const std::string& peer : unreachable)
        dropClient(peer, "unreachable");
    if (!unreachable.empty())
        dispatch(); // the others may take the tiles (each call drops a client: it ends)
    else if (!frame_.queue.empty())
        settleStarvedTiles();
}

void ImageServer::expireJobs() {
    auto now = Clock::now();
    bool any = false;
    for (auto& [peer, c] : clientMap_) {
        uint32_t expiredNow = 0;
        for (Job& j : c.inFlight) {
            if (j.expired || now < j.deadline)
                continue;
            j.expired = true;
            ++expiredNow;
            ++counters_.jobsExpired;
            if (frame_.active && j.frame == frame_.id) {
                TileState& st = frame_.state[j.tile];
                st.holders.erase(std::remove(st.holders.begin(), st.holders.end(), peer),
                                 st.holders.end());
                if (!st.forwarded) {
                    st.tried.push_back(peer);
                    ++frame_.requeued;
                    ++counters_.tilesRequeued;
                    requeueIfNeeded(j.tile);
                }
            }
        }
        if (expiredNow == 0)
            continue;
        any = true;
        c.timelyStreak = 0;
        c.credits /= 2;
        if (c.credits == 0)
            c.benchedUntil = now + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double, std::milli>(options_.benchMs));
        spdlog::warn("client {} missed the deadline of {} jobs: re-issued, {} credits left{}",
                     c.name, expiredNow, c.credits, c.credits == 0 ? " (benched)" : "");
        // A hoarder's expired jobs must not pile up: keep the newest few (live jobs are bounded
        // by kMaxTilesInFlight already).
        size_t expiredHeld = size_t(std::count_if(c.inFlight.begin(), c.inFlight.end(),
                                                  [](const Job& j) { return j.expired; }));
        for (auto it = c.inFlight.begin();
             it != c.inFlight.end() && expiredHeld > kMaxTilesInFlight;) {
            if (it->expired) {
                it = c.inFlight.erase(it);
                --expiredHeld;
            } else {
                ++it;
            }
        }
    }
    if (any)
        dispatch();
}

void ImageServer::dropClient(const std::string& peer, const std::string& why) {
    auto it = clientMap_.find(peer);
    if (it == clientMap_.end())
        return;
    Client& c = it->second;
    size_t requeued = 0;
    for (const Job& j : std::vector(c.inFlight)) {
        if (!j.expired && frame_.active && j.frame == frame_.id && !frame_.state[j.tile].forwarded)
            ++requeued;
        releaseTile(c, j.frame, j.tile, true);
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
    info.setUpAxis(modelUp_);
    auto lo = info.initBoundsMin(3), hi = info.initBoundsMax(3);
    for (unsigned a = 0; a < 3; ++a) {
        lo.set(a, boundsMin_[int(a)]);
        hi.set(a, boundsMax_[int(a)]);
    }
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
    expireJobs();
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
                displayPeer_.clear(); // another display may now own the stream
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
