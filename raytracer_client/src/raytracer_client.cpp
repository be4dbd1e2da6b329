// The stateless ray-tracer client: it holds the immutable model, pulls tile jobs from the image
// server, renders each with the same renderTile as k10-render and sends the pixels back. It keeps
// no frame state: every job carries its camera, level, size and rectangle.
#include "k10/raytracer/raytracer_client.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <thread>
#include <unistd.h>

#include "k10/model/level_morph.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/net/curve_security.hpp"
#include "k10/net/messaging.hpp"
#include "k10/net/tile_results.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/render/tile_renderer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"
#include "model_cache.hpp"

namespace {

using Body = k10::proto::Envelope::Body;
using Clock = std::chrono::steady_clock;
using Options = k10::RaytracerClientOptions;

// A private folder for fetches when the model cache cannot be used; removed at exit.
struct ScratchDir {
    std::string path;
    ~ScratchDir() {
        std::error_code ec;
        if (!path.empty())
            std::filesystem::remove_all(path, ec);
    }
};

// Why a session with the server ended.
enum class SessionEnd { Stop, Reconnect };

class ClientLoop {
  public:
    ClientLoop(zmq::context_t& context, Options opt, const std::atomic<bool>& stop)
        : opt_(std::move(opt)), context_(context), stop_(stop),
          cache_(opt_.cacheDir.empty() ? k10::ModelCache::defaultDir() : opt_.cacheDir) {
        if (!opt_.modelPath.empty()) {
            model_ = k10::readModel(opt_.modelPath);
            haveModel_ = true;
            spdlog::info("model {} ({} levels, hash {})", opt_.modelPath, model_.levelCount(),
                         model_.contentHash);
        }
        k10::setThreadCount(opt_.threads);
    }

    int run() {
        int backoffMs = 100;
        while (!stopping()) {
            Clock::time_point started = Clock::now();
            SessionEnd end = session();
            if (end == SessionEnd::Stop)
                break;
            // A session that lasted a while was healthy: start the back-off again.
            if (Clock::now() - started > std::chrono::seconds(5))
                backoffMs = 100;
            spdlog::info("reconnecting in {} ms", backoffMs);
            for (int t = 0; t < backoffMs && !stopping(); t += 20)
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            backoffMs = std::min(backoffMs * 2, 2000);
        }
        return exitCode_;
    }

  private:
    bool send(zmq::socket_t& s, k10::OutgoingMessage& m) { return k10::sendMessage(s, m.toZmq()); }

    void sendHello(zmq::socket_t& s) {
        k10::OutgoingMessage m;
        auto h = m.body().initClientHello();
        h.setThreads(uint32_t(opt_.threads));
        h.setMaxInFlight(uint32_t(opt_.inFlight));
        h.setModelHash(haveModel_ ? model_.contentHash : "");
        auto caps = h.initCapabilities(4);
        caps.set(0, "blend");
        caps.set(1, "union");
        caps.set(2, "mask");
        caps.set(3, "rgb8");
        h.setName(k10::processName());
        k10::writeEncodings(h.initEncodings(unsigned(opt_.encodings.size())), opt_.encodings);
        send(s, m);
    }

    SessionEnd session() {
        zmq::socket_t sock(context_, zmq::socket_type::dealer);
        k10::configureSocket(sock, false);
        std::optional<k10::KeyRefusalWatch> refusal;
        if (opt_.keys.enabled()) {
            k10::makeCurveClient(sock, opt_.keys);
            refusal.emplace(context_, sock);
        }
        sock.connect(opt_.server);
        jobs_.clear(); // jobs of an earlier session belong to frames this server never made
        nextJob_ = 0;
        results_.clear();
        sendHello(sock);
        bool welcomed = false;
        Clock::time_point lastHeard = Clock::now(), nextBeat = Clock::now();
        auto deadAfter = std::chrono::milliseconds(opt_.heartbeatMs * k10::kMissedHeartbeats);
        k10::DecodeLimits limits;
        limits.maxBytes = size_t(32) << 20; // model chunks are 1 MiB
        k10::SocketWaiter waiter;           // one poll(2) per wait, not zmq::poll's several calls
        waiter.add(sock, false);
        std::optional<SessionEnd> end;
        // Handles every waiting message (the jobs go into jobs_); stops at one that ends the
        // session.
        auto drain = [&] {
            while (!end) {
                auto msg = waiter.receive(0);
                if (!msg)
                    break;
                lastHeard = Clock::now();
                try {
                    k10::IncomingMessage in(msg->body, limits);
                    end = k10::guardDecode([&] { return handle(sock, in, welcomed); });
                } catch (const k10::DecodeError& e) {
                    spdlog::warn("ignored a message from the server: {}", e.what());
                }
            }
            if (end)
                jobs_.resize(std::min(jobs_.size(), nextJob_)); // nothing more to render
        };
        while (!stopping()) {
            waiter.wait(100);
            // Take every waiting message first, so the tiles in hand are rendered back to back
            // and their results can share messages.
            drain();
            if (end)
                return *end;
            if (!jobs_.empty()) {
                renderJobs(sock, drain);
                waiter.touched(0);
                if (end)
                    return *end;
            }
            if (refusal && refusal->refused()) {
                std::fprintf(stderr,
                             "k10-raytracer: --key: the server refused this key (is its .pub on "
                             "the server's --client-keys?)\n");
                exitCode_ = 2;
                refused_ = true;
                return SessionEnd::Stop;
            }
            auto now = Clock::now();
            if (now - lastHeard > deadAfter) {
                spdlog::warn("no word from the server for {} ms", deadAfter.count());
                return SessionEnd::Reconnect;
            }
            if (now >= nextBeat && welcomed) {
                nextBeat = now + std::chrono::milliseconds(opt_.heartbeatMs);
                k10::OutgoingMessage hb;
                hb.body().initHeartbeat().setSentUs(k10::steadyMicros());
                send(sock, hb);
                waiter.touched(0);
            }
        }
        k10::OutgoingMessage bye;
        bye.body().initBye().setReason("client stopping");
        send(sock, bye);
        return SessionEnd::Stop;
    }

    // Returns a SessionEnd when the session must end, nullopt to carry on.
    std::optional<SessionEnd> handle(zmq::socket_t& sock, const k10::IncomingMessage& in,
                                     bool& welcomed) {
        auto body = in.envelope().getBody();
        switch (body.which()) {
        case Body::WELCOME: {
            auto w = body.getWelcome();
            if (!w.getAccepted()) {
                std::string other = w.getModelHash();
                // A model that came from a server is not the user's choice: when the server
                // (restarted) renders and serves another one, take that one instead.
                if (haveModel_ && opt_.modelPath.empty() && w.getModelSize() > 0 &&
                    !other.empty() && other != model_.contentHash) {
                    spdlog::info("the server now renders model {}: dropping {}", other,
                                 model_.contentHash);
                    haveModel_ = false;
                    model_ = k10::Model{};
                    prepared_.clear();
                    return SessionEnd::Reconnect;
                }
                std::fprintf(stderr, "k10-raytracer: refused by the server: %s\n",
                             w.getReason().cStr());
                exitCode_ = 2;
                refused_ = true;
                return SessionEnd::Stop;
            }
            welcomed = true;
            spdlog::info("welcomed by the server ({} credits)", w.getMaxInFlight());
            if (!haveModel_) {
                expectedHash_ = w.getModelHash();
                expectedSize_ = w.getModelSize();
                if (!k10::ModelCache::validHash(expectedHash_))
                    throw k10::DecodeError("welcome names model hash '" +
                                           expectedHash_.substr(0, 80) + "', not a hex digest");
                if (auto cached = cache_.load(expectedHash_)) {
                    useModel(sock, std::move(*cached));
                    spdlog::info("model {} cached at {} ({} levels): not fetched", expectedHash_,
                                 cache_.pathFor(expectedHash_), model_.levelCount());
                    return std::nullopt;
                }
                if (expectedSize_ == 0 || expectedSize_ > (uint64_t(8) << 30))
                    throw k10::DecodeError("welcome announces a model of size " +
                                           std::to_string(expectedSize_));
                startModelFetch(sock);
            }
            return std::nullopt;
        }
        case Body::MODEL_CHUNK:
            return onModelChunk(sock, body.getModelChunk());
        case Body::TILE_JOBS:
            onTileJobs(body.getTileJobs());
            return std::nullopt;
        case Body::CANCEL_JOBS:
            cancelJobs(sock, body.getCancelJobs().getFrameId());
            return std::nullopt;
        case Body::HEARTBEAT:
            return std::nullopt;
        case Body::BYE:
            spdlog::info("server said bye: {}", body.getBye().getReason().cStr());
            return SessionEnd::Reconnect;
        case Body::REJECT: {
            std::string reason = body.getReject().getReason();
            spdlog::warn("server rejected a message: {}", reason);
            // The server forgot us (it declared us dead, or restarted): start over.
            if (reason.rfind("unknown client", 0) == 0)
                return SessionEnd::Reconnect;
            return std::nullopt;
        }
        default:
            throw k10::DecodeError(std::string("unexpected ") + k10::bodyName(body.which()));
        }
    }

    void startModelFetch(zmq::socket_t& sock) {
        std::string why;
        if (!fetch_.start(cache_, expectedHash_, why)) {
            // No usable cache (read-only home, no HOME): fetch into a private folder instead.
            if (scratch_.path.empty()) {
                const char* tmp = std::getenv("TMPDIR");
                std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/k10-model-XXXXXX";
                std::vector<char> name(pattern.begin(), pattern.end());
                name.push_back('\0');
                if (!mkdtemp(name.data()))
                    throw std::runtime_error("cannot create a temporary model folder");
                scratch_.path = name.data();
            }
            spdlog::warn("model cache {} unusable ({}): fetching into {} without caching",
                         cache_.dir(), why, scratch_.path);
            std::string why2;
            if (!fetch_.start(k10::ModelCache(scratch_.path), expectedHash_, why2))
                throw std::runtime_error("cannot store the fetched model: " + why2);
        }
        fetchedBytes_ = 0;
        fetchTimer_.reset();
        spdlog::info("fetching model {} ({} bytes) from the server", expectedHash_, expectedSize_);
        requestChunk(sock);
    }

    // The model is loaded and verified: tell the server tile jobs may come.
    void useModel(zmq::socket_t& sock, k10::Model model) {
        model_ = std::move(model);
        prepared_.clear();
        morphs_.clear(); // geomorphs of the model before
        haveModel_ = true;
        k10::OutgoingMessage m;
        m.body().initClientReady().setModelHash(model_.contentHash);
        send(sock, m);
    }

    void requestChunk(zmq::socket_t& sock) {
        k10::OutgoingMessage m;
        auto r = m.body().initModelRequest();
        r.setHash(expectedHash_);
        r.setOffset(fetchedBytes_);
        send(sock, m);
    }

    std::optional<SessionEnd> onModelChunk(zmq::socket_t& sock, k10::proto::ModelChunk::Reader c) {
        if (haveModel_ || !fetch_.active())
            throw k10::DecodeError("unrequested model chunk");
        auto data = c.getData();
        if (std::string(c.getHash().cStr()) != expectedHash_ || c.getOffset() != fetchedBytes_ ||
            c.getTotalSize() != expectedSize_ || data.size() == 0 ||
            fetchedBytes_ + data.size() > expectedSize_)
            throw k10::DecodeError("model chunk does not continue the transfer");
        fetch_.append(data.begin(), data.size());
        fetchedBytes_ += data.size();
        if (fetchedBytes_ < expectedSize_) {
            requestChunk(sock);
            return std::nullopt;
        }
        k10::Model fetched;
        try {
            fetched = fetch_.finish(); // recomputes the content hash, then renames into place
        } catch (const k10::InputError& e) {
            spdlog::error("fetched model is invalid: {}", e.what());
            return SessionEnd::Reconnect;
        }
        spdlog::info("model fetched and verified in {:.0f} ms ({} levels), cached as {}",
                     fetchTimer_.elapsedMs(), fetched.levelCount(), fetch_.path());
        useModel(sock, std::move(fetched));
        return std::nullopt;
    }

    // Level t: a stored level is kept for the session; a geomorph between two (the budget's
    // moving frames, the level slider) is built on demand and the last few kept. The budget's
    // moving frames range from the user's level to coarser ones, and the refine after a motion
    // returns to the user's level: the finest geomorph in recent use is never the one evicted,
    // so that refine finds it prepared however many levels the motion went through.
    const k10::PreparedLevel& level(double t) {
        if (!k10::isStoredLevel(t)) {
            auto it = std::find_if(morphs_.begin(), morphs_.end(),
                                   [t](const Morph& m) { return m.t == t; });
            if (it == morphs_.end()) {
                k10::Timer timer;
                morphs_.push_back({t,
                                   k10::prepareBalls(k10::morphBalls(model_, t), k10::morphKernel(model_, t),
                                                     model_.grid, int(std::floor(t))),
                                   0});
                it = std::prev(morphs_.end());
                spdlog::debug("prepared level {} ({} primitives) in {:.1f} ms", t,
                              k10::primitiveCount(*it->prepared), timer.elapsedMs());
            }
            it->lastUse = ++morphUses_;
            const double used = it->t;
            if (morphs_.size() > kMorphsKept) {
                auto recent = [&](const Morph& m) {
                    return m.lastUse + kMorphRecent >= morphUses_;
                };
                auto finest = morphs_.end();
                for (auto m = morphs_.begin(); m != morphs_.end(); ++m)
                    if (recent(*m) && (finest == morphs_.end() || m->t < finest->t))
                        finest = m;
                auto oldest = morphs_.end();
                for (auto m = morphs_.begin(); m != morphs_.end(); ++m)
                    if (m != finest && m->t != used &&
                        (oldest == morphs_.end() || m->lastUse < oldest->lastUse))
                        oldest = m;
                if (oldest != morphs_.end())
                    morphs_.erase(oldest);
            }
            return *std::find_if(morphs_.begin(), morphs_.end(), [used](const Morph& m) {
                        return m.t == used;
                    })->prepared;
        }
        const int l = int(t);
        auto it = prepared_.find(l);
        if (it == prepared_.end()) {
            k10::Timer t;
            it = prepared_.emplace(l, k10::prepareLevel(model_, l)).first;
            spdlog::info("prepared level {} ({} primitives) in {:.1f} ms", l,
                         k10::primitiveCount(*it->second), t.elapsedMs());
        }
        return *it->second;
    }

    // Validates the jobs and keeps them for renderJobs; a bad job is logged and skipped.
    void onTileJobs(k10::proto::TileJobs::Reader message) {
        if (!haveModel_)
            throw k10::DecodeError("tile jobs before the model is loaded");
        auto list = message.getJobs();
        if (list.size() == 0 || list.size() > k10::kMaxTilesInFlight)
            throw k10::DecodeError(std::to_string(list.size()) + " tile jobs in one message");
        for (auto job : list) {
            try {
                jobs_.push_back(k10::guardDecode([&] { return readJob(job); }));
            } catch (const k10::DecodeError& e) {
                spdlog::warn("ignored a tile job from the server: {}", e.what());
            }
        }
    }

    struct Job {
        uint64_t frameId;
        uint32_t tileId;
        k10::FrameSettings settings;
        k10::TileRect rect;
        k10::TileEncoding encoding;
    };

    Job readJob(k10::proto::TileJob::Reader job) {
        k10::FrameSettings s;
        s.view = k10::readView(job.getView());
        s.mode = k10::fromProto(job.getMode());
        s.mask = job.getMask();
        s.width = int(std::min<uint32_t>(job.getWidth(), 1 << 16));
        s.height = int(std::min<uint32_t>(job.getHeight(), 1 << 16));
        s.level = job.getLevelT();
        if (job.getSamplePass() >= uint32_t(k10::kMaxSamples))
            throw k10::DecodeError("job sample pass " + std::to_string(job.getSamplePass()) +
                                   " out of range");
        s.samplePass = int(job.getSamplePass());
        if (job.hasLook())
            s.look = k10::readLook(job.getLook());
        if (s.look.colourBy == k10::ColourBy::LevelError) {
            if (model_.reference.empty()) {
                // A server without the model file cannot refuse the request: the tile is drawn
                // in the plain colour rather than not at all.
                if (!noReferenceWarned_)
                    spdlog::warn("asked to colour by level error, but the model stores no "
                                 "reference distance field: drawing the object colour");
                noReferenceWarned_ = true;
                s.look.colourBy = k10::ColourBy::Albedo;
            }
        }
        k10::TileRect r = k10::readRect(job.getRect());
        if (!k10::levelProblem(model_, s.level).empty())
            throw k10::DecodeError("job level out of range");
        if (!r.fitsIn(s.width, s.height) || size_t(r.width) * size_t(r.height) > (size_t(1) << 20))
            throw k10::DecodeError("job rectangle outside the image");
        k10::TileEncoding e = k10::fromProto(job.getEncoding());
        if (std::find(opt_.encodings.begin(), opt_.encodings.end(), e) == opt_.encodings.end())
            e = k10::TileEncoding::Rgb8; // not offered: raw stays for everyone
        return {job.getFrameId(), job.getTileId(), s, r, e};
    }

    // Drops the jobs not started yet (from nextJob_ on) of frames before `frameId`, and tells the
    // server which, so it takes their credits back.
    void cancelJobs(zmq::socket_t& sock, uint64_t frameId) {
        std::vector<std::pair<uint64_t, uint32_t>> dropped;
        auto keep = jobs_.begin() + std::ptrdiff_t(std::min(nextJob_, jobs_.size()));
        for (auto it = keep; it != jobs_.end(); ++it) {
            if (it->frameId < frameId)
                dropped.emplace_back(it->frameId, it->tileId);
            else
                *keep++ = std::move(*it);
        }
        jobs_.erase(keep, jobs_.end());
        if (dropped.empty())
            return;
        jobsCancelled_ += dropped.size();
        k10::OutgoingMessage m{unsigned(16 + 4 * dropped.size())};
        auto list = m.body().initJobsDropped().initJobs(unsigned(dropped.size()));
        for (unsigned i = 0; i < dropped.size(); ++i) {
            list[i].setFrameId(dropped[i].first);
            list[i].setTileId(dropped[i].second);
        }
        send(sock, m);
        spdlog::debug("dropped {} jobs of superseded frames ({} in all)", dropped.size(),
                      jobsCancelled_);
    }

    // Renders the jobs in hand in order; results go out together while tiles are quick
    // (k10::holdResult), one by one otherwise. Between tiles the messages that arrived are
    // handled, so a camera change cancels the jobs not started yet.
    void renderJobs(zmq::socket_t& sock, const std::function<void()>& between) {
        k10::Timer batchAge;
        for (size_t i = 0; i < jobs_.size(); ++i) {
            nextJob_ = i;
            if (i > 0)
                between(); // may drop jobs from i on, or add new ones at the end
            if (i >= jobs_.size())
                break;
            const Job job = jobs_[i];
            if (results_.empty())
                batchAge.reset();
            if (buffers_.size() <= results_.size())
                buffers_.emplace_back();
            if (encoded_.size() <= results_.size())
                encoded_.emplace_back();
            k10::Pixels& pixels = buffers_[results_.size()]; // stays put until the batch is sent
            k10::Timer t;
            renderJob(job, pixels);
            double ms = t.elapsedMs();
            const k10::Pixels* out = &pixels;
            if (job.encoding != k10::TileEncoding::Rgb8) {
                k10::Pixels& packed = encoded_[results_.size()];
                k10::encodeTile(job.encoding, pixels.data(), job.rect.width, job.rect.height,
                                packed);
                out = &packed;
            }
            results_.add(job.frameId, job.tileId, job.rect, job.encoding, out->data(), out->size(),
                         ms);
            if (!k10::holdResult(i + 1 < jobs_.size(), ms, batchAge.elapsedMs(), results_.size(),
                                 jobs_.size()))
                k10::sendMessage(sock, results_.take());
        }
        if (!results_.empty())
            k10::sendMessage(sock, results_.take()); // a cancel can end the batch early
        jobs_.clear();
        nextJob_ = 0;
    }

    void renderJob(const Job& job, k10::Pixels& pixels) {
        k10::FrameSettings s = job.settings;
        if (s.look.colourBy == k10::ColourBy::LevelError) {
            if (model_.reference.empty())
                s.look.colourBy = k10::ColourBy::Albedo; // (readJob warned)
            else
                s.reference = &model_.reference;
        }
        const k10::TileRect& r = job.rect;
        const k10::PreparedLevel& prep = level(s.level);
        pixels.resize(size_t(3) * r.width * r.height);
        if (opt_.threads <= 1 || r.height < 2) {
            k10::renderTile(prep, s, r, pixels);
        } else {
            // Rows are independent: split the tile into bands, one per worker.
            int bands = std::min(opt_.threads, r.height);
            k10::parallelFor(size_t(bands), [&](size_t b0, size_t b1) {
                k10::Pixels band;
                for (size_t b = b0; b < b1; ++b) {
                    int y0 = int(b) * r.height / bands, y1 = int(b + 1) * r.height / bands;
                    k10::TileRect sub{r.x0, r.y0 + y0, r.width, y1 - y0};
                    k10::renderTile(prep, s, sub, band);
                    std::copy(band.begin(), band.end(), pixels.begin() + size_t(3) * r.width * y0);
                }
            });
        }
    }

    bool stopping() const { return stop_ || refused_; }

    Options opt_;
    zmq::context_t& context_;
    const std::atomic<bool>& stop_;
    bool refused_ = false; // the server refused us: stop for good
    k10::Model model_;
    bool haveModel_ = false;
    std::map<int, std::shared_ptr<const k10::PreparedLevel>> prepared_;
    std::vector<Job> jobs_; // received, not rendered yet
    size_t nextJob_ = 0;    // jobs_[nextJob_..] are not started
    uint64_t jobsCancelled_ = 0;
    // The geomorph levels prepared last (a few MB each at most) and when each was last used,
    // counted in level lookups (one a tile job); the finest used in the last kMorphRecent stays.
    struct Morph {
        double t;
        std::shared_ptr<const k10::PreparedLevel> prepared;
        uint64_t lastUse;
    };
    static constexpr size_t kMorphsKept = 4;
    static constexpr uint64_t kMorphRecent = 100000;
    std::vector<Morph> morphs_;
    uint64_t morphUses_ = 0;
    bool noReferenceWarned_ = false;
    std::deque<k10::Pixels> buffers_; // pixels of the results not sent yet, one per tile
    std::deque<k10::Pixels> encoded_; // the same, encoded, for jobs asking for an encoding
    k10::TileResultsBuilder results_;
    std::string expectedHash_;
    uint64_t expectedSize_ = 0, fetchedBytes_ = 0;
    k10::ModelCache cache_;
    k10::ModelCache::Fetch fetch_;
    ScratchDir scratch_;
    k10::Timer fetchTimer_;
    int exitCode_ = 0;
};

} // namespace

namespace k10 {

struct RaytracerClient::Impl : ClientLoop {
    using ClientLoop::ClientLoop;
};

RaytracerClient::RaytracerClient(zmq::context_t& context, RaytracerClientOptions options,
                                 const std::atomic<bool>& stop)
    : impl_(std::make_unique<Impl>(context, std::move(options), stop)) {}

RaytracerClient::~RaytracerClient() = default;

int RaytracerClient::run() {
    return impl_->run();
}

} // namespace k10
