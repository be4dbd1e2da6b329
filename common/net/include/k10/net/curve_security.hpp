#pragma once
// CURVE on the cluster's sockets and the image server's ZAP handler. The handler accepts a
// connection only when its public key is on the allowlist of the port it reached (clients or
// display) and tags it with a ZAP user id "ROLE:KEY", which ZeroMQ then attaches to every
// message of that connection as the "User-Id" property (Received::userId): the server checks
// the role of every message it reads.
#include <atomic>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "k10/net/curve_keys.hpp"

namespace k10 {

// ZAP domains of the server's two ports, and the roles they grant.
inline constexpr const char* kClientDomain = "k10-clients";
inline constexpr const char* kDisplayDomain = "k10-display";
inline constexpr const char* kClientRole = "client";
inline constexpr const char* kDisplayRole = "display";

// A client's or display's side: its own pair and the server's public key (empty: no CURVE).
struct CurvePeerKeys {
    CurveKeyPair own;
    std::string serverPublic;
    bool enabled() const { return !serverPublic.empty(); }
};

// Reads --key and --server-key (both or neither; InputError naming the flag otherwise).
CurvePeerKeys loadPeerKeys(const std::string& keyFile, const std::string& serverKeyFile);

// Must be called before bind/connect.
void makeCurveServer(zmq::socket_t& socket, const CurveKeyPair& server, const char* zapDomain);
void makeCurveClient(zmq::socket_t& socket, const CurvePeerKeys& keys);

// Watches a connecting CURVE socket for the server refusing its key (the ZAP handler's 400), so
// a client or display started with an unlisted key says so and stops instead of retrying
// silently. Create it before connect().
class KeyRefusalWatch {
  public:
    KeyRefusalWatch(zmq::context_t& context, zmq::socket_t& socket);
    bool refused(); // non-blocking
    KeyRefusalWatch(const KeyRefusalWatch&) = delete;
    KeyRefusalWatch& operator=(const KeyRefusalWatch&) = delete;

  private:
    zmq::socket_t events_;
    bool refused_ = false;
};

// The role in a ZAP user id ("client:KEY" -> "client"); empty without CURVE.
std::string roleOf(const std::string& userId);

class ZapHandler {
  public:
    // allow: ZAP domain -> (role, keys). Binds inproc://zeromq.zap.01 in `context` before it
    // returns, so it must exist before the server's sockets bind.
    struct Port {
        std::string role;
        std::set<std::string> keys; // Z85
    };
    ZapHandler(zmq::context_t& context, std::map<std::string, Port> allow);
    ~ZapHandler();
    ZapHandler(const ZapHandler&) = delete;
    ZapHandler& operator=(const ZapHandler&) = delete;
    uint64_t accepted() const { return accepted_.load(); }
    uint64_t refused() const { return refused_.load(); }

  private:
    void serve();

    zmq::socket_t socket_;
    std::map<std::string, Port> allow_;
    std::atomic<bool> stop_{false};
    std::atomic<uint64_t> accepted_{0}, refused_{0};
    std::thread thread_;
};

} // namespace k10
