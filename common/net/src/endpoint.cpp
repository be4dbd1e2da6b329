#include "k10/net/endpoint.hpp"

#include <arpa/inet.h>
#include <atomic>
#include <net/if.h>
#include <netdb.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <vector>

#include "k10/util/input_error.hpp"

namespace k10 {

namespace {

bool allDigits(const std::string& s) {
    return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

bool validPort(const std::string& p) {
    if (!allDigits(p) || p.size() > 5)
        return false;
    int v = std::stoi(p);
    return v >= 1 && v <= 65535;
}

bool ipv4Literal(const std::string& host, in_addr& out) {
    return inet_pton(AF_INET, host.c_str(), &out) == 1;
}

bool isLoopback(const in_addr& a) {
    return (ntohl(a.s_addr) >> 24) == 127;
}

// Every IPv4 address the name resolves to (ZeroMQ's sockets here are IPv4 only).
std::vector<in_addr> resolve(const Endpoint& e, const std::string& what) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    int rc = getaddrinfo(e.host.c_str(), nullptr, &hints, &res);
    if (rc != 0)
        throw InputError(what, "cannot resolve host '" + e.host + "' of '" + e.text +
                                   "': " + gai_strerror(rc));
    std::vector<in_addr> out;
    for (addrinfo* p = res; p; p = p->ai_next)
        out.push_back(reinterpret_cast<sockaddr_in*>(p->ai_addr)->sin_addr);
    freeaddrinfo(res);
    if (out.empty())
        throw InputError(what, "host '" + e.host + "' of '" + e.text + "' has no IPv4 address");
    return out;
}

std::string addressText(const in_addr& a) {
    char buf[INET_ADDRSTRLEN] = {0};
    inet_ntop(AF_INET, &a, buf, sizeof buf);
    return buf;
}

} // namespace

Endpoint parseEndpoint(const std::string& text, const std::string& what, bool bind) {
    Endpoint e;
    e.text = text;
    auto bad = [&](const std::string& why) {
        return InputError(what, "endpoint '" + text + "' " + why);
    };
    if (bind && allDigits(text)) { // a bare port: every interface
        if (!validPort(text))
            throw bad("is not a port in 1..65535");
        e.host = "*";
        e.port = text;
        e.zmq = "tcp://*:" + text;
        e.loopback = false;
        return e;
    }
    size_t sep = text.find("://");
    if (sep == std::string::npos)
        throw bad(bind ? "is not tcp://HOST:PORT, tcp://*:PORT, PORT, ipc://PATH or inproc://NAME"
                       : "is not tcp://HOST:PORT, ipc://PATH or inproc://NAME");
    std::string scheme = text.substr(0, sep), rest = text.substr(sep + 3);
    if (scheme == "ipc" || scheme == "inproc") {
        if (rest.empty())
            throw bad("has no path");
        e.transport = scheme == "ipc" ? Endpoint::Transport::Ipc : Endpoint::Transport::Inproc;
        e.zmq = text;
        return e;
    }
    if (scheme != "tcp")
        throw bad("has an unknown transport '" + scheme + "' (tcp, ipc or inproc)");
    if (!rest.empty() && rest[0] == '[')
        throw bad("is IPv6, which K10 does not support yet (use an IPv4 address or a name)");
    size_t colon = rest.rfind(':');
    if (colon == std::string::npos)
        throw bad("has no port (tcp://HOST:PORT)");
    e.host = rest.substr(0, colon);
    e.port = rest.substr(colon + 1);
    if (e.host.empty())
        throw bad("has no host");
    if (e.host.find_first_of(":;/ \t") != std::string::npos)
        throw bad("has a malformed host '" + e.host + "'");
    if (!(validPort(e.port) || (bind && e.port == "*")))
        throw bad("has a bad port '" + e.port + "' (1..65535)");
    if (e.host == "*" && !bind)
        throw bad("cannot connect to '*' (name the server's host)");
    e.zmq = text;
    in_addr a{};
    if (e.host == "*")
        e.loopback = false;
    else if (ipv4Literal(e.host, a))
        e.loopback = isLoopback(a);
    else
        e.loopback = e.host == "localhost" || e.host == "lo"; // refined by checkEndpoint
    return e;
}

Endpoint checkEndpoint(const std::string& text, const std::string& what,
                       const EndpointPolicy& policy) {
    Endpoint e = parseEndpoint(text, what, policy.bind);
    in_addr literal{};
    if (e.transport == Endpoint::Transport::Tcp && e.host != "*" && !ipv4Literal(e.host, literal)) {
        if (policy.bind && if_nametoindex(e.host.c_str()) != 0) {
            e.loopback = e.host == "lo"; // ZeroMQ binds interface names itself
        } else {
            // ZeroMQ resolves names only when connecting, and then silently retries forever:
            // resolve here to fail with one clear line. A bind gets the address itself.
            std::vector<in_addr> addresses = resolve(e, what);
            e.loopback = true;
            for (const in_addr& a : addresses)
                e.loopback = e.loopback && isLoopback(a);
            if (policy.bind)
                e.zmq = "tcp://" + addressText(addresses.front()) + ":" + e.port;
        }
    }
    if (!e.loopback) {
        if (!policy.allowRemote)
            throw InputError(what, "endpoint '" + text +
                                       "' reaches beyond this machine: give CURVE keys (see "
                                       "k10-keygen) or pass --insecure to allow plain traffic");
        static std::atomic<bool> warned{false};
        if (!policy.encrypted && !warned.exchange(true))
            spdlog::warn("{} {}: traffic beyond this machine is neither encrypted nor "
                         "authenticated (--insecure)",
                         what, text);
    }
    return e;
}

void bindEndpoint(zmq::socket_t& socket, const Endpoint& endpoint, const std::string& what) {
    try {
        socket.bind(endpoint.zmq);
    } catch (const zmq::error_t& e) {
        std::string why = e.num() == EADDRINUSE      ? "the port is already in use"
                          : e.num() == EADDRNOTAVAIL ? "no such address on this machine"
                          : e.num() == ENODEV        ? "no such interface on this machine"
                                                     : e.what();
        throw InputError(what, "cannot bind '" + endpoint.text + "': " + why);
    }
}

void connectEndpoint(zmq::socket_t& socket, const Endpoint& endpoint, const std::string& what) {
    try {
        socket.connect(endpoint.zmq);
    } catch (const zmq::error_t& e) {
        throw InputError(what, "cannot connect to '" + endpoint.text + "': " + e.what());
    }
}

} // namespace k10
