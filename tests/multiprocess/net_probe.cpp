// k10-net-probe: a hostile peer for the multi-process tests. It connects a DEALER to a K10
// endpoint, sends the kinds of bad message named on the command line and prints what came back,
// one line per kind ("KIND reject REASON", "KIND welcome ...", or "KIND no-reply").
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "k10/net/messaging.hpp"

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

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: k10-net-probe ENDPOINT [--hash H] KIND...\n"
                             "kinds: garbage truncated oversized huge wrong-version multipart "
                             "hello unknown-frame bad-tile bad-frame-request bye\n");
        return 2;
    }
    std::string endpoint = argv[1], hash = "probe";
    int first = 2;
    if (argc > 3 && std::strcmp(argv[2], "--hash") == 0) {
        hash = argv[3];
        first = 4;
    }
    zmq::context_t ctx(1);
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    configureSocket(s, false);
    s.connect(endpoint);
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
        } else if (kind == "hello") {
            OutgoingMessage m;
            auto h = m.body().initClientHello();
            h.setModelHash(hash);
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
            s = zmq::socket_t(ctx, zmq::socket_type::dealer);
            configureSocket(s, false);
            s.connect(endpoint);
        }
    }
    return 0;
}
