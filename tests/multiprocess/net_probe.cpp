// k10-net-probe: a hostile peer for the multi-process tests. It connects a DEALER to a K10
// endpoint, sends the kinds of bad message named on the command line and prints what came back,
// one line per kind ("KIND reject REASON", "KIND welcome ...", or "KIND no-reply").
// The lasting kinds play a hostile peer for --for SECONDS and then print what they saw: a liar
// (takes jobs, answers white tiles), a hoarder (takes jobs, heartbeats, never answers) and a
// second display (asks for frames all the time). --key/--server-key connect with CURVE.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "k10/net/curve_security.hpp"
#include "k10/net/messaging.hpp"
#include "k10/net/tile_codec.hpp"

using namespace k10;
using Body = proto::Envelope::Body;

namespace {

std::string awaitReply(zmq::socket_t& s, int timeoutMs) {
    auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (std::chrono::steady_clock::now() < deadline) {
        zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
        zmq::poll(&item, 1, std::chrono::milliseconds(20));
        while (auto r = receiveMessage(s, false)) {
            try {
                IncomingMessage in(r->body, DecodeLimits{size_t(32) << 20});
                auto body = in.envelope().getBody();
                if (body.which() == Body::HEARTBEAT || body.which() == Body::SERVER_INFO)
                    continue;
                if (body.which() == Body::REJECT)
                    return std::string("reject ") + body.getReject().getReason().cStr();
                if (body.which() == Body::WELCOME)
                    return std::string("welcome accepted=") +
                           (body.getWelcome().getAccepted() ? "1 " : "0 ") +
                           body.getWelcome().getReason().cStr();
                if (body.which() == Body::MODEL_CHUNK)
                    return "model-chunk " + std::to_string(body.getModelChunk().getData().size());
                if (body.which() == Body::FRAME_STARTED)
                    return "frame-started";
                if (body.which() == Body::FRAME_REJECTED)
                    return std::string("frame-rejected ") +
                           body.getFrameRejected().getReason().cStr();
                return std::string("other ") + bodyName(body.which());
            } catch (const DecodeError& e) {
                return std::string("undecodable-reply ") + e.what();
            }
        }
    }
    return "no-reply";
}

zmq::message_t envelopeWithVersion(uint32_t version) {
    capnp::MallocMessageBuilder b;
    auto root = b.initRoot<proto::Envelope>();
    root.setVersion(version);
    root.getBody().initHeartbeat();
    auto flat = capnp::messageToFlatArray(b);
    return zmq::message_t(flat.asBytes().begin(), flat.asBytes().size());
}

// A peer that stays: handles what arrives for `seconds`, heartbeating like a real one.
struct Lasting {
    uint64_t jobs = 0, answered = 0, started = 0, tiles = 0, rejected = 0, welcomes = 0;
    uint64_t lz4 = 0; // answers sent LZ4-encoded
    bool dropped = false;
    std::string lastReason;
};

Lasting runLasting(zmq::socket_t& s, const std::string& kind, const std::string& hash,
                   double seconds) {
    Lasting r;
    if (kind == "display") {
        OutgoingMessage m;
        m.body().initDisplayHello().setName("k10-net-probe second display");
        sendMessage(s, m.toZmq());
    } else {
        OutgoingMessage m;
        auto h = m.body().initClientHello();
        h.setModelHash(hash);
        h.setMaxInFlight(3);
        h.setThreads(1);
        h.setName("k10-net-probe " + kind);
        // Like a real client it offers lz4, so the liar answers in what each job asks for.
        writeEncodings(h.initEncodings(2), {TileEncoding::Lz4, TileEncoding::Rgb8});
        sendMessage(s, m.toZmq());
    }
    auto start = std::chrono::steady_clock::now(), nextBeat = start, nextRequest = start;
    uint64_t requestId = 1000;
    while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds)) {
        auto now = std::chrono::steady_clock::now();
        if (now >= nextBeat) {
            nextBeat = now + std::chrono::milliseconds(300);
            OutgoingMessage hb;
            hb.body().initHeartbeat().setSentUs(steadyMicros());
            sendMessage(s, hb.toZmq());
        }
        if (kind == "display" && now >= nextRequest) {
            nextRequest = now + std::chrono::milliseconds(100);
            OutgoingMessage m;
            auto q = m.body().initFrameRequest();
            q.setRequestId(requestId++);
            writeView(q.initView(), ViewSpec{});
            q.setLevel(0);
            q.setWidth(64);
            q.setHeight(64);
            sendMessage(s, m.toZmq());
        }
        zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
        zmq::poll(&item, 1, std::chrono::milliseconds(20));
        while (auto msg = receiveMessage(s, false)) {
            try {
                IncomingMessage in(msg->body, DecodeLimits{size_t(32) << 20});
                guardDecode([&] {
                    auto body = in.envelope().getBody();
                    switch (body.which()) {
                    case Body::WELCOME:
                        ++r.welcomes;
                        if (!body.getWelcome().getAccepted()) {
                            r.dropped = true;
                            r.lastReason = body.getWelcome().getReason();
                        }
                        break;
                    case Body::BYE:
                        r.dropped = true;
                        r.lastReason = body.getBye().getReason();
                        break;
                    case Body::FRAME_STARTED:
                        ++r.started;
                        break;
                    case Body::FRAME_REJECTED:
                        ++r.rejected;
                        r.lastReason = body.getFrameRejected().getReason();
                        break;
                    case Body::REJECT:
                        ++r.rejected;
                        r.lastReason = body.getReject().getReason();
                        break;
                    case Body::TILE_RESULTS:
                        r.tiles += body.getTileResults().getResults().size();
                        break;
                    case Body::TILE_JOBS: {
                        auto jobs = body.getTileJobs().getJobs();
                        r.jobs += jobs.size();
                        if (kind != "liar")
                            break; // the hoarder keeps them
                        OutgoingMessage out;
                        auto list = out.body().initTileResults().initResults(jobs.size());
                        for (unsigned i = 0; i < jobs.size(); ++i) {
                            TileRect rect = readRect(jobs[i].getRect());
                            if (rect.width <= 0 || rect.height <= 0 || rect.width > 512 ||
                                rect.height > 512)
                                continue;
                            TileEncoding encoding = fromProto(jobs[i].getEncoding());
                            std::vector<uint8_t> white(size_t(3) * rect.width * rect.height, 255),
                                encoded;
                            encodeTile(encoding, white.data(), rect.width, rect.height, encoded);
                            list[i].setFrameId(jobs[i].getFrameId());
                            list[i].setTileId(jobs[i].getTileId());
                            writeRect(list[i].initRect(), rect);
                            list[i].setEncoding(toProto(encoding));
                            list[i].setPixels(kj::arrayPtr(encoded.data(), encoded.size()));
                            list[i].setRenderMs(1.0);
                            r.lz4 += encoding == TileEncoding::Lz4;
                        }
                        sendMessage(s, out.toZmq());
                        r.answered += jobs.size();
                        break;
                    }
                    default:
                        break;
                    }
                    return 0;
                });
            } catch (const DecodeError&) {
            }
        }
        if (r.dropped && kind != "display")
            break;
    }
    return r;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr,
                     "usage: k10-net-probe ENDPOINT [--hash H] KIND...\n"
                     "kinds: garbage truncated oversized huge wrong-version multipart "
                     "hello hello-fetch unknown-frame bad-tile bad-frame-request bye display-hello "
                     "frame-request model-request\n"
                     "       hoard N (hello, N model requests, never read, hold 5 s)\n"
                     "       flood N (N garbage messages, never read)\n"
                     "lasting (--for S): liar hoarder display; options --hash H "
                     "--key K.key --server-key S.pub\n");
        return 2;
    }
    std::string endpoint = argv[1], hash = "probe", keyFile, serverKeyFile;
    double seconds = 5;
    int first = 2;
    while (first + 1 < argc && argv[first][0] == '-' && argv[first][1] == '-') {
        std::string flag = argv[first], value = argv[first + 1];
        if (flag == "--hash")
            hash = value;
        else if (flag == "--key")
            keyFile = value;
        else if (flag == "--server-key")
            serverKeyFile = value;
        else if (flag == "--for")
            seconds = std::atof(value.c_str());
        else
            break;
        first += 2;
    }
    CurvePeerKeys keys;
    try {
        keys = loadPeerKeys(keyFile, serverKeyFile);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "k10-net-probe: %s\n", e.what());
        return 2;
    }
    zmq::context_t ctx(1);
    auto connect = [&] {
        zmq::socket_t sock(ctx, zmq::socket_type::dealer);
        configureSocket(sock, false);
        if (keys.enabled())
            makeCurveClient(sock, keys);
        sock.connect(endpoint);
        return sock;
    };
    zmq::socket_t s = connect();
    for (int i = first; i < argc; ++i) {
        std::string kind = argv[i];
        std::vector<uint8_t> bytes;
        if (kind == "garbage") {
            bytes.resize(256);
            for (size_t k = 0; k < bytes.size(); ++k)
                bytes[k] = uint8_t(k * 131 + 7);
            sendMessage(s, zmq::message_t(bytes.data(), bytes.size()));
        } else if (kind == "truncated") {
            zmq::message_t good = envelopeWithVersion(proto::PROTOCOL_VERSION);
            sendMessage(s, zmq::message_t(good.data(), good.size() - 3));
        } else if (kind == "oversized") {
            bytes.assign(size_t(4) << 20, 0); // above the application limits, below ZMQ's
            sendMessage(s, zmq::message_t(bytes.data(), bytes.size()));
        } else if (kind == "huge") {
            // Above ZMQ_MAXMSGSIZE: libzmq drops the connection; the server never sees it.
            bytes.assign(size_t(kZmqMaxMessageBytes) + 1024, 0);
            sendMessage(s, zmq::message_t(bytes.data(), bytes.size()));
        } else if (kind == "wrong-version") {
            sendMessage(s, envelopeWithVersion(proto::PROTOCOL_VERSION + 41));
        } else if (kind == "multipart") {
            zmq::message_t a = envelopeWithVersion(proto::PROTOCOL_VERSION);
            s.send(a, zmq::send_flags::sndmore);
            zmq::message_t b = envelopeWithVersion(proto::PROTOCOL_VERSION);
            s.send(b, zmq::send_flags::none);
        } else if (kind == "hello" || kind == "hello-fetch") {
            // hello-fetch: a client without the model, which may then ask for it.
            OutgoingMessage m;
            auto h = m.body().initClientHello();
            h.setModelHash(kind == "hello" ? hash : "");
            h.setMaxInFlight(1);
            h.setName("k10-net-probe");
            sendMessage(s, m.toZmq());
        } else if (kind == "unknown-frame" || kind == "bad-tile") {
            OutgoingMessage m;
            auto r = m.body().initTileResults().initResults(1)[0];
            r.setFrameId(kind == "unknown-frame" ? 1u << 30 : 1);
            r.setTileId(kind == "bad-tile" ? 1u << 20 : 0);
            writeRect(r.initRect(), TileRect{-5, 0, 8, 8});
            std::vector<uint8_t> px(3 * 64, 0);
            r.setPixels(kj::arrayPtr(px.data(), px.size()));
            sendMessage(s, m.toZmq());
        } else if (kind == "bad-frame-request") {
            OutgoingMessage m;
            auto r = m.body().initFrameRequest();
            r.setRequestId(77);
            writeView(r.initView(), ViewSpec{});
            r.setLevel(9999);
            r.setWidth(64);
            r.setHeight(64);
            sendMessage(s, m.toZmq());
        } else if (kind == "hoard" || kind == "flood") {
            // A peer that asks and never reads: what it makes the server queue is what the
            // server must bound. The count follows the kind.
            const int n = i + 1 < argc ? std::atoi(argv[++i]) : 1000;
            if (kind == "hoard") {
                OutgoingMessage hello;
                auto h = hello.body().initClientHello();
                h.setModelHash("");
                h.setMaxInFlight(1);
                h.setName("k10-net-probe-hoarder");
                sendMessage(s, hello.toZmq());
            }
            for (int k = 0; k < n; ++k) {
                if (kind == "hoard") {
                    OutgoingMessage m;
                    auto r = m.body().initModelRequest();
                    r.setHash(hash);
                    r.setOffset(0);
                    sendMessage(s, m.toZmq());
                } else {
                    bytes.assign(64, uint8_t(k));
                    sendMessage(s, zmq::message_t(bytes.data(), bytes.size()));
                }
            }
            std::printf("%s %d sent\n", kind.c_str(), n);
            std::fflush(stdout);
            if (kind == "hoard")
                std::this_thread::sleep_for(std::chrono::seconds(5));
            continue;
        } else if (kind == "liar" || kind == "hoarder" || kind == "display") {
            Lasting r = runLasting(s, kind, hash, seconds);
            std::printf("%s welcomes=%llu jobs=%llu answered=%llu started=%llu tiles=%llu "
                        "rejected=%llu dropped=%d lz4=%llu reason=%s\n",
                        kind.c_str(), (unsigned long long)r.welcomes, (unsigned long long)r.jobs,
                        (unsigned long long)r.answered, (unsigned long long)r.started,
                        (unsigned long long)r.tiles, (unsigned long long)r.rejected, int(r.dropped),
                        (unsigned long long)r.lz4, r.lastReason.c_str());
            std::fflush(stdout);
            continue;
        } else if (kind == "display-hello") {
            OutgoingMessage m;
            m.body().initDisplayHello().setName("k10-net-probe");
            sendMessage(s, m.toZmq());
        } else if (kind == "frame-request") {
            OutgoingMessage m;
            auto r = m.body().initFrameRequest();
            r.setRequestId(78);
            writeView(r.initView(), ViewSpec{});
            r.setWidth(64);
            r.setHeight(64);
            sendMessage(s, m.toZmq());
        } else if (kind == "model-request") {
            OutgoingMessage m;
            auto r = m.body().initModelRequest();
            r.setHash(hash);
            r.setOffset(0);
            sendMessage(s, m.toZmq());
        } else if (kind == "bye") {
            OutgoingMessage m;
            m.body().initBye().setReason("probe done");
            sendMessage(s, m.toZmq());
            std::printf("bye sent\n");
            continue;
        } else {
            std::fprintf(stderr, "k10-net-probe: unknown kind %s\n", kind.c_str());
            return 2;
        }
        std::printf("%s %s\n", kind.c_str(), awaitReply(s, kind == "huge" ? 300 : 1500).c_str());
        std::fflush(stdout);
        if (kind == "huge") { // the connection is gone: start a fresh one for what follows
            s = connect();
        }
    }
    return 0;
}
