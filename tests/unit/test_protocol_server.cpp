// The image server in-process (inproc endpoints) against scripted clients and a display:
// centre-first pull scheduling with credits, supersession, dead clients, refusals and hostile
// input.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <deque>
#include <map>
#include <thread>

#include "k10/net/messaging.hpp"
#include "k10/net/tile_results.hpp"
#include "k10/server/image_server.hpp"

using namespace k10;
using Body = proto::Envelope::Body;

namespace {

struct Harness {
    zmq::context_t ctx{1};
    std::atomic<bool> stop{false};
    std::unique_ptr<ImageServer> server;
    std::thread thread;
    std::string clientsEp, displayEp;

    // Scheduling is tested without spot checks or deadlines (their own cases turn them on).
    explicit Harness(int heartbeatMs = 1000,
                     double displayHoldMs = ImageServerOptions{}.displayHoldMs,
                     double jobDeadlineMs = 600000, double spotCheckShare = 0,
                     uint32_t probationTiles = 0) {
        static int n = 0;
        ++n;
        ImageServerOptions o;
        clientsEp = o.clientsEndpoint = "inproc://clients" + std::to_string(n);
        displayEp = o.displayEndpoint = "inproc://display" + std::to_string(n);
        o.tileSize = 32;
        o.maxInFlight = 3;
        o.heartbeatMs = heartbeatMs;
        o.displayHoldMs = displayHoldMs;
        o.jobDeadlineMs = jobDeadlineMs;
        o.spotCheckShare = spotCheckShare;
        o.probationTiles = probationTiles;
        server = std::make_unique<ImageServer>(ctx, o);
        thread = std::thread([this] { server->run(stop); });
    }
    ImageServerCounters finish() {
        stop = true;
        thread.join();
        return server->counters();
    }
    ~Harness() {
        if (thread.joinable())
            finish();
    }
};

struct Job {
    uint64_t frame;
    uint32_t tile;
    TileRect rect;
};

struct Peer {
    zmq::socket_t s;
    std::deque<Job> jobs; // received in a TileJobs message, not taken yet
    Peer(zmq::context_t& ctx, const std::string& ep) : s(ctx, zmq::socket_type::dealer) {
        configureSocket(s, false);
        s.connect(ep);
    }
    void send(OutgoingMessage& m) { REQUIRE(sendMessage(s, m.toZmq())); }
    void sendRaw(const void* data, size_t n) { sendMessage(s, zmq::message_t(data, n)); }
    // The next message that is not a heartbeat, or nullptr after timeoutMs.
    std::unique_ptr<IncomingMessage> next(int timeoutMs = 2000) {
        auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
        while (std::chrono::steady_clock::now() < deadline) {
            zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
            zmq::poll(&item, 1, std::chrono::milliseconds(10));
            while (auto r = receiveMessage(s, false)) {
                auto in = std::make_unique<IncomingMessage>(std::move(r->body), DecodeLimits{});
                if (in->which() != Body::HEARTBEAT)
                    return in;
            }
        }
        return nullptr;
    }
};

void hello(Peer& c, const std::string& hash, uint32_t inFlight) {
    OutgoingMessage m;
    auto h = m.body().initClientHello();
    h.setThreads(1);
    h.setMaxInFlight(inFlight);
    h.setModelHash(hash);
    h.setName("test");
    c.send(m);
}

uint64_t requestFrame(Peer& d, uint64_t requestId, int w, int h, double az = 30) {
    OutgoingMessage m;
    auto r = m.body().initFrameRequest();
    r.setRequestId(requestId);
    writeView(r.initView(), ViewSpec{az, 20, 3});
    r.setWidth(uint32_t(w));
    r.setHeight(uint32_t(h));
    d.send(m);
    auto st = d.next();
    REQUIRE(st);
    REQUIRE(st->which() == Body::FRAME_STARTED);
    CHECK(st->envelope().getBody().getFrameStarted().getRequestId() == requestId);
    return st->envelope().getBody().getFrameStarted().getFrameId();
}

// The jobs of one TileJobs message (checked to be one), in order. A CancelJobs before it is
// ignored, as a client may (it then renders the old jobs and the server drops their tiles).
std::vector<Job> takeJobMessage(Peer& c, int timeoutMs = 2000) {
    auto in = c.next(timeoutMs);
    while (in && in->which() == Body::CANCEL_JOBS)
        in = c.next(timeoutMs);
    REQUIRE(in);
    REQUIRE(in->which() == Body::TILE_JOBS);
    std::vector<Job> jobs;
    for (auto j : in->envelope().getBody().getTileJobs().getJobs())
        jobs.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect())});
    return jobs;
}

Job takeJob(Peer& c, int timeoutMs = 2000) {
    if (c.jobs.empty())
        for (const Job& j : takeJobMessage(c, timeoutMs))
            c.jobs.push_back(j);
    REQUIRE_FALSE(c.jobs.empty());
    Job j = c.jobs.front();
    c.jobs.pop_front();
    return j;
}

// Results for the jobs in one TileResults message; bytes != 0 gives every tile that many bytes.
// renderMs: the render time reported; the default, slower than a credit's work, keeps one tile
// per credit (what most tests here count on).
void answerAll(Peer& c, const std::vector<Job>& jobs, size_t bytes = 0, double renderMs = 2.0) {
    std::vector<std::vector<uint8_t>> pixels; // alive until the message is built
    TileResultsBuilder results;
    for (const Job& j : jobs) {
        pixels.emplace_back(bytes ? bytes : size_t(3) * j.rect.width * j.rect.height,
                            uint8_t(j.tile));
        results.add(j.frame, j.tile, j.rect, TileEncoding::Rgb8, pixels.back().data(),
                    pixels.back().size(), renderMs);
    }
    REQUIRE(sendMessage(c.s, results.take()));
}

void answer(Peer& c, const Job& j, size_t bytes = 0) {
    answerAll(c, {j}, bytes);
}

// Tiles of the display's TileResults messages until the frame's stats; their frame ids.
std::vector<uint64_t> tilesUntilStats(Peer& display) {
    std::vector<uint64_t> frames;
    for (;;) {
        auto in = display.next();
        REQUIRE(in);
        if (in->which() == Body::TILE_RESULTS) {
            for (auto t : in->envelope().getBody().getTileResults().getResults())
                frames.push_back(t.getFrameId());
            continue;
        }
        if (in->which() == Body::FRAME_STATS)
            return frames;
    }
}

void expectWelcome(Peer& c, bool accepted) {
    auto w = c.next();
    REQUIRE(w);
    REQUIRE(w->which() == Body::WELCOME);
    CHECK(w->envelope().getBody().getWelcome().getAccepted() == accepted);
}

} // namespace

TEST_CASE(
    "server: credits bound the tiles in flight and tiles come centre first and frame completes") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 2);
    expectWelcome(client, true);
    uint64_t f = requestFrame(display, 1, 128, 64); // 4 x 2 tiles
    Job a = takeJob(client), b = takeJob(client);
    CHECK(client.next(200) == nullptr);          // two credits: nothing more until we answer
    CHECK((a.rect.x0 == 32 || a.rect.x0 == 64)); // the central column pair comes first
    CHECK((b.rect.x0 == 32 || b.rect.x0 == 64));
    std::vector<Job> jobs{a, b};
    answer(client, a);
    answer(client, b);
    for (int i = 0; i < 6; ++i) {
        Job j = takeJob(client);
        CHECK(j.frame == f);
        answer(client, j);
    }
    int tiles = 0;
    for (;;) {
        auto in = display.next();
        REQUIRE(in);
        if (in->which() == Body::TILE_RESULTS) {
            tiles += int(in->envelope().getBody().getTileResults().getResults().size());
            continue;
        }
        REQUIRE(in->which() == Body::FRAME_STATS);
        auto s = in->envelope().getBody().getFrameStats();
        CHECK(s.getFrameId() == f);
        CHECK(s.getTiles() == 8);
        CHECK(s.getClients() == 1);
        break;
    }
    CHECK(tiles == 8);
    auto c = h.finish();
    CHECK(c.framesCompleted == 1);
    CHECK(c.tilesCompleted == 8);
}

TEST_CASE(
    "server: a new camera supersedes the frame - late tiles are dropped and never forwarded") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 3);
    expectWelcome(client, true);
    uint64_t f1 = requestFrame(display, 1, 256, 256);
    std::vector<Job> old{takeJob(client), takeJob(client), takeJob(client)};
    uint64_t f2 = requestFrame(display, 2, 64, 64, 90);
    CHECK(f2 > f1);
    for (auto& j : old)
        answer(client, j); // late: their frame is gone
    int newTiles = 0;
    while (newTiles < 4) {
        Job j = takeJob(client);
        CHECK(j.frame == f2); // queued tiles of the old frame were discarded
        answer(client, j);
        ++newTiles;
    }
    for (;;) {
        auto in = display.next();
        REQUIRE(in);
        if (in->which() == Body::TILE_RESULTS)
            for (auto t : in->envelope().getBody().getTileResults().getResults())
                CHECK(t.getFrameId() == f2);
        if (in->which() == Body::FRAME_STATS) {
            CHECK(in->envelope().getBody().getFrameStats().getDroppedTiles() == 3);
            break;
        }
    }
    auto c = h.finish();
    CHECK(c.lateTilesDropped == 3);
}

TEST_CASE("server: a camera change cancels the old frame's jobs a client has not started") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 3);
    expectWelcome(client, true);
    const uint64_t f1 = requestFrame(display, 1, 256, 256);
    const std::vector<Job> old = takeJobMessage(client);
    REQUIRE(old.size() >= 2);
    const uint64_t f2 = requestFrame(display, 2, 64, 64, 90);
    auto cancel = client.next();
    REQUIRE(cancel);
    REQUIRE(cancel->which() == Body::CANCEL_JOBS);
    CHECK(cancel->envelope().getBody().getCancelJobs().getFrameId() == f2);
    auto dropJobs = [&](const std::vector<Job>& jobs) {
        OutgoingMessage m;
        auto list = m.body().initJobsDropped().initJobs(unsigned(jobs.size()));
        for (unsigned i = 0; i < jobs.size(); ++i) {
            list[i].setFrameId(jobs[i].frame);
            list[i].setTileId(jobs[i].tile);
        }
        client.send(m);
    };
    // The first old job was started (its tile comes late), the others are dropped unrendered:
    // their credits come back, and the new frame's jobs follow.
    answer(client, old[0]);
    dropJobs(std::vector<Job>(old.begin() + 1, old.end()));
    std::vector<Job> fresh = takeJobMessage(client);
    for (const Job& j : fresh)
        CHECK(j.frame == f2);
    // Dropping a job of the current frame is refused; one not held is ignored (no credit back,
    // not counted).
    dropJobs({fresh[0]});
    for (;;) { // the freed credits may bring more jobs before the refusal
        auto r = client.next();
        REQUIRE(r);
        if (r->which() != Body::TILE_JOBS) {
            CHECK(r->which() == Body::REJECT);
            break;
        }
        for (auto j : r->envelope().getBody().getTileJobs().getJobs())
            client.jobs.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect())});
    }
    dropJobs({Job{f1, 9999, {}}});
    answerAll(client, fresh);
    for (size_t answered = fresh.size(); answered < 4; ++answered) // 64x64: four tiles of 32
        answer(client, takeJob(client));
    for (;;) {
        auto in = display.next();
        REQUIRE(in);
        if (in->which() == Body::FRAME_STATS) {
            CHECK(in->envelope().getBody().getFrameStats().getCancelledJobs() == old.size() - 1);
            break;
        }
    }
    const auto c = h.finish();
    CHECK(c.jobsCancelled == old.size() - 1);
    CHECK(c.lateTilesDropped == 1);
}

TEST_CASE("server: a silent client is declared dead and its tiles go to another") {
    Harness h(50); // 50 ms heartbeats: dead after 150 ms
    Peer display(h.ctx, h.displayEp), slow(h.ctx, h.clientsEp);
    hello(slow, "abc", 3);
    expectWelcome(slow, true);
    requestFrame(display, 1, 64, 32); // 2 tiles
    Job a = takeJob(slow), b = takeJob(slow);
    (void)a;
    (void)b;
    Peer good(h.ctx, h.clientsEp);
    hello(good, "abc", 3);
    expectWelcome(good, true);
    // The good client keeps heartbeating; the slow one never answers.
    std::vector<Job> got;
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (got.size() < 2 && std::chrono::steady_clock::now() < deadline) {
        OutgoingMessage hb;
        hb.body().initHeartbeat();
        good.send(hb);
        auto in = good.next(30);
        if (in && in->which() == Body::TILE_JOBS)
            for (auto j : in->envelope().getBody().getTileJobs().getJobs())
                got.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect())});
    }
    REQUIRE(got.size() == 2);
    for (auto& j : got)
        answer(good, j);
    bool stats = false;
    while (auto in = display.next(1000))
        if (in->which() == Body::FRAME_STATS) {
            stats = true;
            CHECK(in->envelope().getBody().getFrameStats().getRequeuedTiles() == 2);
            break;
        }
    CHECK(stats);
    auto c = h.finish();
    CHECK(c.tilesRequeued == 2);
}

TEST_CASE("server: mismatching model hash is refused with a reason") {
    Harness h;
    Peer a(h.ctx, h.clientsEp), b(h.ctx, h.clientsEp), c(h.ctx, h.clientsEp);
    hello(a, "aaaa", 1);
    expectWelcome(a, true);
    hello(b, "bbbb", 1);
    auto w = b.next();
    REQUIRE(w);
    REQUIRE(w->which() == Body::WELCOME);
    CHECK_FALSE(w->envelope().getBody().getWelcome().getAccepted());
    CHECK(std::string(w->envelope().getBody().getWelcome().getReason().cStr()).find("bbbb") !=
          std::string::npos);
    hello(c, "", 1); // no model and the server has none to serve
    expectWelcome(c, false);
}

TEST_CASE("server: hostile input is rejected and the next frame still completes") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 1);
    expectWelcome(client, true);
    std::vector<uint8_t> garbage(64);
    for (size_t i = 0; i < garbage.size(); ++i)
        garbage[i] = uint8_t(i * 37 + 11);
    auto expectReject = [](Peer& p) {
        auto r = p.next();
        REQUIRE(r);
        CHECK(r->which() == Body::REJECT);
    };
    for (Peer* p : {&display, &client}) {
        p->sendRaw(garbage.data(), garbage.size());
        expectReject(*p);
        p->sendRaw(garbage.data(), 13); // truncated
        expectReject(*p);
        std::vector<uint8_t> big(1 << 20, 0); // above both application limits
        p->sendRaw(big.data(), big.size());
        expectReject(*p);
        capnp::MallocMessageBuilder b; // wrong version
        auto root = b.initRoot<proto::Envelope>();
        root.setVersion(99);
        root.getBody().initHeartbeat();
        auto flat = capnp::messageToFlatArray(b);
        p->sendRaw(flat.asBytes().begin(), flat.asBytes().size());
        expectReject(*p);
    }
    uint64_t f = requestFrame(display, 1, 32, 32); // one tile
    Job j = takeJob(client);
    Job unknownFrame = j;
    unknownFrame.frame = f + 5;
    answer(client, unknownFrame);
    expectReject(client);
    Job badTile = j;
    badTile.tile = 999;
    answer(client, badTile);
    expectReject(client);
    answer(client, j, 5); // wrong pixel count: rejected and re-queued
    expectReject(client);
    Job again = takeJob(client);
    CHECK(again.tile == j.tile);
    // An out-of-range frame request is refused, not started.
    OutgoingMessage bad;
    auto r = bad.body().initFrameRequest();
    r.setRequestId(9);
    writeView(r.initView(), ViewSpec{});
    r.setWidth(100000);
    r.setHeight(10);
    display.send(bad);
    auto refused = display.next();
    REQUIRE(refused);
    CHECK(refused->which() == Body::FRAME_REJECTED);
    answer(client, again);
    bool complete = false;
    while (auto in = display.next(1000))
        if (in->which() == Body::FRAME_STATS) {
            complete = true;
            break;
        }
    CHECK(complete);
    auto c = h.finish();
    CHECK(c.rejected >= 12);
}

TEST_CASE("server: jobs for all free credits come in one message and a results batch counts tile "
          "by tile") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 3);
    expectWelcome(client, true);
    uint64_t f = requestFrame(display, 1, 128, 64); // 8 tiles
    std::vector<Job> first = takeJobMessage(client);
    REQUIRE(first.size() == 3); // three credits, one message
    CHECK(client.next(200) == nullptr);
    // One good result, one with a wrong pixel count, one good: the bad one alone is rejected
    // (and re-queued); the good ones reach the display.
    OutgoingMessage m;
    auto list = m.body().initTileResults().initResults(3);
    std::vector<std::vector<uint8_t>> px;
    for (unsigned i = 0; i < 3; ++i) {
        const Job& j = first[i];
        auto r = list[i];
        r.setFrameId(j.frame);
        r.setTileId(j.tile);
        writeRect(r.initRect(), j.rect);
        px.emplace_back(i == 1 ? 5 : size_t(3) * j.rect.width * j.rect.height, uint8_t(i));
        r.setPixels(kj::arrayPtr(px.back().data(), px.back().size()));
        r.setRenderMs(2.0);
    }
    client.send(m);
    std::vector<Job> next;
    bool rejected = false;
    while (next.size() < 3) { // the three freed credits come back as jobs (maybe in two messages)
        auto in = client.next();
        REQUIRE(in);
        if (in->which() == Body::REJECT) {
            rejected = true;
            continue;
        }
        REQUIRE(in->which() == Body::TILE_JOBS);
        for (auto j : in->envelope().getBody().getTileJobs().getJobs())
            next.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect())});
    }
    if (!rejected) {
        auto in = client.next();
        REQUIRE(in);
        rejected = in->which() == Body::REJECT;
    }
    CHECK(rejected);
    CHECK(std::any_of(next.begin(), next.end(),
                      [&](const Job& j) { return j.tile == first[1].tile; }));
    // More results in one message than the client holds tiles: the whole message is refused.
    std::vector<Job> four(next.begin(), next.end());
    four.push_back(next.front());
    answerAll(client, four);
    auto refusal = client.next();
    REQUIRE(refusal);
    REQUIRE(refusal->which() == Body::REJECT);
    CHECK(
        std::string(refusal->envelope().getBody().getReject().getReason().cStr()).find("holding") !=
        std::string::npos);
    // Now finish the frame properly, answering each batch as one message.
    answerAll(client, next);
    for (;;) {
        auto in = client.next(300);
        if (!in)
            break;
        if (in->which() != Body::TILE_JOBS)
            continue;
        std::vector<Job> jobs;
        for (auto j : in->envelope().getBody().getTileJobs().getJobs())
            jobs.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect())});
        answerAll(client, jobs);
    }
    std::vector<uint64_t> frames = tilesUntilStats(display);
    CHECK(frames.size() == 8);
    CHECK(std::all_of(frames.begin(), frames.end(), [&](uint64_t id) { return id == f; }));
    auto c = h.finish();
    CHECK(c.tilesCompleted == 8);
    CHECK(c.framesCompleted == 1);
}

TEST_CASE(
    "server: finished tiles wait at most the display hold, and never once the frame is done") {
    Harness h(1000, 150.0); // a long hold, so the test can see it
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 1);
    expectWelcome(client, true);
    requestFrame(display, 1, 64, 32); // 2 tiles
    auto t0 = std::chrono::steady_clock::now();
    answer(client, takeJob(client));
    Job second = takeJob(client);
    CHECK(display.next(50) == nullptr); // held: the hold has not passed
    auto held = display.next(1000);
    REQUIRE(held);
    REQUIRE(held->which() == Body::TILE_RESULTS);
    CHECK(held->envelope().getBody().getTileResults().getResults().size() == 1);
    CHECK(std::chrono::steady_clock::now() - t0 >= std::chrono::milliseconds(140));
    // The frame's last tile goes out with its stats at once, whatever the hold.
    answer(client, second);
    auto last = display.next(1000);
    REQUIRE(last);
    REQUIRE(last->which() == Body::TILE_RESULTS);
    auto stats = display.next(1000);
    REQUIRE(stats);
    CHECK(stats->which() == Body::FRAME_STATS);
}

TEST_CASE("server: the last tile of a frame is never held, however long the hold") {
    Harness h(1000, 60000.0); // a hold far longer than the waits below
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 1);
    expectWelcome(client, true);
    requestFrame(display, 1, 32, 32); // 1 tile: the first result is the frame's last
    answer(client, takeJob(client));
    auto last = display.next(10000);
    REQUIRE(last);
    CHECK(last->which() == Body::TILE_RESULTS);
    auto stats = display.next(10000);
    REQUIRE(stats);
    CHECK(stats->which() == Body::FRAME_STATS);
}

namespace {

void helloWithEncodings(Peer& c, const std::vector<TileEncoding>& encodings) {
    OutgoingMessage m;
    auto h = m.body().initClientHello();
    h.setThreads(1);
    h.setMaxInFlight(3);
    h.setModelHash("abc");
    h.setName("test");
    writeEncodings(h.initEncodings(unsigned(encodings.size())), encodings);
    c.send(m);
}

void displayHello(Peer& d, const std::vector<TileEncoding>& encodings) {
    OutgoingMessage m;
    auto h = m.body().initDisplayHello();
    h.setName("test-display");
    writeEncodings(h.initEncodings(unsigned(encodings.size())), encodings);
    d.send(m);
    auto info = d.next();
    REQUIRE(info);
    REQUIRE(info->which() == Body::SERVER_INFO);
}

// A tile with shading-like content: a gradient plus a flat background band.
std::vector<uint8_t> tilePixels(const TileRect& r, uint32_t seed) {
    std::vector<uint8_t> px(size_t(3) * r.width * r.height);
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x)
            for (int c = 0; c < 3; ++c)
                px[(size_t(y) * r.width + x) * 3 + c] =
                    y < r.height / 3 ? uint8_t(40) : uint8_t(seed + x * (c + 1) + y);
    return px;
}

struct JobWithEncoding {
    Job job;
    proto::PixelEncoding encoding;
};

std::vector<JobWithEncoding> takeJobsWithEncoding(Peer& c) {
    auto in = c.next();
    REQUIRE(in);
    REQUIRE(in->which() == Body::TILE_JOBS);
    std::vector<JobWithEncoding> jobs;
    for (auto j : in->envelope().getBody().getTileJobs().getJobs())
        jobs.push_back({{j.getFrameId(), j.getTileId(), readRect(j.getRect())}, j.getEncoding()});
    return jobs;
}

// Sends one tile with the given encoding and bytes.
void sendTile(Peer& c, const Job& j, TileEncoding encoding, const std::vector<uint8_t>& bytes) {
    TileResultsBuilder results;
    results.add(j.frame, j.tile, j.rect, encoding, bytes.data(), bytes.size(), 2.0);
    REQUIRE(sendMessage(c.s, results.take()));
}

} // namespace

TEST_CASE(
    "server: lz4 is negotiated from the hellos, checked, forwarded and counted in the stats") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    displayHello(display, {TileEncoding::Lz4, TileEncoding::Rgb8});
    helloWithEncodings(client, {TileEncoding::Lz4, TileEncoding::Rgb8});
    expectWelcome(client, true);
    requestFrame(display, 1, 64, 32); // two tiles
    std::map<uint32_t, std::vector<uint8_t>> sent;
    size_t encodedBytes = 0;
    for (int received = 0; received < 2;) {
        for (const JobWithEncoding& je : takeJobsWithEncoding(client)) {
            CHECK(je.encoding == proto::PixelEncoding::LZ4);
            sent[je.job.tile] = tilePixels(je.job.rect, je.job.tile);
            std::vector<uint8_t> packed;
            encodeTile(TileEncoding::Lz4, sent[je.job.tile].data(), je.job.rect.width,
                       je.job.rect.height, packed);
            encodedBytes += packed.size();
            sendTile(client, je.job, TileEncoding::Lz4, packed);
            ++received;
        }
    }
    size_t tiles = 0;
    for (;;) {
        auto in = display.next();
        REQUIRE(in);
        auto body = in->envelope().getBody();
        if (in->which() == Body::TILE_RESULTS) {
            for (auto t : body.getTileResults().getResults()) {
                REQUIRE(t.getEncoding() == proto::PixelEncoding::LZ4);
                TileRect r = readRect(t.getRect());
                std::vector<uint8_t> out;
                std::string problem;
                REQUIRE(decodeTile(TileEncoding::Lz4, t.getPixels().begin(), t.getPixels().size(),
                                   r.width, r.height, out, problem));
                CHECK(out == sent.at(t.getTileId()));
                ++tiles;
            }
        } else if (in->which() == Body::FRAME_STATS) {
            auto st = body.getFrameStats();
            CHECK(st.getPixelBytes() == 3u * 64 * 32);
            CHECK(st.getClientBytes() == encodedBytes);
            CHECK(st.getClientBytes() < st.getPixelBytes());
            CHECK(st.getWireBytes() > st.getClientBytes()); // pixels plus the envelopes
            break;
        }
    }
    CHECK(tiles == 2);
}

TEST_CASE("server: raw for clients that offer nothing else and for displays that ask for it") {
    SUBCASE("a client without encodings is asked for rgb8") {
        Harness h;
        Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
        displayHello(display, {TileEncoding::Lz4});
        hello(client, "abc", 1); // no encodings: an rgb8-only peer
        expectWelcome(client, true);
        requestFrame(display, 1, 32, 32);
        auto jobs = takeJobsWithEncoding(client);
        REQUIRE(jobs.size() == 1);
        CHECK(jobs[0].encoding == proto::PixelEncoding::RGB8);
    }
    SUBCASE("lz4 from a client is decoded for a display that takes rgb8 only") {
        Harness h;
        Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
        displayHello(display, {TileEncoding::Rgb8});
        helloWithEncodings(client, {TileEncoding::Lz4, TileEncoding::Rgb8});
        expectWelcome(client, true);
        requestFrame(display, 1, 32, 32);
        auto jobs = takeJobsWithEncoding(client);
        REQUIRE(jobs.size() == 1);
        CHECK(jobs[0].encoding == proto::PixelEncoding::RGB8);
        // A client may still send lz4 (e.g. jobs of an older frame): the display gets raw.
        std::vector<uint8_t> raw = tilePixels(jobs[0].job.rect, 7), packed;
        encodeTile(TileEncoding::Lz4, raw.data(), 32, 32, packed);
        sendTile(client, jobs[0].job, TileEncoding::Lz4, packed);
        bool seen = false;
        for (;;) {
            auto in = display.next();
            REQUIRE(in);
            if (in->which() == Body::TILE_RESULTS) {
                auto t = in->envelope().getBody().getTileResults().getResults()[0];
                CHECK(t.getEncoding() == proto::PixelEncoding::RGB8);
                auto px = t.getPixels();
                CHECK(std::vector<uint8_t>(px.begin(), px.end()) == raw);
                seen = true;
            } else if (in->which() == Body::FRAME_STATS) {
                break;
            }
        }
        CHECK(seen);
    }
}

TEST_CASE("server: an lz4 tile that does not decode to its rectangle is rejected and re-queued") {
    Harness h;
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    displayHello(display, {TileEncoding::Lz4, TileEncoding::Rgb8});
    helloWithEncodings(client, {TileEncoding::Lz4, TileEncoding::Rgb8});
    expectWelcome(client, true);
    requestFrame(display, 1, 32, 32); // one tile
    auto expectRejectThenJob = [&](const Job& j) {
        auto r = client.next();
        REQUIRE(r);
        CHECK(r->which() == Body::REJECT);
        auto again = takeJobsWithEncoding(client);
        REQUIRE(again.size() == 1);
        CHECK(again[0].job.tile == j.tile);
        return again[0].job;
    };
    Job j = takeJobsWithEncoding(client)[0].job;
    std::vector<uint8_t> raw = tilePixels(j.rect, 3), packed;
    SUBCASE("garbage") {
        std::vector<uint8_t> garbage(200);
        for (size_t i = 0; i < garbage.size(); ++i)
            garbage[i] = uint8_t(i * 91 + 5);
        sendTile(client, j, TileEncoding::Lz4, garbage);
    }
    SUBCASE("truncated stream") {
        encodeTile(TileEncoding::Lz4, raw.data(), 32, 32, packed);
        packed.resize(packed.size() / 2);
        sendTile(client, j, TileEncoding::Lz4, packed);
    }
    SUBCASE("a valid stream of another size") {
        encodeTile(TileEncoding::Lz4, raw.data(), 32, 31, packed); // 31 rows, not 32
        sendTile(client, j, TileEncoding::Lz4, packed);
    }
    SUBCASE("empty") {
        sendTile(client, j, TileEncoding::Lz4, {});
    }
    j = expectRejectThenJob(j);
    encodeTile(TileEncoding::Lz4, raw.data(), 32, 32, packed);
    sendTile(client, j, TileEncoding::Lz4, packed);
    bool complete = false;
    while (auto in = display.next(1000)) {
        if (in->which() == Body::TILE_RESULTS) {
            auto t = in->envelope().getBody().getTileResults().getResults()[0];
            std::vector<uint8_t> out;
            std::string problem;
            REQUIRE(decodeTile(TileEncoding::Lz4, t.getPixels().begin(), t.getPixels().size(), 32,
                               32, out, problem));
            CHECK(out == raw); // only the good copy ever reached the display
        }
        if (in->which() == Body::FRAME_STATS) {
            complete = true;
            break;
        }
    }
    CHECK(complete);
    CHECK(h.finish().tilesRequeued == 1);
}

TEST_CASE("server: a credit carries several tiles once the client's tiles prove quick") {
    Harness h; // 3 credits
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 3);
    expectWelcome(client, true);
    requestFrame(display, 1, 512, 512); // 256 tiles of 32x32
    std::vector<Job> jobs = takeJobMessage(client);
    CHECK(jobs.size() == 3);          // speed unknown: one tile per credit
    answerAll(client, jobs, 0, 0.05); // 0.05 ms a tile: 60 fit in 3 credits' 1 ms, cap 16 each
    jobs = takeJobMessage(client);
    CHECK(jobs.size() == 48);        // 3 credits x 16 tiles, in one message
    answerAll(client, jobs, 0, 0.4); // slower now: the client's average moves to 0.4 ms
    size_t last = 0;
    for (int i = 0; i < 20; ++i) {
        jobs = takeJobMessage(client);
        last = jobs.size();
        answerAll(client, jobs, 0, 0.4);
    }
    CHECK(last == 7);         // 3 ms of expected work in hand at 0.4 ms a tile
    answerAll(client, {}, 0); // an empty results message is refused, not a crash
    auto r = client.next();
    REQUIRE(r);
    CHECK(r->which() == Body::REJECT);
}

TEST_CASE("server: the next frame of the same size expects each tile to cost what it did") {
    Harness h; // 3 credits
    Peer display(h.ctx, h.displayEp), client(h.ctx, h.clientsEp);
    hello(client, "abc", 3);
    expectWelcome(client, true);
    // Frame 1: the 8 central tiles (ids 0-7, centre first) are slow, the rest quick, so the
    // client's average ends up quick.
    auto cost = [](const Job& j) { return j.tile < 8 ? 1.5 : 0.01; };
    auto answerByCost = [&](const std::vector<Job>& jobs) {
        std::vector<Job> slow, quick;
        for (const Job& j : jobs)
            (cost(j) > 1 ? slow : quick).push_back(j);
        if (!slow.empty())
            answerAll(client, slow, 0, 1.5);
        if (!quick.empty())
            answerAll(client, quick, 0, 0.01);
    };
    requestFrame(display, 1, 512, 512); // 256 tiles
    while (auto in = client.next(300)) {
        if (in->which() != Body::TILE_JOBS)
            continue;
        std::vector<Job> jobs;
        for (auto j : in->envelope().getBody().getTileJobs().getJobs())
            jobs.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect())});
        answerByCost(jobs);
    }
    tilesUntilStats(display);
    // Frame 2: the slow centre is expected slow again (one per credit, not 48 by the average),
    // and once it is done the quick tiles come 48 to a message.
    requestFrame(display, 2, 512, 512, 40);
    std::vector<Job> jobs = takeJobMessage(client);
    CHECK(jobs.size() == 3);
    size_t biggest = 0;
    for (int i = 0; i < 8 && !jobs.empty(); ++i) {
        answerByCost(jobs);
        jobs = takeJobMessage(client);
        biggest = std::max(biggest, jobs.size());
    }
    CHECK(biggest >= 40); // 48 but for a quick result that may come in its own message
}
