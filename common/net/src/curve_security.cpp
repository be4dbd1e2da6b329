#include "k10/net/curve_security.hpp"

#include <array>
#include <chrono>
#include <cstring>
#include <spdlog/spdlog.h>
#include <vector>
#include <zmq.h>

#include "k10/util/input_error.hpp"

namespace k10 {

CurvePeerKeys loadPeerKeys(const std::string& keyFile, const std::string& serverKeyFile) {
    CurvePeerKeys k;
    if (keyFile.empty() && serverKeyFile.empty())
        return k;
    if (keyFile.empty())
        throw InputError("--key", "--server-key needs this process's own key pair too");
    if (serverKeyFile.empty())
        throw InputError("--server-key", "--key needs the server's public key too");
    if (!curveAvailable())
        throw InputError("--key", "this libzmq was built without CURVE");
    k.own = readCurveKeyPair(keyFile);
    k.serverPublic = readCurvePublicKey(serverKeyFile);
    return k;
}

void makeCurveServer(zmq::socket_t& socket, const CurveKeyPair& server, const char* zapDomain) {
    socket.set(zmq::sockopt::curve_server, 1);
    socket.set(zmq::sockopt::curve_secretkey, server.secretKey);
    socket.set(zmq::sockopt::zap_domain, zapDomain);
}

void makeCurveClient(zmq::socket_t& socket, const CurvePeerKeys& keys) {
    socket.set(zmq::sockopt::curve_serverkey, keys.serverPublic);
    socket.set(zmq::sockopt::curve_publickey, keys.own.publicKey);
    socket.set(zmq::sockopt::curve_secretkey, keys.own.secretKey);
}

KeyRefusalWatch::KeyRefusalWatch(zmq::context_t& context, zmq::socket_t& socket)
    : events_(context, zmq::socket_type::pair) {
    static std::atomic<uint64_t> counter{0};
    std::string endpoint = "inproc://k10-key-refusal-" + std::to_string(counter++);
    if (zmq_socket_monitor(socket.handle(), endpoint.c_str(), ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) != 0)
        throw zmq::error_t();
    events_.set(zmq::sockopt::linger, 0);
    events_.connect(endpoint);
}

bool KeyRefusalWatch::refused() {
    zmq::message_t event;
    while (!refused_ && events_.recv(event, zmq::recv_flags::dontwait)) {
        // An event is two frames: 16-bit event id and 32-bit value, then the endpoint.
        if (event.size() >= 6) {
            uint16_t id = 0;
            uint32_t value = 0;
            std::memcpy(&id, event.data(), 2);
            std::memcpy(&value, static_cast<const char*>(event.data()) + 2, 4);
            if (id == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH && value >= 400)
                refused_ = true;
        }
        while (event.more() && events_.recv(event, zmq::recv_flags::dontwait)) {
        }
    }
    return refused_;
}

std::string roleOf(const std::string& userId) {
    return userId.substr(0, userId.find(':'));
}

ZapHandler::ZapHandler(zmq::context_t& context, std::map<std::string, Port> allow)
    : socket_(context, zmq::socket_type::rep), allow_(std::move(allow)) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("inproc://zeromq.zap.01");
    thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
    stop_ = true;
    thread_.join();
}

void ZapHandler::serve() {
    // Refusals are logged, but at most 20 lines a minute: a stranger retrying must not fill the
    // disk. The counter keeps the total.
    auto windowStart = std::chrono::steady_clock::now();
    int linesInWindow = 0;
    while (!stop_) {
        zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
        zmq::poll(&item, 1, std::chrono::milliseconds(100));
        if (!(item.revents & ZMQ_POLLIN))
            continue;
        // version, request id, domain, address, routing id, mechanism, credentials...
        std::vector<zmq::message_t> frames;
        do {
            frames.emplace_back();
            if (!socket_.recv(frames.back(), zmq::recv_flags::dontwait)) {
                frames.pop_back();
                break;
            }
        } while (frames.back().more() && frames.size() < 16);
        // libzmq never sends fewer frames, but a REP socket must answer every request or it
        // stops: a short one is refused like any unknown key.
        if (frames.empty())
            continue; // nothing was read, so nothing is owed
        while (frames.size() < 6)
            frames.emplace_back();
        std::string domain = frames[2].to_string(), address = frames[3].to_string(),
                    mechanism = frames[5].to_string();
        std::string status = "400", text = "not allowed", userId;
        std::string keyText = "none";
        if (mechanism == "CURVE" && frames.size() >= 7 && frames[6].size() == 32) {
            char z85[41];
            zmq_z85_encode(z85, static_cast<const uint8_t*>(frames[6].data()), 32);
            keyText = z85;
            auto port = allow_.find(domain);
            if (port != allow_.end() && port->second.keys.count(keyText)) {
                status = "200";
                text = "OK";
                userId = port->second.role + ":" + keyText;
            }
        }
        if (status == "200") {
            ++accepted_;
        } else {
            ++refused_;
            auto now = std::chrono::steady_clock::now();
            if (now - windowStart > std::chrono::minutes(1)) {
                windowStart = now;
                linesInWindow = 0;
            }
            if (++linesInWindow <= 20)
                spdlog::warn("refused a {} connection from {} to {} (key {}): not on the "
                             "allowlist ({} refused so far)",
                             mechanism, address, domain, keyText, refused_.load());
        }
        std::array<std::string, 6> reply{"1.0", frames[1].to_string(), status, text, userId, ""};
        for (size_t i = 0; i < reply.size(); ++i)
            socket_.send(zmq::buffer(reply[i]),
                         i + 1 < reply.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
}

} // namespace k10
