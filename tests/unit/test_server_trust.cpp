// The image server's trust rules, in-process against scripted peers: one display owns the frame
// stream, a job past its deadline goes to another client while the hoarder's credits shrink, and
// spot checks catch a client whose pixels disagree with the others'.
#include <doctest/doctest.h>

#include <atomic>
#include <map>
#include <set>
#include <thread>

#include "k10/net/messaging.hpp"
#include "k10/net/tile_codec.hpp"
#include "k10/net/tile_results.hpp"
#include "k10/server/image_server.hpp"

using namespace k10;
using Body = proto::Envelope::Body;

namespace {

struct Server {
    zmq::context_t ctx{1};
    std::atomic<bool> stop{false};
    std::unique_ptr<ImageServer> server;
    std::thread thread;
    std::string clientsEp, displayEp;
    explicit Server(const ImageServerOptions& base) {
        static int n = 0;
        ++n;
        ImageServerOptions o = base;
        clientsEp = o.clientsEndpoint = "inproc://trust-clients" + std::to_string(n);
        displayEp = o.displayEndpoint = "inproc://trust-display" + std::to_string(n);
        o.tileSize = 32;
        server = std::make_unique<ImageServer>(ctx, o);
        thread = std::thread([this] { server->run(stop); });
    }
    ImageServerCounters finish() {
        stop = true;
        thread.join();
        return server->counters();
    }
    ~Server() {
        if (thread.joinable())
            finish();
    }
};

struct Peer {
    zmq::socket_t s;
    Peer(zmq::context_t& ctx, const std::string& ep) : s(ctx, zmq::socket_type::dealer) {
        configureSocket(s, false);
        s.connect(ep);
    }
    void send(OutgoingMessage& m) { REQUIRE(sendMessage(s, m.toZmq())); }
    void heartbeat() {
        OutgoingMessage hb;
        hb.body().initHeartbeat();
        send(hb);
    }
    // The next message other than a heartbeat, or nullptr after timeoutMs.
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

struct Job {
    uint64_t frame;
    uint32_t tile;
    TileRect rect;
    TileEncoding encoding = TileEncoding::Rgb8;
};

// offered: the encodings the scripted client says it can produce (empty: rgb8 only).
void join(Peer& c, uint32_t credits, const std::vector<TileEncoding>& offered = {}) {
    OutgoingMessage m;
    auto h = m.body().initClientHello();
    h.setThreads(1);
    h.setMaxInFlight(credits);
    h.setModelHash("abc");
    h.setName("scripted");
    if (!offered.empty())
        writeEncodings(h.initEncodings(unsigned(offered.size())), offered);
    c.send(m);
    auto w = c.next();
    REQUIRE(w);
    REQUIRE(w->which() == Body::WELCOME);
    REQUIRE(w->envelope().getBody().getWelcome().getAccepted());
}

void request(Peer& d, uint64_t id, int w, int h, uint32_t level = 0) {
    OutgoingMessage m;
    auto r = m.body().initFrameRequest();
    r.setRequestId(id);
    writeView(r.initView(), ViewSpec{30, 20, 3});
    r.setWidth(uint32_t(w));
    r.setHeight(uint32_t(h));
    r.setLevel(level);
    d.send(m);
}

std::vector<Job> jobsIn(const IncomingMessage& in) {
    std::vector<Job> jobs;
    for (auto j : in.envelope().getBody().getTileJobs().getJobs())
        jobs.push_back(
            {j.getFrameId(), j.getTileId(), readRect(j.getRect()), fromProto(j.getEncoding())});
    return jobs;
}

// Answers jobs with pixels that are a function of the tile (what an honest renderer gives),
// or with `lie` in every byte, in the encoding each job asks for.
void answer(Peer& c, const std::vector<Job>& jobs, int lie = -1) {
    std::vector<std::vector<uint8_t>> px;
    px.reserve(jobs.size()); // the builder points into them until take()
    TileResultsBuilder results;
    for (const Job& j : jobs) {
        std::vector<uint8_t> rgb(size_t(3) * j.rect.width * j.rect.height,
                                 uint8_t(lie >= 0 ? lie : int(j.tile) * 7 + 1));
        rgb.back() = uint8_t(rgb.back() + j.tile % 3); // not all alike: encodings differ
        px.emplace_back();
        encodeTile(j.encoding, rgb.data(), j.rect.width, j.rect.height, px.back());
        results.add(j.frame, j.tile, j.rect, j.encoding, px.back().data(), px.back().size(), 1.0);
    }
    REQUIRE(sendMessage(c.s, results.take()));
}

} // namespace

TEST_CASE("server: a second display is refused and a rejected request changes nothing") {
    ImageServerOptions o;
    o.jobDeadlineMs = 600000;
    Server srv(o);
    Peer display(srv.ctx, srv.displayEp), other(srv.ctx, srv.displayEp),
        client(srv.ctx, srv.clientsEp);
    join(client, 3);
    request(display, 1, 64, 32); // 2 tiles
    auto st = display.next();
    REQUIRE(st);
    REQUIRE(st->which() == Body::FRAME_STARTED);
    auto first = client.next();
    REQUIRE(first);
    REQUIRE(first->which() == Body::TILE_JOBS);
    std::vector<Job> jobs = jobsIn(*first);
    // The other display: a request out of range, a valid one, then a Bye.
    request(other, 7, 64, 32, 9999);
    auto r1 = other.next();
    REQUIRE(r1);
    CHECK(r1->which() == Body::FRAME_REJECTED);
    request(other, 8, 64, 32);
    auto r2 = other.next();
    REQUIRE(r2);
    REQUIRE(r2->which() == Body::FRAME_REJECTED);
    CHECK(std::string(r2->envelope().getBody().getFrameRejected().getReason().cStr()) ==
          "another display owns the frame stream");
    OutgoingMessage bye;
    bye.body().initBye().setReason("go away");
    other.send(bye);
    CHECK(client.next(200) == nullptr); // no new frame was started for it
    // The real frame is still alive: its tiles reach the real display, then its stats.
    answer(client, jobs);
    int tiles = 0;
    bool stats = false;
    while (auto in = display.next(1000)) {
        if (in->which() == Body::TILE_RESULTS)
            tiles += int(in->envelope().getBody().getTileResults().getResults().size());
        if (in->which() == Body::FRAME_STATS) {
            stats = true;
            break;
        }
    }
    CHECK(tiles == 2);
    CHECK(stats);
    CHECK(other.next(200) == nullptr); // and nothing of it went to the other display
    auto c = srv.finish();
    CHECK(c.displaysRefused >= 1);
}

TEST_CASE("server: a job past its deadline goes to another client and the hoarder's credits "
          "shrink") {
    ImageServerOptions o;
    o.jobDeadlineMs = 100;
    o.spotCheckShare = 0;
    o.probationTiles = 0;
    Server srv(o);
    Peer display(srv.ctx, srv.displayEp), hoarder(srv.ctx, srv.clientsEp);
    join(hoarder, 2);
    request(display, 1, 64, 32); // 2 tiles, both to the hoarder
    REQUIRE(display.next()->which() == Body::FRAME_STARTED);
    auto held = hoarder.next();
    REQUIRE(held);
    REQUIRE(held->which() == Body::TILE_JOBS);
    CHECK(jobsIn(*held).size() == 2);
    Peer honest(srv.ctx, srv.clientsEp);
    join(honest, 3);
    // The honest client gets both tiles once their deadline passes, though the hoarder keeps
    // heartbeating.
    std::vector<Job> got;
    auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (got.size() < 2 && std::chrono::steady_clock::now() < until) {
        hoarder.heartbeat();
        honest.heartbeat();
        auto in = honest.next(30);
        if (in && in->which() == Body::TILE_JOBS)
            for (const Job& j : jobsIn(*in))
                got.push_back(j);
    }
    REQUIRE(got.size() == 2);
    answer(honest, got);
    bool stats = false;
    while (auto in = display.next(1000))
        if (in->which() == Body::FRAME_STATS) {
            stats = true;
            CHECK(in->envelope().getBody().getFrameStats().getJobsExpired() == 2);
            break;
        }
    CHECK(stats);
    // Halved from 2 to 1, so a new frame gives the hoarder at most one job.
    request(display, 2, 128, 128);
    size_t hoarded = 0;
    until = std::chrono::steady_clock::now() + std::chrono::milliseconds(60);
    while (std::chrono::steady_clock::now() < until)
        if (auto in = hoarder.next(10); in && in->which() == Body::TILE_JOBS)
            hoarded += jobsIn(*in).size();
    CHECK(hoarded <= 1);
    auto c = srv.finish();
    CHECK(c.jobsExpired >= 2);
}

TEST_CASE("server: spot checks catch the client whose pixels disagree, and only agreed pixels "
          "reach the display") {
    ImageServerOptions o;
    o.jobDeadlineMs = 600000;
    o.spotCheckShare = 1; // every tile rendered twice
    o.probationTiles = 0;
    Server srv(o);
    Peer display(srv.ctx, srv.displayEp);
    Peer a(srv.ctx, srv.clientsEp), b(srv.ctx, srv.clientsEp), liar(srv.ctx, srv.clientsEp);
    join(a, 3);
    join(b, 3);
    join(liar, 3);
    request(display, 1, 64, 64); // 4 tiles, 8 copies
    REQUIRE(display.next()->which() == Body::FRAME_STARTED);
    std::map<uint32_t, std::vector<uint8_t>> shown;
    bool stats = false, liarDropped = false;
    uint64_t liars = 0;
    auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!stats && std::chrono::steady_clock::now() < until) {
        for (Peer* p : {&a, &b, &liar}) {
            auto in = p->next(5);
            if (!in)
                continue;
            if (in->which() == Body::TILE_JOBS)
                answer(*p, jobsIn(*in), p == &liar ? 255 : -1);
            if (p == &liar && in->which() == Body::BYE)
                liarDropped = true;
        }
        while (auto in = display.next(1)) {
            if (in->which() == Body::TILE_RESULTS)
                for (auto t : in->envelope().getBody().getTileResults().getResults())
                    shown[t.getTileId()] =
                        std::vector<uint8_t>(t.getPixels().begin(), t.getPixels().end());
            if (in->which() == Body::FRAME_STATS) {
                stats = true;
                liars = in->envelope().getBody().getFrameStats().getLiarsDropped();
            }
        }
    }
    REQUIRE(stats);
    CHECK(shown.size() == 4);
    for (const auto& [tile, px] : shown)
        CHECK(px[0] == uint8_t(int(tile) * 7 + 1)); // never the liar's bytes
    CHECK(liarDropped);
    CHECK(liars == 1);
    auto c = srv.finish();
    CHECK(c.liarsDropped == 1);
    CHECK(c.tilesChecked == 4);
}

TEST_CASE("server: once a liar is caught, its unchecked tiles of the frame are rendered again") {
    ImageServerOptions o;
    o.jobDeadlineMs = 600000;
    o.spotCheckShare = 0.3; // some tiles checked, most not
    o.probationTiles = 0;
    Server srv(o);
    Peer display(srv.ctx, srv.displayEp);
    Peer a(srv.ctx, srv.clientsEp), b(srv.ctx, srv.clientsEp), liar(srv.ctx, srv.clientsEp);
    join(a, 3);
    join(b, 3);
    join(liar, 3);
    request(display, 1, 256, 256); // 64 tiles
    REQUIRE(display.next()->which() == Body::FRAME_STARTED);
    std::map<uint32_t, uint8_t> last; // the last bytes the display got for each tile
    bool stats = false;
    uint64_t liars = 0;
    auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!stats && std::chrono::steady_clock::now() < until) {
        for (Peer* p : {&a, &b, &liar}) {
            auto in = p->next(2);
            if (in && in->which() == Body::TILE_JOBS)
                answer(*p, jobsIn(*in), p == &liar ? 255 : -1);
        }
        while (auto in = display.next(1)) {
            if (in->which() == Body::TILE_RESULTS)
                for (auto t : in->envelope().getBody().getTileResults().getResults())
                    last[t.getTileId()] = t.getPixels()[0];
            if (in->which() == Body::FRAME_STATS) {
                stats = true;
                liars = in->envelope().getBody().getFrameStats().getLiarsDropped();
            }
        }
    }
    REQUIRE(stats);
    REQUIRE(liars == 1); // at 0.3 of 64 tiles the liar meets a check in this frame
    CHECK(last.size() == 64);
    for (const auto& [tile, byte] : last)
        CHECK(byte == uint8_t(int(tile) * 7 + 1)); // what stays on screen is never the liar's
    auto c = srv.finish();
    CHECK(c.tilesRedone >= 1);
}

TEST_CASE("server: spot checks compare pixels, so an LZ4 client and a raw one agree and an LZ4 "
          "liar is still caught") {
    ImageServerOptions o;
    o.jobDeadlineMs = 600000;
    o.spotCheckShare = 1; // every tile rendered twice
    o.probationTiles = 0;
    Server srv(o);
    Peer display(srv.ctx, srv.displayEp);
    {
        OutgoingMessage h; // the display takes lz4 (and rgb8)
        auto dh = h.body().initDisplayHello();
        dh.setName("scripted-display");
        writeEncodings(dh.initEncodings(2), {TileEncoding::Lz4, TileEncoding::Rgb8});
        display.send(h);
        auto info = display.next();
        REQUIRE(info);
        REQUIRE(info->which() == Body::SERVER_INFO);
    }
    Peer lz4(srv.ctx, srv.clientsEp), raw(srv.ctx, srv.clientsEp);
    join(lz4, 3, {TileEncoding::Lz4, TileEncoding::Rgb8});
    join(raw, 3); // offers rgb8 only
    auto runFrame = [&](uint64_t id, Peer* liar, std::set<TileEncoding>& asked) {
        request(display, id, 64, 64); // 4 tiles, 8 copies
        auto started = display.next();
        REQUIRE(started);
        REQUIRE(started->which() == Body::FRAME_STARTED);
        std::map<uint32_t, std::vector<uint8_t>> shown;
        uint64_t liars = ~uint64_t(0);
        auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (liars == ~uint64_t(0) && std::chrono::steady_clock::now() < until) {
            for (Peer* p : {&lz4, &raw, liar}) {
                if (!p)
                    continue;
                auto in = p->next(5);
                if (!in || in->which() != Body::TILE_JOBS)
                    continue;
                std::vector<Job> jobs = jobsIn(*in);
                for (const Job& j : jobs)
                    asked.insert(j.encoding);
                answer(*p, jobs, p == liar ? 255 : -1);
            }
            while (auto in = display.next(1)) {
                if (in->which() == Body::TILE_RESULTS)
                    for (auto t : in->envelope().getBody().getTileResults().getResults()) {
                        TileRect r = readRect(t.getRect());
                        std::vector<uint8_t> rgb;
                        std::string problem;
                        REQUIRE(decodeTile(fromProto(t.getEncoding()), t.getPixels().begin(),
                                           t.getPixels().size(), r.width, r.height, rgb, problem));
                        shown[t.getTileId()] = rgb;
                    }
                if (in->which() == Body::FRAME_STATS)
                    liars = in->envelope().getBody().getFrameStats().getLiarsDropped();
            }
        }
        CHECK(shown.size() == 4);
        for (const auto& [tile, px] : shown) {
            CHECK(px[0] == uint8_t(int(tile) * 7 + 1)); // never the liar's pixels
            CHECK(px.back() == uint8_t(int(tile) * 7 + 1 + int(tile) % 3));
        }
        return liars;
    };
    std::set<TileEncoding> asked;
    CHECK(runFrame(1, nullptr, asked) == 0); // honest clients agree whatever their encoding
    CHECK(asked.count(TileEncoding::Lz4) == 1);
    CHECK(asked.count(TileEncoding::Rgb8) == 1);
    Peer liar(srv.ctx, srv.clientsEp);
    join(liar, 3, {TileEncoding::Lz4, TileEncoding::Rgb8});
    CHECK(runFrame(2, &liar, asked) == 1);
    auto c = srv.finish();
    CHECK(c.liarsDropped == 1);
    CHECK(c.tilesChecked >= 8);
}
