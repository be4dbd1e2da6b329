#include "k10/display/display_link.hpp"

#include <cmath>
#include <spdlog/spdlog.h>

#include "k10/util/check.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {

namespace {
using Body = proto::Envelope::Body;
}

DisplayLink::DisplayLink(const std::string& endpoint, const std::vector<TileEncoding>& encodings,
                         const CurvePeerKeys& keys)
    : context_(1), socket_(context_, zmq::socket_type::dealer) {
    // The endpoint passed checkEndpoint (k10-display's main) before it got here.
    configureSocket(socket_, false);
    if (keys.enabled()) {
        makeCurveClient(socket_, keys);
        refusal_.emplace(context_, socket_);
    }
    limits_.maxBytes = size_t(16) << 20;
    socket_.connect(endpoint);
    waiter_.add(socket_, false);
    OutgoingMessage hello;
    auto h = hello.body().initDisplayHello();
    h.setName(processName());
    writeEncodings(h.initEncodings(unsigned(encodings.size())), encodings);
    sendMessage(socket_, hello.toZmq());
    lastHeardUs_ = steadyMicros();
}

DisplayLink::~DisplayLink() {
    // A display that ends on an error still says bye, so the server frees the frame stream for
    // the next display at once (not after the owner's silence deadline). Linger briefly so the
    // bye leaves before the socket closes.
    if (byeSent_)
        return;
    try {
        socket_.set(zmq::sockopt::linger, 200);
        sayBye();
    } catch (const std::exception&) {
        // Closing anyway; the server's deadline frees the stream.
    }
}

void DisplayLink::sayBye() {
    OutgoingMessage bye;
    bye.body().initBye().setReason("display closing");
    sendMessage(socket_, bye.toZmq());
    byeSent_ = true;
    waiter_.touched(0);
}

uint64_t DisplayLink::request(const FrameSettings& s, int samples) {
    K10_CHECK(samples >= 1 && samples <= kMaxSamples, "{} samples", samples);
    OutgoingMessage m;
    auto r = m.body().initFrameRequest();
    uint64_t id = nextRequest_++;
    r.setRequestId(id);
    writeView(r.initView(), s.view);
    r.setLevel(uint32_t(s.level)); // floor(t): the server reads levelT
    r.setLevelT(s.level);
    r.setMode(toProto(s.mode));
    r.setMask(s.mask);
    r.setWidth(uint32_t(s.width));
    r.setHeight(uint32_t(s.height));
    r.setSamples(uint32_t(samples));
    writeLook(r.initLook(), s.look);
    sendMessage(socket_, m.toZmq());
    waiter_.touched(0);
    pendingRequest_ = id;
    requested_.push_back({id, s, samples});
    if (requested_.size() > 64)
        requested_.erase(requested_.begin());
    requestSentUs_ = steadyMicros();
    return id;
}

bool DisplayLink::serverSilent() const {
    return steadyMicros() - lastHeardUs_ > uint64_t(kHeartbeatMs) * kMissedHeartbeats * 1000;
}

std::optional<std::string> DisplayLink::takeRejection() {
    auto r = rejection_;
    rejection_.reset();
    return r;
}

bool DisplayLink::poll(int timeoutMs) {
    completedNow_ = false;
    if (refusal_ && refusal_->refused())
        throw InputError("--key", "the server refused this key (is its .pub on the server's "
                                  "--display-keys?)");
    waiter_.wait(timeoutMs); // returns at once while the socket may still hold input
    for (int i = 0; i < 4096; ++i) {
        auto msg = waiter_.receive(0);
        if (!msg)
            break;
        lastHeardUs_ = steadyMicros();
        try {
            handle(*msg);
        } catch (const DecodeError& e) {
            spdlog::warn("ignored a message from the server: {}", e.what());
        }
    }
    uint64_t now = steadyMicros();
    if (now >= nextBeatUs_) {
        nextBeatUs_ = now + uint64_t(kHeartbeatMs) * 1000;
        OutgoingMessage hb;
        hb.body().initHeartbeat().setSentUs(now);
        sendMessage(socket_, hb.toZmq());
        waiter_.touched(0);
    }
    return completedNow_;
}

void DisplayLink::handle(const Received& msg) {
    IncomingMessage in(msg.body, limits_);
    guardDecode([&] {
        auto body = in.envelope().getBody();
        switch (body.which()) {
        case Body::SERVER_INFO: {
            auto info = body.getServerInfo();
            levels_.clear();
            for (auto l : info.getLevels())
                levels_.push_back({l.getPrimitives(), l.getIou(), l.getHausdorffVox(),
                                   l.getHausdorffRel(), l.getMeasured()});
            liveClients_ = info.getClients();
            if (info.getUpAxis() >= kUpAxisCount)
                throw DecodeError("server info: up axis out of range");
            model_.up = UpAxis(info.getUpAxis());
            if (info.getBoundsMin().size() == 3 && info.getBoundsMax().size() == 3) {
                auto lo = info.getBoundsMin(), hi = info.getBoundsMax();
                model_.boundsMin = {lo[0], lo[1], lo[2]};
                model_.boundsMax = {hi[0], hi[1], hi[2]};
                for (int a = 0; a < 3; ++a)
                    if (!std::isfinite(model_.boundsMin[a]) ||
                        !std::isfinite(model_.boundsMax[a]) ||
                        !(model_.boundsMin[a] <= model_.boundsMax[a]))
                        throw DecodeError("server info: bad bounding box");
            }
            hasInfo_ = true;
            break;
        }
        case Body::HEARTBEAT:
            liveClients_ = body.getHeartbeat().getClients();
            break;
        case Body::FRAME_STARTED: {
            auto st = body.getFrameStarted();
            if (st.getRequestId() != pendingRequest_)
                break; // an older camera: superseded
            if (st.getFrameId() <= currentFrame_)
                throw DecodeError("frame ids must increase");
            // The frame must have the size this display asked for: a lying server could
            // otherwise make the canvas allocate without bound (100000^2 pixels is 30 GB).
            const Requested* asked = nullptr;
            for (const Requested& r : requested_)
                if (r.id == st.getRequestId())
                    asked = &r;
            if (!asked || st.getWidth() != uint32_t(asked->settings.width) ||
                st.getHeight() != uint32_t(asked->settings.height))
                throw DecodeError("frame of " + std::to_string(st.getWidth()) + "x" +
                                  std::to_string(st.getHeight()) +
                                  " pixels is not the size requested");
            // Every tile holds a pixel at least: more tiles than pixels is a lying server (and
            // a later pass keeps a flag per tile).
            if (uint64_t(st.getTiles()) > uint64_t(st.getWidth()) * st.getHeight())
                throw DecodeError(std::to_string(st.getTiles()) + " tiles in a frame of " +
                                  std::to_string(st.getWidth()) + "x" +
                                  std::to_string(st.getHeight()) + " pixels");
            const uint32_t pass = st.getSamplePass();
            if (st.getSamples() != uint32_t(asked->samples) || pass >= uint32_t(asked->samples))
                throw DecodeError("sample pass " + std::to_string(pass) + " of " +
                                  std::to_string(st.getSamples()) + " when " +
                                  std::to_string(asked->samples) + " were asked for");
            if (pass == 0) {
                if (!canvas_.start(int(st.getWidth()), int(st.getHeight()), st.getTiles()))
                    throw DecodeError("frame size out of range");
            } else {
                // A later pass of the view on the canvas: it must follow the pass just completed.
                if (currentFrame_ != last_.frameId || last_.requestId != st.getRequestId() ||
                    !canvas_.startPass(int(pass), st.getTiles()))
                    throw DecodeError("sample pass " + std::to_string(pass) +
                                      " does not follow the pass on the canvas");
                passTiles_.assign(st.getTiles(), 0);
            }
            supersededFrame_ = currentFrame_;
            currentFrame_ = st.getFrameId();
            currentSettings_ = asked->settings;
            currentSettings_.samplePass = int(pass);
            currentSamples_ = asked->samples;
            inProgress_ = FrameResult{};
            inProgress_.frameId = currentFrame_;
            inProgress_.requestId = st.getRequestId();
            inProgress_.settings = currentSettings_;
            inProgress_.samples = currentSamples_;
            inProgress_.tiles = st.getTiles();
            if (pass > 0)
                inProgress_.firstPassDisplayMs = last_.firstPassDisplayMs;
            break;
        }
        case Body::TILE_RESULTS: {
            for (auto t : body.getTileResults().getResults()) {
                uint64_t f = t.getFrameId();
                if (f != currentFrame_) {
                    if (f < currentFrame_)
                        ++staleAfterStart_;
                    continue; // never paint a tile of another view
                }
                auto px = t.getPixels();
                TileRect rect = readRect(t.getRect());
                const uint8_t* rgb = px.begin();
                size_t bytes = px.size();
                std::string problem;
                TileEncoding encoding = TileEncoding::Rgb8;
                try {
                    encoding = fromProto(t.getEncoding());
                } catch (const DecodeError& e) {
                    problem = e.what();
                }
                if (problem.empty() && encoding != TileEncoding::Rgb8) {
                    if (decodeTile(encoding, px.begin(), px.size(), rect.width, rect.height,
                                   decoded_, problem)) {
                        rgb = decoded_.data();
                        bytes = decoded_.size();
                    }
                }
                if (problem.empty() && canvas_.pass() > 0) {
                    // A later pass adds its tiles to sums: each once.
                    const uint32_t id = t.getTileId();
                    if (id >= passTiles_.size() || passTiles_[id])
                        problem = "not a new tile of sample pass " + std::to_string(canvas_.pass());
                    else
                        passTiles_[id] = 1;
                }
                if (problem.empty() && !canvas_.paste(rect, rgb, bytes))
                    problem = "does not fit the frame";
                if (!problem.empty()) {
                    ++undecodable_;
                    if (badTileLog_.allow())
                        spdlog::warn("refused tile {} of frame {} from the server: {}{}",
                                     t.getTileId(), f, problem,
                                     badTileLog_.suppressed()
                                         ? " (and " + std::to_string(badTileLog_.suppressed()) +
                                               " more not logged)"
                                         : "");
                    continue;
                }
                if (inProgress_.displayFirstTileMs < 0)
                    inProgress_.displayFirstTileMs = (steadyMicros() - requestSentUs_) / 1000.0;
            }
            break;
        }
        case Body::FRAME_STATS: {
            auto s = body.getFrameStats();
            if (s.getFrameId() != currentFrame_)
                break;
            if (!canvas_.complete())
                throw DecodeError("frame stats before all tiles of frame " +
                                  std::to_string(currentFrame_));
            inProgress_.clients = s.getClients();
            inProgress_.requeued = s.getRequeuedTiles();
            inProgress_.elapsedMs = s.getElapsedMs();
            inProgress_.firstTileMs = s.getFirstTileMs();
            inProgress_.droppedTotal = s.getDroppedTiles();
            inProgress_.wireBytes = s.getWireBytes();
            inProgress_.pixelBytes = s.getPixelBytes();
            inProgress_.clientBytes = s.getClientBytes();
            inProgress_.liarsDropped = s.getLiarsDropped();
            inProgress_.jobsExpired = s.getJobsExpired();
            inProgress_.lastLiar = s.getLastLiar().cStr();
            inProgress_.clientTiles.clear();
            if (s.getClientNames().size() == s.getClientTiles().size())
                for (uint32_t k = 0; k < s.getClientTiles().size() && k < 256; ++k)
                    inProgress_.clientTiles.emplace_back(s.getClientNames()[k].cStr(),
                                                         s.getClientTiles()[k]);
            inProgress_.cancelledJobsTotal = s.getCancelledJobs();
            if (s.getSamplePass() != uint32_t(currentSettings_.samplePass))
                throw DecodeError("frame stats of another sample pass");
            inProgress_.displayMs = (steadyMicros() - requestSentUs_) / 1000.0;
            if (currentSettings_.samplePass == 0)
                inProgress_.firstPassDisplayMs = inProgress_.displayMs;
            liveClients_ = s.getLiveClients();
            last_ = inProgress_;
            completedNow_ = true;
            // The whole frame of one camera, kept until the next is whole (no tearing).
            completed_.width = canvas_.width();
            completed_.height = canvas_.height();
            completed_.pixels = canvas_.pixels();
            completed_.requestId = last_.requestId;
            completed_.samplePass = last_.settings.samplePass;
            completed_.serial++;
            break;
        }
        case Body::FRAME_REJECTED:
            rejection_ = std::string(body.getFrameRejected().getReason().cStr());
            break;
        case Body::REJECT:
            spdlog::warn("server rejected a message: {}", body.getReject().getReason().cStr());
            // Refused before being served (another display owns the stream, say): nothing will
            // come, so the caller hears it as a rejection instead of waiting.
            if (!hasServerInfo())
                rejection_ = std::string(body.getReject().getReason().cStr());
            break;
        default:
            throw DecodeError(std::string("unexpected ") + bodyName(body.which()));
        }
        return 0;
    });
}

} // namespace k10
