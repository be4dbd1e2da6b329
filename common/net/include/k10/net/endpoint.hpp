#pragma once
// Where K10 programs listen and connect: parsing and the one gate every endpoint passes through
// (checkEndpoint), so the rule "beyond loopback only when asked for" lives in one place: a link
// beyond this machine needs CURVE keys (encrypted, allowlisted) or --insecure.
#include <string>
#include <zmq.hpp>

namespace k10 {

struct EndpointPolicy {
    bool bind = false;        // the program binds (the server): "*" hosts and bare ports allowed
    bool allowRemote = false; // non-loopback traffic allowed: --insecure or CURVE keys given
    bool encrypted = false;   // CURVE keys given: no warning about plain traffic
};

struct Endpoint {
    enum class Transport { Tcp, Ipc, Inproc };
    Transport transport = Transport::Tcp;
    std::string text;     // as the user wrote it, for messages
    std::string host;     // tcp: host name, IPv4 address, interface name or "*"
    std::string port;     // tcp: 1..65535, or "*" (bind to any free port)
    std::string zmq;      // what to hand to ZeroMQ (a bind to a host name gets its address)
    bool loopback = true; // traffic stays on this machine
};

// Syntax only, no name resolution: tcp://HOST:PORT, tcp://*:PORT (bind), ipc://PATH,
// inproc://NAME, and for a bind a bare PORT (all interfaces). Throws InputError naming `what`.
Endpoint parseEndpoint(const std::string& text, const std::string& what, bool bind);

// parseEndpoint, then the host is resolved (an unknown host is an InputError) and a
// non-loopback endpoint is refused unless the policy allows it; allowed without encryption,
// one warning line is logged (once per process).
Endpoint checkEndpoint(const std::string& text, const std::string& what,
                       const EndpointPolicy& policy);

// bind/connect with an InputError naming `what` and the endpoint on failure (port in use, no
// such address on this machine, ...).
void bindEndpoint(zmq::socket_t& socket, const Endpoint& endpoint, const std::string& what);
void connectEndpoint(zmq::socket_t& socket, const Endpoint& endpoint, const std::string& what);

} // namespace k10
