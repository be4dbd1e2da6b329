// The wire format (proto/messages.capnp via k10/message_codec.hpp): round trips, and every kind
// of hostile input becomes a DecodeError rather than a crash.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <thread>
#include <unistd.h>

#include "k10/net/message_codec.hpp"
#include "k10/net/messaging.hpp"
#include "k10/server/tile_plan.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {
zmq::message_t sampleJob() {
    OutgoingMessage m;
    auto job = m.body().initTileJobs().initJobs(1)[0];
    job.setFrameId(42);
    job.setTileId(7);
    writeView(job.initView(), ViewSpec{12.5, -30, 2.5});
    job.setLevel(3);
    job.setMode(toProto(RenderMode::Union));
    job.setWidth(640);
    job.setHeight(480);
    writeRect(job.initRect(), TileRect{64, 32, 32, 16});
    return m.toZmq();
}
} // namespace

TEST_CASE("a tile job survives the round trip with every field") {
    zmq::message_t z = sampleJob();
    IncomingMessage in(z);
    REQUIRE(in.which() == proto::Envelope::Body::TILE_JOBS);
    REQUIRE(in.envelope().getBody().getTileJobs().getJobs().size() == 1);
    auto job = in.envelope().getBody().getTileJobs().getJobs()[0];
    CHECK(job.getFrameId() == 42);
    CHECK(job.getTileId() == 7);
    ViewSpec v = readView(job.getView());
    CHECK(v.azimuthDeg == 12.5);
    CHECK(v.elevationDeg == -30);
    CHECK(v.distance == 2.5);
    CHECK(fromProto(job.getMode()) == RenderMode::Union);
    TileRect r = readRect(job.getRect());
    CHECK(r.x0 == 64);
    CHECK(r.y0 == 32);
    CHECK(r.width == 32);
    CHECK(r.height == 16);
    CHECK(in.envelope().getVersion() == proto::PROTOCOL_VERSION);
}

TEST_CASE("a message taken over from ZeroMQ stays readable, aligned or not") {
    zmq::message_t good = sampleJob();
    // ZeroMQ hands out receive buffers at any offset: put the bytes at an odd address.
    std::vector<uint8_t> storage(good.size() + 1);
    std::memcpy(storage.data() + 1, good.data(), good.size());
    zmq::message_t odd(storage.data() + 1, good.size(), nullptr, nullptr); // not owned, not copied
    zmq::message_t aligned = sampleJob();
    IncomingMessage fromOdd(std::move(odd)), fromAligned(std::move(aligned));
    std::fill(storage.begin(), storage.end(), uint8_t(0xff)); // the caller's buffer is reused
    for (const IncomingMessage* in : {&fromOdd, &fromAligned}) {
        REQUIRE(in->which() == proto::Envelope::Body::TILE_JOBS);
        auto job = in->envelope().getBody().getTileJobs().getJobs()[0];
        CHECK(job.getFrameId() == 42);
        CHECK(readRect(job.getRect()).x0 == 64);
    }
}

TEST_CASE("empty and unaligned and truncated and oversized messages are rejected") {
    zmq::message_t z = sampleJob();
    CHECK_THROWS_AS(IncomingMessage(z.data(), 0, {}), DecodeError);
    CHECK_THROWS_AS(IncomingMessage(z.data(), 7, {}), DecodeError);
    // Whole words but cut short: the segment table promises more than is there.
    CHECK_THROWS_AS(IncomingMessage(z.data(), z.size() - 8, {}), DecodeError);
    CHECK_THROWS_AS(IncomingMessage(z.data(), 8, {}), DecodeError);
    DecodeLimits small;
    small.maxBytes = 64;
    std::vector<uint8_t> big(4096, 0);
    CHECK_THROWS_WITH_AS(IncomingMessage(big.data(), big.size(), small),
                         doctest::Contains("oversized"), DecodeError);
}

TEST_CASE("a wrong protocol version is rejected") {
    capnp::MallocMessageBuilder b;
    auto root = b.initRoot<proto::Envelope>();
    root.setVersion(proto::PROTOCOL_VERSION + 1);
    root.getBody().initHeartbeat();
    auto flat = capnp::messageToFlatArray(b);
    auto bytes = flat.asBytes();
    CHECK_THROWS_WITH_AS(IncomingMessage(bytes.begin(), bytes.size(), {}),
                         doctest::Contains("version"), DecodeError);
}

TEST_CASE("random garbage never escapes as anything but DecodeError") {
    std::mt19937 rng(1234);
    zmq::message_t good = sampleJob();
    int decoded = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        std::vector<uint8_t> bytes(static_cast<const uint8_t*>(good.data()),
                                   static_cast<const uint8_t*>(good.data()) + good.size());
        if (trial % 2) {
            for (auto& b : bytes)
                b = uint8_t(rng());
        } else {
            for (int k = 0; k < 4; ++k)
                bytes[rng() % bytes.size()] = uint8_t(rng()); // flip bytes
        }
        try {
            IncomingMessage in(bytes.data(), bytes.size(), {});
            // Reading every field of whatever it claims to be must be guarded too.
            guardDecode([&] {
                auto body = in.envelope().getBody();
                if (body.which() == proto::Envelope::Body::TILE_JOBS) {
                    for (auto j : body.getTileJobs().getJobs()) {
                        (void)readView(j.getView());
                        (void)readRect(j.getRect());
                        (void)fromProto(j.getMode());
                    }
                }
                return 0;
            });
            ++decoded;
        } catch (const DecodeError&) {
        }
    }
    CHECK(decoded < 2000); // some flips must have been caught
}

TEST_CASE("views with non-finite or out-of-range values are refused") {
    OutgoingMessage m;
    auto v = m.body().initFrameRequest().initView();
    writeView(v, ViewSpec{0, 0, 3});
    CHECK_NOTHROW(readView(v.asReader()));
    v.setDistance(std::nan(""));
    CHECK_THROWS_AS(readView(v.asReader()), DecodeError);
    v.setDistance(-1);
    CHECK_THROWS_AS(readView(v.asReader()), DecodeError);
    v.setDistance(3);
    v.setElevationDeg(90);
    CHECK_THROWS_AS(readView(v.asReader()), DecodeError);
    CHECK_THROWS_AS(fromProto(proto::RenderMode(77)), DecodeError);
}

TEST_CASE("only local endpoints are accepted") {
    CHECK_NOTHROW(checkLocalEndpoint("tcp://127.0.0.1:5555", "--server"));
    CHECK_NOTHROW(checkLocalEndpoint("tcp://localhost:5555", "--server"));
    CHECK_NOTHROW(checkLocalEndpoint("ipc:///tmp/k10.sock", "--server"));
    CHECK_NOTHROW(checkLocalEndpoint("inproc://k10", "--server"));
    CHECK_THROWS_AS(checkLocalEndpoint("tcp://0.0.0.0:5555", "--server"), InputError);
    CHECK_THROWS_AS(checkLocalEndpoint("tcp://10.1.2.3:5555", "--server"), InputError);
    CHECK_THROWS_AS(checkLocalEndpoint("tcp://127.0.0.1:55x", "--server"), InputError);
    CHECK_THROWS_AS(checkLocalEndpoint("ipc://", "--server"), InputError);
}

TEST_CASE("tiles cover the frame exactly once and centre first") {
    for (auto [w, h, t] : {std::tuple{256, 256, 32}, {100, 70, 32}, {513, 17, 64}, {5, 5, 64}}) {
        auto tiles = planTiles(w, h, t);
        std::vector<int> cover(size_t(w) * h, 0);
        for (const TileRect& r : tiles) {
            CHECK(r.width >= 1);
            CHECK(r.width <= t);
            CHECK(r.height <= t);
            for (int y = r.y0; y < r.y0 + r.height; ++y)
                for (int x = r.x0; x < r.x0 + r.width; ++x)
                    cover[size_t(y) * w + x]++;
        }
        CHECK(std::all_of(cover.begin(), cover.end(), [](int c) { return c == 1; }));
        double prev = -1;
        for (const TileRect& r : tiles) {
            double d = std::hypot(r.x0 + r.width / 2.0 - w / 2.0, r.y0 + r.height / 2.0 - h / 2.0);
            CHECK(d >= prev - 1e-9);
            prev = d;
        }
    }
    auto tiles = planTiles(256, 256, 32); // the four central tiles come first
    std::set<std::pair<int, int>> first;
    for (int i = 0; i < 4; ++i)
        first.insert({tiles[i].x0, tiles[i].y0});
    CHECK(first == std::set<std::pair<int, int>>{{96, 96}, {128, 96}, {96, 128}, {128, 128}});
}

TEST_CASE("socket waiter sleeps only on drained sockets and wakes on a message") {
    using Ms = std::chrono::milliseconds;
    auto since = [](std::chrono::steady_clock::time_point t) {
        return std::chrono::duration_cast<Ms>(std::chrono::steady_clock::now() - t).count();
    };
    zmq::context_t ctx(1);
    std::string ep = "ipc:///tmp/k10-waiter-test-" + std::to_string(::getpid()) + ".sock";
    zmq::socket_t server(ctx, zmq::socket_type::router), peer(ctx, zmq::socket_type::dealer);
    configureSocket(server, true);
    configureSocket(peer, false);
    server.bind(ep);
    peer.connect(ep);
    SocketWaiter waiter;
    REQUIRE(waiter.add(server, true) == 0);
    // Not drained yet: wait must not sleep. (Timeouts here are far beyond any load, so the
    // checks only tell a wait that returned from one that slept its whole timeout.)
    auto t0 = std::chrono::steady_clock::now();
    waiter.wait(60000);
    CHECK(since(t0) < 30000);
    CHECK(waiter.shouldRead(0));
    CHECK_FALSE(waiter.receive(0).has_value());
    CHECK(waiter.allSettled());
    CHECK_FALSE(waiter.shouldRead(0));
    // Drained and idle: it sleeps for the timeout. (The descriptor also fires for ZeroMQ's own
    // commands, such as the connection being attached, so a few early wake-ups are allowed.)
    bool slept = false;
    for (int i = 0; i < 20 && !slept; ++i) {
        while (waiter.receive(0)) {
        }
        t0 = std::chrono::steady_clock::now();
        waiter.wait(60);
        slept = since(t0) >= 50;
    }
    CHECK(slept);
    // A message from another thread wakes it long before the timeout, and can be read.
    std::thread sender([&] {
        std::this_thread::sleep_for(Ms(50));
        sendMessage(peer, zmq::message_t(std::string("hello!!!")));
    });
    t0 = std::chrono::steady_clock::now();
    waiter.wait(60000);
    sender.join();
    CHECK(since(t0) < 30000);
    REQUIRE(waiter.shouldRead(0));
    std::optional<Received> got;
    for (int i = 0; i < 100 && !got; ++i) { // the descriptor may fire before the message lands
        got = waiter.receive(0);
        if (!got)
            waiter.wait(20);
    }
    REQUIRE(got.has_value());
    CHECK(got->body.to_string() == "hello!!!");
    CHECK_FALSE(waiter.allSettled()); // a message came: more may follow
    CHECK_FALSE(waiter.receive(0).has_value());
    // A send makes the socket unsettled again: no sleeping until it is drained.
    CHECK(sendMessage(server, got->peer, zmq::message_t(std::string("reply..."))));
    waiter.touched(0);
    t0 = std::chrono::steady_clock::now();
    waiter.wait(60000);
    CHECK(since(t0) < 30000);
}

TEST_CASE("outgoing messages decode the same whether they fit their first segment or spill over") {
    std::vector<uint8_t> px(3 * 32 * 32);
    for (size_t i = 0; i < px.size(); ++i)
        px[i] = uint8_t(i * 7);
    for (unsigned firstWords : {4u, 1024u}) { // 4: more segments (copied); 1024: one, handed over
        OutgoingMessage m(firstWords);
        auto r = m.body().initTileResults().initResults(2);
        for (unsigned i = 0; i < 2; ++i) {
            r[i].setTileId(i + 5);
            r[i].setPixels(kj::arrayPtr(px.data(), px.size()));
        }
        zmq::message_t z = m.toZmq();
        IncomingMessage in(std::move(z));
        REQUIRE(in.which() == proto::Envelope::Body::TILE_RESULTS);
        auto got = in.envelope().getBody().getTileResults().getResults();
        REQUIRE(got.size() == 2);
        CHECK(got[1].getTileId() == 6);
        auto data = got[1].getPixels();
        REQUIRE(data.size() == px.size());
        CHECK(std::equal(data.begin(), data.end(), px.begin()));
    }
}
